#include "codec/param/regular_parameterization.h"

#include <algorithm>
#include <cmath>

namespace nmsh {

namespace {
using Bary = std::array<double, 3>;

Bary mid(const Bary& a, const Bary& b) { return {(a[0] + b[0]) * 0.5, (a[1] + b[1]) * 0.5, (a[2] + b[2]) * 0.5}; }

// Child k of a triangle for a point with barycentrics b; b is rewritten in the child.
int descend(Bary& b) {
  if (b[0] >= 0.5) { b = {1 - 2 * b[1] - 2 * b[2], 2 * b[1], 2 * b[2]}; return 0; }
  if (b[1] >= 0.5) { b = {2 * b[0], 1 - 2 * b[0] - 2 * b[2], 2 * b[2]}; return 1; }
  if (b[2] >= 0.5) { b = {2 * b[0], 2 * b[1], 1 - 2 * b[0] - 2 * b[1]}; return 2; }
  b = {1 - 2 * b[2], 1 - 2 * b[0], 1 - 2 * b[1]};
  return 3;
}
}  // namespace

RegularParameterization::RegularParameterization(const Mesh& base, int levels, const ShapeFunction& shape)
    : base_(base), levels_(levels) {
  std::string err;
  build_base_topology(base_.triangles, static_cast<uint32_t>(base_.positions.size()), &base_topo_, &err);
  const size_t BV = base_.positions.size();
  // Refine, tracking each triangle's corners as barycentrics in its base face.
  LevelTopology topo = base_topo_;
  tri_corner_bary_.resize(base_.triangles.size());
  for (auto& c : tri_corner_bary_) c = {Bary{1, 0, 0}, Bary{0, 1, 0}, Bary{0, 0, 1}};
  for (int l = 0; l < levels; ++l) {
    LevelTopology fine;
    refine_topology(topo, &fine);
    std::vector<std::array<Bary, 3>> fine_bary(fine.triangles.size());
    for (size_t t = 0; t < topo.triangles.size(); ++t) {
      const auto& c = tri_corner_bary_[t];
      const Bary m0 = mid(c[0], c[1]), m1 = mid(c[1], c[2]), m2 = mid(c[2], c[0]);
      fine_bary[4 * t + 0] = {c[0], m0, m2};
      fine_bary[4 * t + 1] = {m0, c[1], m1};
      fine_bary[4 * t + 2] = {m2, m1, c[2]};
      fine_bary[4 * t + 3] = {m0, m1, m2};
    }
    topo = std::move(fine);
    tri_corner_bary_ = std::move(fine_bary);
  }
  input_.triangles = topo.triangles;
  input_.positions.assign(topo.vertex_count, Vec3{});
  vertex_params_.assign(topo.vertex_count, ParamPoint{});
  std::vector<bool> seen(topo.vertex_count, false);
  for (uint32_t t = 0; t < input_.triangles.size(); ++t) {
    const uint32_t bf = t >> (2 * levels_);
    const Tri& btri = base_.triangles[bf];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = input_.triangles[t][k];
      if (seen[v]) continue;
      seen[v] = true;
      const Bary& b = tri_corner_bary_[t][k];
      vertex_params_[v] = {bf, b};
      const Vec3 flat = base_.positions[btri[0]] * b[0] + base_.positions[btri[1]] * b[1] + base_.positions[btri[2]] * b[2];
      input_.positions[v] = shape(flat);
    }
  }
  base_origin_.resize(BV);
  for (size_t v = 0; v < BV; ++v) base_origin_[v] = static_cast<uint32_t>(v);  // refinement keeps even numbers
  // Base vertices lie on R: use R's positions for the base mesh.
  for (size_t v = 0; v < BV; ++v) base_.positions[v] = input_.positions[v];
  charts_ = BaseCharts(base_);
  stats_.base_vertices = BV;
  stats_.base_faces = base_.triangles.size();
}

bool RegularParameterization::evaluate(const ParamPoint& p, SurfacePoint* s, Vec3* pos) const {
  if (p.face >= base_.triangles.size()) return false;
  Bary b = p.b;
  uint32_t t = p.face;
  for (int l = 0; l < levels_; ++l) t = 4 * t + static_cast<uint32_t>(descend(b));
  for (double& x : b) x = std::clamp(x, 0.0, 1.0);
  const double sum = b[0] + b[1] + b[2];
  for (double& x : b) x /= sum;
  if (s) *s = {t, b};
  if (pos) {
    const Tri& f = input_.triangles[t];
    *pos = input_.positions[f[0]] * b[0] + input_.positions[f[1]] * b[1] + input_.positions[f[2]] * b[2];
  }
  return true;
}

bool RegularParameterization::invert(const SurfacePoint& s, ParamPoint* p) const {
  if (s.face >= input_.triangles.size()) return false;
  const auto& c = tri_corner_bary_[s.face];
  p->face = s.face >> (2 * levels_);
  for (int k = 0; k < 3; ++k) p->b[k] = c[0][k] * s.b[0] + c[1][k] * s.b[1] + c[2][k] * s.b[2];
  return true;
}

bool RegularParameterization::chart_for(const ParamPoint* pts, int n, Chart* chart) const {
  for (int i = 0; i < n; ++i)
    if (pts[i].face >= base_.triangles.size()) return false;
  return charts_.chart_covering(pts, n, chart, true);
}

bool RegularParameterization::to_plane(const Chart& chart, const ParamPoint& p, Vec2* q) const {
  return chart_position(charts_, chart, p, q);
}

bool RegularParameterization::from_plane(const Chart& chart, Vec2 q, ParamPoint* p) const {
  return chart_locate(chart, q, p);
}

Mesh icosahedron(double radius) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  Mesh m;
  m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& p : m.positions) p = p * (radius / norm(p));
  m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  return m;
}

std::unique_ptr<RegularParameterization> make_sphere(int input_levels) {
  return std::make_unique<RegularParameterization>(icosahedron(), input_levels,
                                                   [](const Vec3& p) { return p / norm(p); });
}

std::unique_ptr<RegularParameterization> make_zone_sphere(int input_levels, double amplitude) {
  auto shape = [amplitude](const Vec3& p) {
    const Vec3 d = p / norm(p);
    const double theta = std::atan2(d.y, d.x) + M_PI;  // [0, 2pi): along the equator
    const double k0 = 4, k1 = 40;                       // waves per turn at the start / end
    const double phase = k0 * theta + (k1 - k0) * theta * theta / (4 * M_PI);
    const double zone = (1 - d.z * d.z) * (1 - d.z * d.z);
    const double seam = std::sin(theta / 2) * std::sin(theta / 2);
    return d * (1 + amplitude * zone * seam * std::sin(phase));
  };
  return std::make_unique<RegularParameterization>(icosahedron(), input_levels, shape);
}

}  // namespace nmsh
