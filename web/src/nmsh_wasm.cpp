// A thin C ABI over the public C++ streaming decoder (format/nmsh_decoder.h) for the
// WebAssembly build. web/nmsh.js is its only caller; it owns no decoding logic.
//
// Memory: the JS side copies received bytes into the buffer from nmsh_input() (one copy,
// unavoidable: WASM cannot read JS memory) and then calls nmsh_append(). Positions and
// triangles are returned as pointers into the decoder's own vectors, so JS wraps them in
// typed-array views without copying. They stay valid until the next append / finish /
// free of the same decoder.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "format/decode_helper.h"
#include "format/nmsh_decoder.h"

#define NMSH_EXPORT extern "C" __attribute__((used, visibility("default")))

namespace {

struct WebDecoder {
  nmsh::NmshStreamDecoder dec;
  std::vector<uint8_t> input;      // scratch the JS side writes received bytes into
  nmsh::NmshResult last;
};

// status | level << 8 | error << 24 (level + 1, so -1 packs as 0): one return value
// instead of three calls per step.
uint32_t pack(const nmsh::NmshResult& r) {
  return uint32_t(r.status) | (uint32_t(r.level + 1) & 0xffff) << 8 | uint32_t(r.error) << 24;
}

}  // namespace

NMSH_EXPORT WebDecoder* nmsh_new(double max_vertices, int max_levels) {
  nmsh::NmshLimits limits;
  if (max_vertices > 0 && max_vertices < double(limits.max_vertices)) limits.max_vertices = uint64_t(max_vertices);
  if (max_levels > 0 && max_levels < limits.max_levels) limits.max_levels = max_levels;
  WebDecoder* d = new (std::nothrow) WebDecoder{nmsh::NmshStreamDecoder(limits), {}, {}};
  if (d) d->dec.set_float_positions(true);
#if defined(NMSH_WASM_THREADS)
  if (d) d->dec.set_threads(2);  // used once nmsh_helper_main runs in the helper Worker
#endif
  return d;
}

#if defined(NMSH_WASM_THREADS)
// The threaded build (web/build.sh: shared memory, nmsh_decoder_mt.wasm). The helper
// Worker (web/nmsh-helper.js) instantiates this module on the same memory, moves its
// stack pointer to the top of a block from nmsh_helper_stack (on the decoder's instance:
// only that one allocates), and calls nmsh_helper_main, which never returns.
NMSH_EXPORT uint8_t* nmsh_helper_stack(uint32_t size) {
  uint8_t* p = static_cast<uint8_t*>(std::malloc(size));
  return p ? p + (size & ~15u) : nullptr;
}
NMSH_EXPORT void nmsh_helper_main() { nmsh::serve_module_helper(); }
// Per-element loops split in chunks of `grain` (default 4096; small grains put the tiny
// golden streams on both threads in the tests).
NMSH_EXPORT void nmsh_set_grain(WebDecoder* d, uint32_t grain) { d->dec.set_threads(2, grain); }
// 2 once the helper Worker serves jobs, else 1.
NMSH_EXPORT int nmsh_threads() { return nmsh::DecodeHelper().available() ? 2 : 1; }
#endif

NMSH_EXPORT void nmsh_free(WebDecoder* d) { delete d; }

// A buffer of at least `size` bytes for the next nmsh_append; null if out of memory.
NMSH_EXPORT uint8_t* nmsh_input(WebDecoder* d, uint32_t size) {
  if (d->input.size() < size) {
    d->input.clear();
    d->input.shrink_to_fit();
    d->input.resize(size);
  }
  return d->input.data();
}

// Appends the first `size` bytes of the input buffer (0: go on with buffered bytes).
NMSH_EXPORT uint32_t nmsh_append(WebDecoder* d, uint32_t size) {
  d->last = d->dec.append(size ? d->input.data() : nullptr, size);
  return pack(d->last);
}

NMSH_EXPORT uint32_t nmsh_finish(WebDecoder* d) {
  d->last = d->dec.finish();
  return pack(d->last);
}

NMSH_EXPORT void nmsh_stop_after_level(WebDecoder* d, int level) { d->dec.set_stop_after_level(level); }

// The last complete level.
NMSH_EXPORT int nmsh_level(const WebDecoder* d) { return d->dec.level(); }
NMSH_EXPORT uint32_t nmsh_vertex_count(const WebDecoder* d) { return uint32_t(d->dec.vertex_count()); }
NMSH_EXPORT uint32_t nmsh_triangle_count(const WebDecoder* d) { return uint32_t(d->dec.triangle_count()); }
// x, y, z doubles per vertex (Vec3 is three packed doubles).
NMSH_EXPORT const double* nmsh_positions(const WebDecoder* d) {
  static_assert(sizeof(nmsh::Vec3) == 3 * sizeof(double));
  return d->dec.vertex_count() ? &d->dec.positions_data()[0].x : nullptr;
}
// Three uint32 per triangle.
NMSH_EXPORT const uint32_t* nmsh_triangles(const WebDecoder* d) {
  static_assert(sizeof(nmsh::Tri) == 3 * sizeof(uint32_t));
  return d->dec.triangle_count() ? d->dec.triangles_data()[0].data() : nullptr;
}
// The positions minus the origin below, rounded to float (what WebGL takes): the decoder makes them while it
// reconstructs each level (set_float_positions), so this only hands out the pointer.
// They are relative to this origin (i = 0..2: x, y, z; the base mesh's bounding-box centre).
NMSH_EXPORT const float* nmsh_positions_f32(WebDecoder* d) { return d->dec.positions_f32(); }
NMSH_EXPORT double nmsh_float_origin(const WebDecoder* d, int i) { return d->dec.float_origin()[i]; }

NMSH_EXPORT const char* nmsh_error_detail(const WebDecoder* d) { return d->dec.error_detail().c_str(); }
NMSH_EXPORT const char* nmsh_error_text(int error) { return nmsh::nmsh_error_message(nmsh::NmshError(error)); }

// Header fields, valid after HeaderReady.
NMSH_EXPORT int nmsh_has_header(const WebDecoder* d) { return d->dec.has_header(); }
NMSH_EXPORT int nmsh_version(const WebDecoder* d) { return d->dec.info().version; }
NMSH_EXPORT int nmsh_level_count(const WebDecoder* d) { return d->dec.info().level_count; }
NMSH_EXPORT double nmsh_header_bytes(const WebDecoder* d) { return double(d->dec.info().header_bytes); }
NMSH_EXPORT double nmsh_source_vertices(const WebDecoder* d) { return d->dec.info().source_vertices; }
NMSH_EXPORT double nmsh_source_triangles(const WebDecoder* d) { return d->dec.info().source_triangles; }
// i = 0..2: min x, y, z; 3..5: max.
NMSH_EXPORT double nmsh_source_bbox(const WebDecoder* d, int i) {
  const nmsh::NmshInfo& in = d->dec.info();
  return i < 3 ? in.source_bbox_min[i] : in.source_bbox_max[i - 3];
}
// Per level k = 0..level_count: field 0 vertices, 1 triangles, 2 chunk bytes (0 until decoded).
NMSH_EXPORT double nmsh_level_field(const WebDecoder* d, int k, int field) {
  const nmsh::NmshInfo& in = d->dec.info();
  if (k < 0 || size_t(k) >= in.levels.size()) return -1;
  const nmsh::NmshLevelInfo& l = in.levels[size_t(k)];
  return double(field == 0 ? l.vertices : field == 1 ? l.triangles : l.chunk_bytes);
}
