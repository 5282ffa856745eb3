// Planar charts of a base mesh: the hinge chart of a face (the face and its three edge
// neighbours unfolded isometrically around its edges), fans around a vertex and trees,
// all isometric unfoldings. Hinge charts use the true 3D shapes of the base triangles, so two hinge
// charts that share faces agree on them up to a rigid motion: straight lines, midpoints
// and distances do not depend on which hinge chart computed them.
#pragma once
#include <array>
#include <cstdint>
#include <numbers>
#include <vector>

#include "codec/param/parameterization.h"
#include "common/mesh.h"

namespace nmsh {

inline double orient2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Barycentric coordinates of q in the planar triangle c (unclamped).
std::array<double, 3> planar_barycentrics(const std::array<Vec2, 3>& c, const Vec2& q);
inline Vec2 planar_combine(const std::array<Vec2, 3>& c, const std::array<double, 3>& b) {
  return {b[0] * c[0].x + b[1] * c[1].x + b[2] * c[2].x, b[0] * c[0].y + b[1] * c[1].y + b[2] * c[2].y};
}

// Where a parameter point lies in its face: `zeros` barycentrics within kOnEdge of 0; on
// an edge (zeros == 1) `zero` is the corner opposite it, at a corner (zeros == 2) `corner`
// is that corner.
struct FacePlace {
  int zeros = 0, zero = -1, corner = -1;
};
inline FacePlace face_place(const ParamPoint& p);

class BaseCharts {
 public:
  static constexpr uint32_t kNone = UINT32_MAX;
  // Barycentric coordinates at most this far from 0 put a point on an edge or corner.
  static constexpr double kOnEdge = 1e-12;
  // Fan charts turn at most this far around their centre (radians): just under a full
  // turn, so every fan chart is injective while fans that fit already keep their shape
  // (scaling from 330 degrees up instead: horse vnm1 non-normals 369 -> 505).
  static constexpr double kMaxFanSpan = 2 * std::numbers::pi * 359.5 / 360.0;

  BaseCharts() = default;
  explicit BaseCharts(const Mesh& base);

  size_t num_faces() const { return tris_.size(); }
  const Tri& tri(uint32_t f) const { return tris_[f]; }
  // Neighbour across the edge opposite corner e of f (kNone on a boundary).
  uint32_t neighbor(uint32_t f, int e) const { return nb_[f][e]; }
  // Corners of face g in the hinge frame of `center` (g is center or one of its neighbours).
  bool corners_in_hinge(uint32_t center, uint32_t g, std::array<Vec2, 3>* c) const;
  const std::array<Vec2, 3>& layout(uint32_t f) const { return layout_[f]; }
  // covering_center may choose f's hinge chart (no corner of it turns beyond kMaxFanSpan).
  bool hinge_injective(uint32_t f) const { return hinge_injective_[f] != 0; }
  // Points in face f = pts[0].face or in its edge neighbours, none at a base vertex, a
  // point on an edge only on one of f's edges, f's hinge chart usable: covering_center(pts,
  // n, false) returns f (its first candidate, holding them all unambiguously) and
  // to_hinge(f, pts[i]) is planar_combine(corners_in_hinge(f, face), b). Then writes those
  // positions to q and returns true. Callers take this shortcut to the same numbers (igea:
  // most input triangles and smoothing rings lie in one base face or across one edge).
  bool first_hinge_holds(const ParamPoint* pts, int n, Vec2* q) const;
  const std::vector<uint32_t>& vertex_faces(uint32_t v) const { return vertex_faces_[v]; }

  // Plane position of p in the hinge frame of `center`. Points on an edge or at a corner
  // are accepted through any chart face that shares it; `hint` picks among several copies
  // of a corner (a face containing the corner that the caller's other points use).
  // `ambiguous` (if given) is set when p is a corner that appears at two places in the chart.
  bool to_hinge(uint32_t center, const ParamPoint& p, Vec2* q, uint32_t hint = kNone, bool* ambiguous = nullptr) const;
  // Locate q among the faces of the hinge chart (the one with the largest minimum
  // barycentric, ties to the centre); the result is clamped. `min_bary` says how far
  // inside (>= 0) or outside (< 0) the chosen face q was.
  void from_hinge(uint32_t center, const Vec2& q, ParamPoint* p, double* min_bary) const;
  // A face whose injective hinge chart holds all n points, kNone if none; a chart where no corner
  // point is ambiguous is preferred. With `canonical` the smallest such face id
  // (independent of the order of the points).
  uint32_t covering_center(const ParamPoint* pts, int n, bool canonical, uint32_t* hint_out = nullptr,
                           bool* clean = nullptr) const;
  // Faces of the hinge chart of `center`, centre first (boundary edges have no neighbour).
  int hinge_faces(uint32_t center, uint32_t out[4]) const;

