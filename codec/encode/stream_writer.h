// QuantizedPyramid -> .nmsh bytes (spec/nmsh-format.md), with statistics per level
// and per symbol stream. The inverse of format/nmsh_decoder.h: decoding the bytes
// gives back the pyramid's meshes bit for bit (format/reconstruct.h).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/vec3.h"
#include "format/coefficient_coding.h"
#include "format/pyramid.h"

namespace nmsh {

// Informative header fields: the mesh the encoder started from (for bits/vertex).
struct StreamMetadata {
  uint32_t source_vertices = 0, source_triangles = 0;
  Vec3 source_bbox_min{0, 0, 0}, source_bbox_max{0, 0, 0};  // versions 1 to 5 only
  // 6 (current), 5, 4, 3, 2 or 1: for old decoders. Version 5 has the 9-byte chunk frames,
  // the End chunk, the source bounding box and LZMA's range-coder ends that version 6
  // trims (the same coded geometry). Version 1 has no butterfly predictor and
  // codes the base with the move-to-front cache instead of the traversal; version 2
  // has the first-in first-out traversal and one base position predictor; version 3
  // codes the base connectivity without version 4's fan and boundary contexts.
  int format_version = 7;
  // Version 3 and later: the base position predictor's byte (coding::predictor_byte), or -1 for
  // the one that codes the base in the fewest bytes.
  int base_predictor = -1;
};

struct StreamStatsOptions {
  bool collect_symbols = false;  // keep every coded symbol per (level, stream)
};

// One chunk: level 0 is the base chunk, level k >= 1 the k-th level chunk.
struct ChunkStats {
  uint64_t bytes = 0;  // whole chunk, frame (type, length, CRC) included
  double coded_bits[coding::kStreamCount] = {};  // model cost -log2 p of the stream's bits
  uint64_t symbols[coding::kStreamCount] = {};
  std::vector<int64_t> values[coding::kStreamCount];  // with collect_symbols
};

struct StreamStats {
  uint64_t header_bytes = 0;  // magic, version, header chunk
  uint64_t end_bytes = 0;     // end chunk (none from version 6 on: 0)
  uint64_t total_bytes = 0;
  std::vector<ChunkStats> levels;  // level_count + 1 entries
};

// Writes the whole stream into *out (replaced). False with a one-line *error if the
// pyramid cannot be carried: sizes that do not match the base connectivity, a base
// that is not an oriented manifold or has unused vertices, base grid values beyond
// +-2^30, coefficients equal to INT32_MIN, flags other than 0/1 (all 1 under
// AllVector), non-finite or negative steps, counts beyond the decoder's default limits.
bool write_nmsh(const QuantizedPyramid& pyramid, const StreamMetadata& meta, std::vector<uint8_t>* out,
                StreamStats* stats = nullptr, std::string* error = nullptr, const StreamStatsOptions& options = {});

}  // namespace nmsh
