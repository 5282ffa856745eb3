// Bounding volume hierarchy over a triangle mesh: closest-point and line queries.
// Used by the Metro distance (closest points), the remesher (piercing normal lines)
// and the parameterization (locating points). Built once, queried from many threads.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

class TriangleBVH {
 public:
  // Keeps a reference to `mesh`: the mesh must outlive the BVH and not change.
  // Degenerate (zero-area) triangles are handled as segments/points, never skipped.
  explicit TriangleBVH(const Mesh& mesh);
  TriangleBVH(const TriangleBVH&) = delete;
  TriangleBVH& operator=(const TriangleBVH&) = delete;

  struct Closest {
    uint32_t face = UINT32_MAX;  // UINT32_MAX when nothing within max_dist2
    double b[3] = {0, 0, 0};     // barycentric coordinates of `point` in `face`
    Vec3 point;
    double dist2 = std::numeric_limits<double>::infinity();
  };
  // Closest point on the mesh to p, searching only within squared distance max_dist2.
  Closest closest_point(const Vec3& p, double max_dist2 = std::numeric_limits<double>::infinity()) const;

  struct LineHit {
    uint32_t face;
    double t;      // hit = origin + t * dir
    double b[3];   // barycentric coordinates of the hit in `face`
  };
  // Every intersection of the line origin + t*dir, t in [tmin, tmax], with the mesh,
  // appended to `hits` (cleared first) sorted by |t| ascending. Robust at shared
  // edges/vertices: a line through an edge reports it at least once.
  void intersect_line(const Vec3& origin, const Vec3& dir, double tmin, double tmax,
                      std::vector<LineHit>& hits) const;

  const Mesh& mesh() const { return mesh_; }

 private:
  struct Node {
    Vec3 lo, hi;
    uint32_t first;  // leaf: first index into order_; inner: index of left child
    uint32_t count;  // leaf: number of triangles (>0); inner: 0 (right child = first + 1)
  };
  const Mesh& mesh_;
  std::vector<Node> nodes_;
  std::vector<uint32_t> order_;  // triangle indices, grouped by leaf
  friend struct BVHBuilder;
};

}  // namespace nmsh
