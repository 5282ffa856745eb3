#include "codec/param/regular_parameterization.h"

#include <algorithm>
#include <cmath>

namespace nmsh {

namespace {
using Bary = std::array<double, 3>;

Bary mid(const Bary& a, const Bary& b) { return {(a[0] + b[0]) * 0.5, (a[1] + b[1]) * 0.5, (a[2] + b[2]) * 0.5}; }

// Barycentrics of q in the planar triangle (a, b, c).
Bary planar_bary(Vec2 q, Vec2 a, Vec2 b, Vec2 c) {
  const double d = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
  if (std::fabs(d) < 1e-300) return {-1, -1, -1};
  const double l1 = ((q.x - a.x) * (c.y - a.y) - (c.x - a.x) * (q.y - a.y)) / d;
  const double l2 = ((b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y)) / d;
  return {1 - l1 - l2, l1, l2};
}

// Third corner of a triangle with base (a, b) in the plane, at distances la from a and
// lb from b, on the left of a->b.
Vec2 place_apex(Vec2 a, Vec2 b, double la, double lb) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double L = std::sqrt(dx * dx + dy * dy);
  const double x = (la * la - lb * lb + L * L) / (2 * L);
  const double h = std::sqrt(std::max(0.0, la * la - x * x));
  return {a.x + (dx * x - dy * h) / L, a.y + (dy * x + dx * h) / L};
}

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
  // Incident faces of each base vertex in fan order (a boundary fan starts at its boundary).
  vertex_faces_.assign(BV, {});
  std::vector<std::vector<std::array<uint32_t, 3>>> fans(BV);  // (face, next corner, prev corner)
  for (uint32_t t = 0; t < base_.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const Tri& f = base_.triangles[t];
      fans[f[k]].push_back({t, f[(k + 1) % 3], f[(k + 2) % 3]});
    }
  for (size_t v = 0; v < BV; ++v) {
    auto& fan = fans[v];
    if (fan.empty()) continue;
    size_t start = 0;
    for (size_t i = 0; i < fan.size(); ++i) {
      bool has_prev = false;
      for (auto& g : fan) has_prev |= g[2] == fan[i][1];
      if (!has_prev) { start = i; break; }
    }
    std::vector<bool> used(fan.size(), false);
    size_t cur = start;
    for (size_t n = 0; n < fan.size(); ++n) {
      used[cur] = true;
      vertex_faces_[v].push_back(fan[cur][0]);
      size_t next = fan.size();
      for (size_t i = 0; i < fan.size(); ++i)
        if (!used[i] && fan[i][1] == fan[cur][2]) next = i;
      if (next == fan.size()) break;
      cur = next;
    }
  }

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

bool RegularParameterization::hinge_chart(uint32_t face, Chart* chart) const {
  const Tri& f = base_.triangles[face];
  const auto& P = base_.positions;
  chart->faces.assign(1, face);
  const Vec2 a{0, 0}, b{norm(P[f[1]] - P[f[0]]), 0};
  const Vec2 c = place_apex(a, b, norm(P[f[2]] - P[f[0]]), norm(P[f[2]] - P[f[1]]));
  chart->uv.assign(1, {a, b, c});
  const Vec2 corner[3] = {a, b, c};
  for (int k = 0; k < 3; ++k) {
    const uint32_t e = base_topo_.face_edges[face][k];
    const auto ef = base_topo_.edge_faces[e];
    const uint32_t g = ef[0] == face ? ef[1] : ef[0];
    if (g == kNoFace) continue;
    const uint32_t va = f[k], vb = f[(k + 1) % 3];
    const Tri& gt = base_.triangles[g];
    std::array<Vec2, 3> guv;
    for (int j = 0; j < 3; ++j) {
      if (gt[j] == va) guv[j] = corner[k];
      else if (gt[j] == vb) guv[j] = corner[(k + 1) % 3];
      else  // apex of the neighbour lies on the right of va->vb, i.e. left of vb->va
        guv[j] = place_apex(corner[(k + 1) % 3], corner[k], norm(P[gt[j]] - P[vb]), norm(P[gt[j]] - P[va]));
    }
    chart->faces.push_back(g);
    chart->uv.push_back(guv);
  }
  return true;
}

bool RegularParameterization::star_chart(uint32_t v, Chart* chart) const {
  const auto& faces = vertex_faces_[v];
  if (faces.empty()) return false;
  const auto& P = base_.positions;
  // Corner angles at v and fan neighbours.
  std::vector<uint32_t> ring;  // ring[i], ring[i+1] are the other corners of faces[i]
  std::vector<double> angle;
  double total = 0;
  for (uint32_t t : faces) {
    const Tri& f = base_.triangles[t];
    int k = f[0] == v ? 0 : (f[1] == v ? 1 : 2);
    const uint32_t x = f[(k + 1) % 3], y = f[(k + 2) % 3];
    if (ring.empty()) ring.push_back(x);
    ring.push_back(y);
    const Vec3 ex = P[x] - P[v], ey = P[y] - P[v];
    const double ang = std::atan2(norm(cross(ex, ey)), dot(ex, ey));
    angle.push_back(ang);
    total += ang;
  }
  const bool closed = ring.front() == ring.back() && faces.size() > 2;
  const double a = (closed ? 2 * M_PI : M_PI) / total;
  std::vector<Vec2> uv(ring.size());
  double theta = 0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const double r = std::pow(norm(P[ring[i]] - P[v]), a);
    uv[i] = {r * std::cos(a * theta), r * std::sin(a * theta)};
    if (i < angle.size()) theta += angle[i];
  }
  chart->faces.clear();
  chart->uv.clear();
  for (size_t i = 0; i < faces.size(); ++i) {
    const Tri& f = base_.triangles[faces[i]];
    std::array<Vec2, 3> fuv;
    for (int j = 0; j < 3; ++j) {
      if (f[j] == v) fuv[j] = {0, 0};
      else if (f[j] == ring[i]) fuv[j] = uv[i];
      else fuv[j] = uv[i + 1];
    }
    chart->faces.push_back(faces[i]);
    chart->uv.push_back(fuv);
  }
  return true;
}

