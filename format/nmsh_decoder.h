// nmsh decoder: the public API of the decoder library (nmsh_decoder, depends on
// nmsh_common only). Reads .nmsh streams (spec/nmsh-format.md) into meshes, level by
// level, as bytes arrive.
//
// Levels: level 0 is the base mesh, level k the mesh after k refinements; a stream
// with Level_Count = L has levels 0..L. Level k has the canonical vertex order of
// format/refine.h: the vertices of level k-1 first, then one per edge of level k-1.
//
// Safety: every function here is safe on untrusted bytes. Nothing throws (allocation
// failure is reported as OutOfMemory), nothing reads outside the given buffers, the
// header's counts are checked against each other and against the limits (NmshLimits)
// before anything is allocated, and no array is sized from a count the bytes have not
// yet backed: the base grows as it decodes, a level's arrays are bounded by its
// chunk's length. Decoded positions are finite IEEE doubles (else NonFinite) that
// are bit-identical to format/reconstruct.h's reconstruct_pyramid on the same
// coefficients (the normative reconstruction).
//
// Quick start, one call:
//   nmsh::Mesh mesh;
//   nmsh::NmshError err = nmsh::decode_nmsh(bytes.data(), bytes.size(), -1, &mesh);
//   if (err != nmsh::NmshError::None) puts(nmsh::nmsh_error_message(err));
//
// Streaming (push model, like ZSTD_decompressStream / WebPIAppend):
//   nmsh::NmshStreamDecoder dec;
//   for (each piece received) {
//     for (auto r = dec.append(piece.data(), piece.size());; r = dec.append(nullptr, 0)) {
//       if (r.status == NmshStatus::LevelReady) show(dec.positions(), dec.triangles());
//       else if (r.status == NmshStatus::HeaderReady) preallocate(dec.info());
//       else if (r.status == NmshStatus::NeedMoreData) break;        // wait for bytes
//       else if (r.status == NmshStatus::Finished) return done();
//       else return fail(r.error, dec.error_detail());              // Error
//     }
//   }
//   if (dec.finish().status == NmshStatus::Error) fail(...);  // stream ended early
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/mesh.h"
#include "format/pyramid.h"

