// Feature curves of the input: its boundary edges and (optionally) its crease edges, as
// polylines a walk can follow. The remesher places an odd vertex that must stay on such a
// curve where the curve crosses the plane normal to its coarse edge (the 1D normal mesh of
// the curve): its tangential component is then zero, and on a straight crease all three.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "codec/param/parameterization.h"
#include "common/mesh.h"

namespace nmsh {

class FeatureCurves {
 public:
  // The boundary edges of m, and its interior edges whose dihedral angle exceeds
  // crease_angle_deg (<= 0: no creases).
  FeatureCurves(const Mesh& m, double crease_angle_deg);

  // Whether half-edge h (3t + i) lies on a crease (not a boundary).
  bool is_crease(uint32_t h) const { return edge_of_half_[h] != kNone && crease_[edge_of_half_[h]]; }

  // From s (a point on a feature edge of s.face), walks both ways along its curve to where
  // dot(x - origin, dir) = 0, passing only vertices where the curve goes on (exactly two
  // feature edges: no corner, no curve end) and within max_arc of arc length; the nearer
  // crossing along the curve. False when there is none.
  bool cross_plane(const SurfacePoint& s, const Vec3& origin, const Vec3& dir, double max_arc,
                   SurfacePoint* hit, Vec3* position) const;

 private:
  static constexpr uint32_t kNone = ~0u;
  const Mesh& mesh_;
  std::vector<uint32_t> edge_of_half_;                 // half-edge -> feature edge, or kNone
  std::vector<uint32_t> half_of_edge_;                 // feature edge -> one of its half-edges
  std::vector<uint8_t> crease_;                        // feature edge -> 1: a crease, 0: a boundary
  std::vector<uint8_t> vertex_degree_;                 // feature edges at a vertex (saturates at 3)
  std::vector<std::array<uint32_t, 2>> vertex_edges_;  // the first two of them
};

}  // namespace nmsh
