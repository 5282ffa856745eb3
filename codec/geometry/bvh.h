// Bounding volume hierarchy over a triangle mesh: closest-point and line queries.
// Used by the Metro distance (closest points), the remesher (piercing normal lines)
// and the parameterization (locating points). Built once, queried from many threads.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

// Exact closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection
// 5.1.5). A zero-area triangle is treated as its longest segment or a point: the result
// is always finite for finite input. b[] are barycentric weights of a, b, c.
struct PointTriangle {
  Vec3 point;
  double b[3];
  double dist2;
};
PointTriangle closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Line o + t*d against triangle (a, b, c) (Moller-Trumbore in double). Accepts
// barycentrics down to -1e-9 so that a line through a shared edge or vertex is never
// lost between two faces. Lines (nearly) parallel to the plane, and zero-area
// triangles, do not hit. On a hit sets t and the barycentric weights of a, b, c.
bool line_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c,
                   double& t, double bary[3]);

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
  // Closest point on the mesh to p, searching only within squared distance max_dist2
  // (inclusive). face == UINT32_MAX when nothing is that close, the mesh is empty or p is
  // not finite. Among equally close faces the first in a fixed traversal order wins.
  Closest closest_point(const Vec3& p, double max_dist2 = std::numeric_limits<double>::infinity()) const;

  struct LineHit {
    uint32_t face;
    double t;      // hit = origin + t * dir
    double b[3];   // barycentric coordinates of the hit in `face`
  };
  // Every intersection of the line origin + t*dir, t in [tmin, tmax], with the mesh,
  // appended to `hits` (cleared first) sorted by |t| ascending. Robust at shared
  // edges/vertices: a line through an edge reports it at least once; hits at the same t
  // (within 1e-9 of the mesh size) on faces that share a vertex are merged into one, so
  // a line through a vertex of a closed surface counts one crossing there.
  void intersect_line(const Vec3& origin, const Vec3& dir, double tmin, double tmax,
                      std::vector<LineHit>& hits) const;

  const Mesh& mesh() const { return mesh_; }
  size_t num_nodes() const { return 1 + 2 * pairs_.size(); }

 private:
  // The two children of an inner node, their boxes side by side (lane 0 the left child,
  // lane 1 the right one): a query measures both boxes at once, from one record.
  struct ChildPair {
    alignas(16) double lo[3][2];
    double hi[3][2];
    uint32_t first[2];  // leaf: first index into order_; inner: index of its ChildPair
    uint32_t count[2];  // leaf: number of triangles (>0); inner: 0
  };
  static void pair_dist2(const Vec3& p, const ChildPair& c, double out[2]);
  static void line_hits_pair(const Vec3& o, const Vec3& inv, const Vec3& d, double t0, double t1,
                             const ChildPair& c, double pad, bool out[2]);
  const Mesh& mesh_;
  std::vector<ChildPair> pairs_;  // inner nodes in depth-first build order, the root's first
  Vec3 root_lo_, root_hi_;
  uint32_t root_first_ = 0, root_count_ = 0;  // as ChildPair::first/count; the root of a non-empty mesh
  bool empty_ = true;
  std::vector<uint32_t> order_;  // triangle indices, grouped by leaf
  std::vector<Vec3> corners_;    // 3 corners per entry of order_, same order (cache-friendly)
  std::vector<uint8_t> flat_;    // per entry of order_: zero area (not tested again per query)
  double scale_ = 0;             // bounding-box diagonal: scale for the line-query tolerances
  friend struct BVHBuilder;
};

}  // namespace nmsh