namespace nmsh {

// Closed set of failures. NeedMoreData is a status, not an error.
enum class NmshError : uint8_t {
  None = 0,
  BadMagic,            // the first 4 bytes are not "NMSH"
  UnsupportedVersion,  // the version byte is not one this decoder implements (1, 2)
  ChecksumMismatch,    // a chunk's CRC-32 does not match its bytes
  MalformedField,      // a field has an invalid value, a reserved bit is set, chunks are
                       // out of order, or range-coded data does not decode to a valid level
  TrailingBytes,       // bytes after the End chunk
  LimitExceeded,       // counts beyond NmshLimits (or the format's own limits)
  Truncated,           // the data ended before what was asked for (one-shot calls, finish())
  OutOfMemory,         // an allocation within the limits failed
  InvalidArgument,     // e.g. asking for a level the stream does not have
  NonFinite,           // the reconstruction of a level yields an infinite or NaN coordinate
};

// Static, one-line, lower-case description ("checksum mismatch").
const char* nmsh_error_message(NmshError e);

enum class NmshStatus : uint8_t {
  NeedMoreData,  // all bytes so far consumed; append more
  HeaderReady,   // the header chunk was just read: info() is valid (levels, counts)
  LevelReady,    // level `level` was just decoded: positions()/triangles() show it
  Finished,      // the End chunk was read (or stop_after_level reached)
  Error,         // see `error`; sticky: every later call returns the same
};

struct NmshResult {
  NmshStatus status = NmshStatus::NeedMoreData;
  int level = -1;  // with LevelReady: the level just decoded
  NmshError error = NmshError::None;
};

// Per level, from the header (counts) and as decoded (bytes).
struct NmshLevelInfo {
  uint64_t vertices = 0, edges = 0, triangles = 0;
  // Quantization of the coefficients that produce this level (level >= 1).
  LevelParams params;
  // Size of the chunk that carried this level (base chunk for level 0), frame
  // included; 0 until the level is decoded.
  uint64_t chunk_bytes = 0;
};

struct NmshInfo {
  uint8_t version = 0;
  uint8_t flags = 0;
  int level_count = 0;                // L: levels 0..L
  std::vector<NmshLevelInfo> levels;  // L + 1 entries
  // Informative (spec "Header"): the mesh the encoder started from.
  uint32_t source_vertices = 0, source_triangles = 0;
  float source_bbox_min[3] = {0, 0, 0}, source_bbox_max[3] = {0, 0, 0};
  uint64_t header_bytes = 0;  // magic, version and header chunk
};

// Decoder-side limits on what a stream may ask for, for the levels the decoder will
// decode (0..stop_after_level, or all): a stream beyond them fails with LimitExceeded
// from its header, before anything is allocated, with a detail naming the limit. The
// defaults fit a desktop: the largest stream they accept decodes in about 4 GiB.
struct NmshLimits {
  uint64_t max_vertices = uint64_t(1) << 25;   // at any decoded level
  uint64_t max_triangles = uint64_t(1) << 26;  // at any decoded level
  // Peak working memory of the decoder (the mesh it returns included), estimated from
  // the header's counts by decoder_memory_bytes().
  uint64_t max_memory = uint64_t(4) << 30;
  int max_levels = 16;
};

// Estimated peak heap bytes of decoding levels 0..level of a stream with these counts
// (keep_pyramid: NmshStreamDecoder::set_keep_pyramid, decode_nmsh_pyramid), about 220
// bytes per finest vertex: 11-17 % above the reference decoder's measured heap peak on
// 33k-41k-vertex pyramids (tests/encode/test_decoder_memory.cpp).
uint64_t decoder_memory_bytes(const NmshInfo& info, int level, bool keep_pyramid = false);

// Reads the header only. HeaderReady with *info filled, NeedMoreData when `size` bytes
// do not yet hold the whole header chunk, or Error. Never allocates more than the
// per-level vector.
NmshResult nmsh_peek_header(const void* data, size_t size, NmshInfo* info, const NmshLimits& limits = {});

// Decodes level `level` (-1: the finest) of a complete buffer into *out (replaced).
// For the finest level the whole stream must be valid, End chunk included, with no
// trailing bytes; for a coarser level decoding stops after that level's chunk (so a
// truncated stream still yields its complete levels). Truncated if the data ends
// before the level; InvalidArgument if the stream has no such level.
NmshError decode_nmsh(const void* data, size_t size, int level, Mesh* out, NmshInfo* info = nullptr,
                      std::string* detail = nullptr, const NmshLimits& limits = {});

// Decodes every level of a complete buffer into the pyramid of quantized coefficients
// (what the stream carries), e.g. to re-encode or inspect it.
NmshError decode_nmsh_pyramid(const void* data, size_t size, QuantizedPyramid* out, NmshInfo* info = nullptr,
                              std::string* detail = nullptr, const NmshLimits& limits = {});

// Push-model streaming decoder. Not copyable; one stream per object.
class NmshStreamDecoder {
 public:
  explicit NmshStreamDecoder(const NmshLimits& limits = {});
  ~NmshStreamDecoder();
  NmshStreamDecoder(const NmshStreamDecoder&) = delete;
  NmshStreamDecoder& operator=(const NmshStreamDecoder&) = delete;

  // Appends `size` bytes (copied only if they cannot be consumed at once) and decodes
  // until one of: a level completes (LevelReady; call append(nullptr, 0) to go on, the
  // rest stays buffered), the header is read (HeaderReady), the End chunk (Finished),
  // all bytes consumed (NeedMoreData), or an error.
  NmshResult append(const void* data, size_t size);

  // Declares the end of the input: Finished if the End chunk was read, otherwise an
  // Error (Truncated, or the error already seen).
  NmshResult finish();

