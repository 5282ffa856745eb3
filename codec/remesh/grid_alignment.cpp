#include "codec/remesh/grid_alignment.h"

#include <cmath>

namespace nmsh {

namespace {

// Area-weighted mean over faces of (rounding displacement . unit face normal)^2, its three
// corners averaged, divided by step^2.
double relative_plane_error(const Mesh& m, const std::vector<Vec3>& normals, const std::vector<double>& areas,
                            const Vec3& origin, double step) {
  std::vector<Vec3> r(m.positions.size());
  for (size_t v = 0; v < r.size(); ++v) {
    const Vec3 d = (m.positions[v] - origin) / step;
    r[v] = Vec3{std::round(d.x) - d.x, std::round(d.y) - d.y, std::round(d.z) - d.z};
  }
  double sum = 0, area = 0;
  for (size_t f = 0; f < m.triangles.size(); ++f) {
    if (!(areas[f] > 0)) continue;
    double e = 0;
    for (uint32_t v : m.triangles[f]) e += dot(r[v], normals[f]) * dot(r[v], normals[f]);
    sum += areas[f] * e / 3;
    area += areas[f];
  }
  return area > 0 ? sum / area : 0;
}

}  // namespace

double aligned_grid_step(const Mesh& mesh, const Vec3& origin, double step, double window, int candidates) {
  if (!(step > 0) || candidates < 2 || mesh.triangles.empty()) return step;
  std::vector<Vec3> normals(mesh.triangles.size());
  std::vector<double> areas(mesh.triangles.size());
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Tri& t = mesh.triangles[f];
    const Vec3 n = cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
    areas[f] = norm(n);
    normals[f] = areas[f] > 0 ? n / areas[f] : Vec3{0, 0, 0};
  }
  double best = step, best_error = relative_plane_error(mesh, normals, areas, origin, step);
  // A coarser step must beat `step` clearly: noise-level gains would only move the step.
  constexpr double kMinGain = 0.9;
  for (int i = 1; i < candidates; ++i) {
    const double s = step * (1 - window * i / (candidates - 1));
    const double e = relative_plane_error(mesh, normals, areas, origin, s);
    if (e < kMinGain * best_error) best_error = e, best = s;
  }
  return best;
}

}  // namespace nmsh
