// Indexed triangle mesh: the one mesh type passed between stages.
// Flat arrays (positions, triangles), no pointer structures; see codec/ for adjacency.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/vec3.h"

namespace nmsh {

using Tri = std::array<uint32_t, 3>;

struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;

  size_t num_vertices() const { return positions.size(); }
  size_t num_triangles() const { return triangles.size(); }
};

struct BBox {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(const Vec3& p) { lo = vmin(lo, p); hi = vmax(hi, p); }
  Vec3 center() const { return (lo + hi) * 0.5; }
  double diagonal() const { return hi.x >= lo.x ? norm(hi - lo) : 0.0; }
};

inline BBox bounding_box(const std::vector<Vec3>& pts) {
  BBox b;
  for (const Vec3& p : pts) b.add(p);
  return b;
}

// Twice the triangle's area vector (cross product of two edges), not normalized.
inline Vec3 triangle_area_vector(const Mesh& m, uint32_t t) {
  const Tri& f = m.triangles[t];
  return cross(m.positions[f[1]] - m.positions[f[0]], m.positions[f[2]] - m.positions[f[0]]);
}

}  // namespace nmsh