  Chart hinge_chart(uint32_t center) const;
  // Isometric unfolding of the consecutive faces around base vertex w (cut open at the
  // widest gap) that hold all n points; it agrees with every hinge chart on each pair of
  // adjacent faces. False if some point is in no face around w.
  // With `ccw_from_first`, the fan instead runs CCW from the face of pts[0] to that of
  // pts[n-1] (for a triangle (w, p1, p2) pass {p1, p2}: its corner at w opens CCW).
  bool fan_chart(uint32_t w, const ParamPoint* pts, int n, Chart* chart, bool ccw_from_first = false) const;
  // A fan chart around a base vertex of one of the points' faces (those of the first
  // point first, smallest id first).
  bool any_fan_chart(const ParamPoint* pts, int n, Chart* chart) const;
  // Isometric unfolding of the faces within `depth` edge steps of `root` (breadth first,
  // each face unfolded across the edge it was reached through), stopping as soon as it
  // holds all n points. Agrees with the hinge charts on every tree edge. Tree and
  // fan-ring charts (the fallbacks) may overlap themselves away from the faces that hold
  // the points: leaving overlapping faces out of them was measured worse (it cut the paths
  // to the points; bones kept 523 -> 1,271 base vertices, cow 317 -> 402).
  bool tree_chart(uint32_t root, int depth, const ParamPoint* pts, int n, Chart* chart) const;
  // The whole fan around base vertex w, opened just before the face of `first` (a point in
  // w's star, or any), plus the faces across its outer edges: for a triangle at w whose
  // other vertices reach one face beyond w's star. Agrees with the fan and hinge charts
  // near w. False if a point is not in it.
  bool fan_ring_chart(uint32_t w, const ParamPoint& first, const ParamPoint* pts, int n, Chart* chart) const;
  // Any chart that holds the points: hinge, else fan around a base vertex, else tree.
  // For 2 to 4 points, a chart that also holds the straight segments between them is
  // preferred (hinge charts are not convex around their corners).
  bool chart_covering(const ParamPoint* pts, int n, Chart* chart, bool canonical) const;

 private:
  // Corners of face g laid flat across edge e of face f (f's corners at fc), keeping g's
  // true edge lengths from its third vertex to the shared edge's ends.
  // The base vertex x != w with p on the spoke (w, x) or at x itself; kNone otherwise.
  uint32_t spoke_end(const ParamPoint& p, uint32_t w) const;
  // Angle of face f at its corner w.
  double apex_angle(uint32_t f, uint32_t w) const;
  std::array<Vec2, 3> unfold_across(uint32_t f, int e, const std::array<Vec2, 3>& fc, uint32_t g) const;
  bool chart_covering_first(const ParamPoint* pts, int n, Chart* chart, bool canonical) const;

  std::vector<Vec3> pos_;
  std::vector<Tri> tris_;
  std::vector<std::array<uint32_t, 3>> nb_;
  std::vector<std::array<Vec2, 3>> layout_;   // own frame: corner 0 at origin, corner 1 on +x
  std::vector<std::array<Vec2, 3>> unfold_;   // neighbour's far vertex across edge e, own frame
  std::vector<std::vector<uint32_t>> vertex_faces_;  // CCW around the vertex
  std::vector<uint8_t> vertex_open_;                 // boundary vertex: no wrap-around
  std::vector<uint8_t> hinge_injective_;             // covering_center skips the others
};

// Inline: called for every point of every chart lookup (6 % of horse's encode samples as a call).
inline FacePlace face_place(const ParamPoint& p) {
  FacePlace at;
  for (int i = 0; i < 3; ++i) {
    if (p.b[i] <= BaseCharts::kOnEdge)
      ++at.zeros, at.zero = i;
    else
      at.corner = i;
  }
  return at;
}

// The image of an input triangle whose vertices have parameters pts (CCW): in a hinge
// chart when one holds them (*center = its face), else in a fan around a base vertex the
// triangle has a corner at (opening CCW like the triangle), else any fan or tree chart
// (*center = kNone, chart in *fan if given). The one definition of a triangle's image:
// folds, distortion, evaluate, invert and the smoothing all use it.
bool triangle_chart_image(const BaseCharts& charts, const ParamPoint pts[3], uint32_t* center, std::array<Vec2, 3>* x,
                          Chart* fan = nullptr);

// sigma_max / sigma_min of the linear map from the 3D triangle (p0, p1, p2) to its planar
// image x; +inf for a folded or degenerate image.
double stretch_ratio(const Vec3& p0, const Vec3& p1, const Vec3& p2, const std::array<Vec2, 3>& x);

// Plane position of p in a chart given as faces + corners; points on an edge or corner
// are accepted through any chart face sharing it (the first such face).
bool chart_position(const BaseCharts& charts, const Chart& chart, const ParamPoint& p, Vec2* q);
// Parameter point at q: the chart face with the largest minimum barycentric; false if q
// is outside all of them by more than `tolerance` (in barycentric units).
bool chart_locate(const Chart& chart, const Vec2& q, ParamPoint* p, double tolerance = 1e-9);

}  // namespace nmsh
