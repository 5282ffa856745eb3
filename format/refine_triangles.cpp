#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/refine_triangles.h"

namespace nmsh {

void refine_triangles(const LevelTopology& c, std::vector<Tri>* fine) {
  resize_for_overwrite(*fine, 4 * c.triangles.size());
  refine_triangles(view_of(c), fine->data());
}

void refine_triangles(const TopologyView& c, Tri* out) { refine_triangles_range(c, out, 0, c.triangle_count); }

void refine_triangles_range(const TopologyView& c, Tri* out, size_t begin, size_t end) {
  const uint32_t V = c.vertex_count;
  for (size_t t = begin; t < end; ++t) {
    const Tri& tri = c.triangles[t];
    const auto& fe = c.face_edges[t];
    const uint32_t m0 = V + fe[0], m1 = V + fe[1], m2 = V + fe[2];
    out[4 * t + 0] = {tri[0], m0, m2};
    out[4 * t + 1] = {m0, tri[1], m1};
    out[4 * t + 2] = {m2, m1, tri[2]};
    out[4 * t + 3] = {m0, m1, m2};
  }
}

}  // namespace nmsh