  // Decoding threads, 1 (default) or 2: with 2, levels with at least 4 x `grain` coarse
  // edges are reconstructed on this thread and a helper (started at the first such
  // level) in chunks of `grain` elements, the next level's topology made while the
  // coefficients are decoded. The output is the same bit for bit. Set before the first
  // append. In WASM the helper is the module's Worker (web/nmsh.js, threaded build);
  // without one the decoder works alone. (A small grain is for tests.)
  void set_threads(int threads, uint32_t grain = 4096) {
    threads_ = threads < 2 ? 1 : 2;
    grain_ = grain ? grain : 1;
  }

  // Stop after this level (Finished once it is ready); -1 (default) reads everything.
  void set_stop_after_level(int level) { stop_after_level_ = level; }

  // Valid after HeaderReady.
  const NmshInfo& info() const { return info_; }
  bool has_header() const { return header_read_; }

  // The last complete level, -1 before the base mesh is decoded.
  int level() const { return level_; }
  // Mesh of the last complete level, as arrays of the decoder's own (no copy; valid until
  // the next append/finish): what a viewer uploads.
  const Vec3* positions_data() const;
  size_t vertex_count() const;
  const Tri* triangles_data() const;
  size_t triangle_count() const;
  // The same as std::vectors, copied from those arrays on the first call for each level
  // (the decoder's arrays grow without zeroing, which std::vector cannot). References
  // stay valid until the next append/finish. Not to be called from two threads at once.
  const std::vector<Vec3>& positions() const;
  const std::vector<Tri>& triangles() const;
  void copy_mesh(Mesh* out) const;
  // The last level's positions relative to float_origin(), rounded to float (x, y, z per
  // vertex, positions().size() of them), made while each level is reconstructed, for
  // vertex buffers (WebGL); null unless enabled by set_float_positions(true) before the
  // first append. Relative, so that a model far from the origin (1e7 away, where floats
  // are 1 apart) keeps float precision relative to its own size.
  void set_float_positions(bool enable) { float_positions_ = enable; }
  const float* positions_f32() const;
  // The centre of the base mesh's bounding box (set with level 0, the same for every
  // level; zero before): positions_f32() + float_origin() = positions() to float precision.
  const Vec3& float_origin() const { return float_origin_; }
  // Once Finished: moves the last level's mesh into *out (one copy out of the decoder's
  // arrays, none if positions() made it already; positions() and triangles() are empty
  // afterwards). False, and *out untouched, before Finished.
  bool take_mesh(Mesh* out);

  // Quantized coefficients decoded so far (base, and levels 1..level()), kept only if
  // enabled before the first append (costs memory).
  void set_keep_pyramid(bool keep) { keep_pyramid_ = keep; }
  const QuantizedPyramid& pyramid() const { return pyramid_; }

  // Last error and a one-line detail naming the chunk and field
  // ("level 2 chunk: checksum mismatch (stored 0x1234abcd, computed 0x9f00e1c2)").
  NmshError error() const { return error_; }
  const std::string& error_detail() const { return detail_; }

 private:
  struct State;
  NmshResult run(const uint8_t* data, size_t size, size_t* consumed);
  NmshResult fail(NmshError e, std::string detail);
  void refresh_public() const;

  NmshLimits limits_;
  std::unique_ptr<State> s_;
  std::vector<uint8_t> pending_;  // bytes received but not yet consumed
  size_t pending_pos_ = 0;
  NmshInfo info_;
  QuantizedPyramid pyramid_;
  bool header_read_ = false;
  bool keep_pyramid_ = false;
  bool float_positions_ = false;
  Vec3 float_origin_;
  int level_ = -1;
  int stop_after_level_ = -1;
  int threads_ = 1;
  uint32_t grain_ = 4096;
  bool finished_ = false;
  NmshError error_ = NmshError::None;
  std::string detail_;
};

}  // namespace nmsh
