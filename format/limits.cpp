// The decoder's own limits (NmshLimits): what a header may ask for before the decoder
// allocates anything for it.
#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include <algorithm>

#include "format/header.h"

namespace nmsh {

namespace {
// Saturating a * b + c, so hostile counts cannot wrap the estimate.
uint64_t mul_add(uint64_t a, uint64_t b, uint64_t c) {
  if (b != 0 && a > (UINT64_MAX - c) / b) return UINT64_MAX;
  return a * b + c;
}
}  // namespace

uint64_t decoder_memory_bytes(const NmshInfo& info, int level, bool keep_pyramid) {
  if (level < 0 || level > info.level_count || info.levels.empty()) return 0;
  const NmshLevelInfo& b = info.levels[0];
  // Base chunk (format/base_coding.h, build_base_topology): triangles, grid, the
  // traversal's gates, queue and hash map of directed edges (about 200 bytes per
  // triangle), the sorted edge uses, the topology and the geometry.
  uint64_t peak = mul_add(b.triangles, 320, mul_add(b.vertices, 120, 0));
  uint64_t pyramid = 0;
  for (int l = 1; l <= level; ++l) {
    const NmshLevelInfo& c = info.levels[l - 1];
    const NmshLevelInfo& f = info.levels[l];
    const bool last = l == level;
    // Held while level l is made, in bytes per element (format/stream_decoder.cpp's
    // State): coarse topology (24 per triangle, 16 per edge) and geometry (48 per
    // vertex); prediction (80 per edge) and hints (4); the level's coefficients (17 per
    // edge, 12 per vertex) and the even-update activities (8 per vertex); the parent
    // arrays of both levels (5 per vertex); the fine geometry (48 per vertex) and
    // topology (triangles only for the last level); the curve chains (9 per vertex).
    uint64_t bytes = mul_add(c.triangles, 24, 0);
    bytes = mul_add(c.edges, 16 + 80 + 4 + 17, bytes);
    bytes = mul_add(c.vertices, 48 + 12 + 8 + 5 + (f.params.curve ? 9 : 0), bytes);
    bytes = mul_add(f.vertices, 48 + 5, bytes);
    bytes = mul_add(f.triangles, last ? 12 : 24, bytes);
    if (!last) bytes = mul_add(f.edges, 16, bytes);
    if (keep_pyramid) {  // kept by the decoder, and copied out once at the end
      pyramid = mul_add(c.edges, 17, pyramid);
      pyramid = mul_add(c.vertices, 12, pyramid);
      bytes = mul_add(pyramid, 2, bytes);
    }
    peak = std::max(peak, bytes);
  }
  // 1/8 for what the element counts miss (the coefficient statistics, the decoder's
  // input buffer, allocator rounding): the real peak measured 0.3-10 % above the
  // element terms alone (tests/encode/test_decoder_memory.cpp).
  return mul_add(peak / 8, 9, 65536);
}

namespace wire {

NmshError check_decoder_limits(const NmshInfo& info, const NmshLimits& limits, int last_level, bool keep_pyramid,
                               std::string* detail) {
  const int top = last_level < 0 || last_level > info.level_count ? info.level_count : last_level;
  for (int l = 0; l <= top; ++l) {
    const NmshLevelInfo& c = info.levels[l];
    const char* name = nullptr;
    uint64_t count = 0, limit = 0;
    if (c.vertices > limits.max_vertices) {
      name = "vertices";
      count = c.vertices;
      limit = limits.max_vertices;
    } else if (c.triangles > limits.max_triangles) {
      name = "triangles";
      count = c.triangles;
      limit = limits.max_triangles;
    }
    if (name) {
      *detail = "header chunk: level " + std::to_string(l) + " would have " + std::to_string(count) + " " + name +
                ", beyond the limit max_" + name + " = " + std::to_string(limit);
      return NmshError::LimitExceeded;
    }
    const uint64_t bytes = decoder_memory_bytes(info, l, keep_pyramid);
    if (bytes > limits.max_memory) {
      *detail = "header chunk: decoding level " + std::to_string(l) + " needs about " + std::to_string(bytes) +
                " bytes, beyond the limit max_memory = " + std::to_string(limits.max_memory);
      return NmshError::LimitExceeded;
    }
  }
  return NmshError::None;
}

}  // namespace wire

}  // namespace nmsh
