// Area distortion and stretch of a parameterization over a base mesh, measured the way the
// remesher sees it: the remesher refines every base face uniformly into 4^L triangles, so
// an input region that gets a small share of a base face's parameter area is undersampled.
//
// The parameter domain is measured in "face units": every base face gets the same area,
// (surface area of the input) / (number of base faces). Per input triangle t (image in its
// canonical chart, home face f = the base face holding its centroid):
//   area distortion rho_t = 3D area / parameter area (face units) = Gamma * gamma,
//   Gamma >= gamma: singular values of the Jacobian parameter -> surface (Sander et al.
//   2001), so Gamma is how much longer than average a remesh edge is there.
// A uniform map over equal base faces has rho = Gamma = gamma = 1 everywhere.
#pragma once
#include <array>
#include <vector>

#include "codec/param/base_charts.h"
#include "common/mesh.h"

namespace nmsh {

// Singular values (Gamma >= gamma) of the linear map from the planar triangle q to the 3D
// triangle (p0, p1, p2). False for a folded or degenerate q.
bool sander_singular_values(const Vec3& p0, const Vec3& p1, const Vec3& p2, const std::array<Vec2, 3>& q,
                            double* big, double* small);

struct StretchStats {
  // Sander's L2 stretch of the whole map: sqrt(sum A3d (Gamma^2 + gamma^2)/2 / sum A3d) in
  // face units (1 = area-uniform isometry; >= 1 always).
  double l2 = 0;
  // Per-triangle Gamma (L-infinity stretch), quantiles weighted by 3D area (fraction of the
  // surface), and the maximum.
  double linf_median = 0, linf_p99 = 0, linf_max = 0;
  // Area distortion rho, area-weighted quantiles; rho_max also over the 1/rho side.
  double area_median = 0, area_p99 = 0, area_max = 0;
  // Fraction of the surface area with rho > 4 (remesh edges there > 2x the average length).
  double area_over4_fraction = 0;
  size_t measured = 0, skipped = 0;  // triangles with a valid image / without
};

// The base face holding the centroid of a triangle image x computed by
// triangle_chart_image (hinge centre `center`, or the chart `fan` when center is kNone):
// the face whose uniform refinement samples the triangle. `fallback` if none is found.
uint32_t image_home_face(const BaseCharts& charts, uint32_t center, const Chart& fan, const std::array<Vec2, 3>& x,
                         uint32_t fallback);

// Singular values of input triangle t's map parameter -> surface, in face units (every
// base face of area `unit`, face_unit_area). False if t has no image or it is folded.
bool triangle_stretch(const Mesh& input, const BaseCharts& charts, const std::vector<ParamPoint>& params,
                      double unit, uint32_t t, Chart* scratch, double* big, double* small);
double face_unit_area(const Mesh& input, const BaseCharts& charts);

StretchStats measure_stretch(const Mesh& input, const BaseCharts& charts, const std::vector<ParamPoint>& params);

}  // namespace nmsh