bool RegularParameterization::to_plane(const Chart& chart, const ParamPoint& p, Vec2* q) const {
  for (size_t i = 0; i < chart.faces.size(); ++i)
    if (chart.faces[i] == p.face) {
      const auto& uv = chart.uv[i];
      *q = {uv[0].x * p.b[0] + uv[1].x * p.b[1] + uv[2].x * p.b[2], uv[0].y * p.b[0] + uv[1].y * p.b[1] + uv[2].y * p.b[2]};
      return true;
    }
  // On an edge or corner of its face: find a chart face sharing that edge / corner.
  const double eps = 1e-12;
  const Tri& f = base_.triangles[p.face];
  int nonzero[3], n = 0;
  for (int k = 0; k < 3; ++k)
    if (p.b[k] > eps) nonzero[n++] = k;
  if (n == 3 || n == 0) return false;
  for (size_t i = 0; i < chart.faces.size(); ++i) {
    const Tri& g = base_.triangles[chart.faces[i]];
    Vec2 acc{0, 0};
    int found = 0;
    for (int m = 0; m < n; ++m)
      for (int j = 0; j < 3; ++j)
        if (g[j] == f[nonzero[m]]) {
          acc.x += chart.uv[i][j].x * p.b[nonzero[m]];
          acc.y += chart.uv[i][j].y * p.b[nonzero[m]];
          ++found;
        }
    if (found == n) {
      double s = 0;
      for (int m = 0; m < n; ++m) s += p.b[nonzero[m]];
      *q = {acc.x / s, acc.y / s};
      return true;
    }
  }
  return false;
}

bool RegularParameterization::from_plane(const Chart& chart, Vec2 q, ParamPoint* p) const {
  double best = -1e300;
  size_t best_i = 0;
  Bary best_b{};
  for (size_t i = 0; i < chart.faces.size(); ++i) {
    const Bary b = planar_bary(q, chart.uv[i][0], chart.uv[i][1], chart.uv[i][2]);
    const double m = std::min({b[0], b[1], b[2]});
    if (m > best) { best = m; best_i = i; best_b = b; }
  }
  if (best < -1e-9) return false;
  for (double& x : best_b) x = std::max(x, 0.0);
  const double s = best_b[0] + best_b[1] + best_b[2];
  for (double& x : best_b) x /= s;
  *p = {chart.faces[best_i], best_b};
  return true;
}

bool RegularParameterization::chart_for(const ParamPoint* pts, int n, Chart* chart) const {
  Vec2 q;
  auto covers = [&](const Chart& c) {
    for (int i = 0; i < n; ++i)
      if (!to_plane(c, pts[i], &q)) return false;
    return true;
  };
  for (int i = 0; i < n; ++i) {
    if (pts[i].face >= base_.triangles.size()) return false;
    if (hinge_chart(pts[i].face, chart) && covers(*chart)) return true;
  }
  for (int k = 0; k < 3; ++k)
    if (star_chart(base_.triangles[pts[0].face][k], chart) && covers(*chart)) return true;
  return false;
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
