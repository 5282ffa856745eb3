// Byte layout of a .nmsh stream (spec/nmsh-format.md "Stream layout", "Chunks",
// "Header chunk"): the constants, the chunk frame, and the header payload, read and
// written in one place so the writer and the decoder share them.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "format/chunk_frame.h"
#include "format/nmsh_decoder.h"

namespace nmsh::wire {

inline constexpr uint8_t kMagic[4] = {'N', 'M', 'S', 'H'};
inline constexpr uint8_t kVersion = 7;         // what the writer writes (and the newest the decoder reads)
inline constexpr uint8_t kOldestVersion = 1;   // the oldest version the decoder reads
inline constexpr size_t kPreambleBytes = 5;  // magic + version

enum ChunkType : uint8_t { kHeaderChunk = 'H', kBaseChunk = 'B', kLevelChunk = 'L', kEndChunk = 'E' };
// Versions 1 to 5 (format/chunk_frame.h has every version's frame):
inline constexpr size_t kChunkHeadBytes = 5;  // Chunk_Type u8, Chunk_Length u32
inline constexpr size_t kChunkTailBytes = 4;  // Chunk_CRC u32
inline constexpr uint32_t kMaxChunkLength = 1u << 30;
inline constexpr int kFormatMaxLevels = 30;
// Version 6 header: bit 5 of the level byte (Level_Count in bits 0-4) says the source
// counts follow; bit 4 of a level's Modes says its Tangent_Step follows its Step.
inline constexpr uint8_t kHeaderSourceCounts = 0x20;
inline constexpr uint8_t kModesOwnTangentStep = 0x10;
inline constexpr uint8_t kModesCurvePredictor = 0x20;  // version 7: LevelParams::curve
inline constexpr uint8_t kCurvePredictorVersion = 7;
// Base chunk fixed part: Origin (3 reals), Grid_Step (a real); reals are f64 in
// version 1, f32 from version 2 on (as are the header's level steps); version 3 adds
// the Base_Predictor byte.
inline constexpr size_t base_fixed_bytes(int version) { return version >= 3 ? 17 : version == 2 ? 16 : 32; }
// v rounded to binary32 and back. Through a volatile: GCC 12 at -O3 vectorized
// `{double(float(x)), double(float(y)), double(float(z))}` into a copy that skipped
// the conversions of x and y (seen in the remesher's base origin).
inline double round_to_f32(double v) {
  volatile float f = static_cast<float>(v);
  return f;
}
// Whether a value survives the f32 fields of version 2 unchanged.
inline bool exact_in_f32(double v) { return round_to_f32(v) == v; }

inline uint32_t load_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
uint64_t load_u64(const uint8_t* p);
double load_f64(const uint8_t* p);
float load_f32(const uint8_t* p);
void put_u32(uint32_t v, std::vector<uint8_t>* out);
void put_f64(double v, std::vector<uint8_t>* out);
void put_f32(float v, std::vector<uint8_t>* out);
void put_varint(uint32_t v, std::vector<uint8_t>* out);

// Parses a header chunk payload into *info (counts per level from format/refine.h's
// level_counts, checked against each other, the format's limits and
// limits.max_levels; the decoder's other limits are checked by check_decoder_limits(). None, or the
// error with a one-line *detail.
NmshError parse_header_payload(const uint8_t* p, size_t size, const NmshLimits& limits, NmshInfo* info,
                               std::string* detail);

// The decoder's own limits (NmshLimits) on levels 0..last_level (-1: all) of a parsed
// header: vertices, triangles and decoder_memory_bytes(). None, or LimitExceeded with a
// one-line *detail naming the limit ("... beyond the limit max_vertices = 1000").
NmshError check_decoder_limits(const NmshInfo& info, const NmshLimits& limits, int last_level, bool keep_pyramid,
                               std::string* detail);

// The header payload for `info` (levels[0] counts, levels[1..L] params, source fields) in
// the layout of info.version. Version 6 omits the source counts when they equal the base's
// with no level (the stream is the quantized input) and Tangent_Step when it equals Step.
void write_header_payload(const NmshInfo& info, std::vector<uint8_t>* out);

}  // namespace nmsh::wire
