#include "codec/param/base_charts.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace nmsh {
namespace {
}

std::array<double, 3> planar_barycentrics(const std::array<Vec2, 3>& c, const Vec2& q) {
  const double d = orient2(c[0], c[1], c[2]);
  if (d == 0) return {-1e300, -1e300, -1e300};
  return {orient2(q, c[1], c[2]) / d, orient2(c[0], q, c[2]) / d, orient2(c[0], c[1], q) / d};
}

uint32_t BaseCharts::spoke_end(const ParamPoint& p, uint32_t w) const {
  const FacePlace at = face_place(p);
  const Tri& t = tris_[p.face];
  if (at.zeros == 2) return t[at.corner] != w ? t[at.corner] : kNone;
  if (at.zeros != 1) return kNone;
  const uint32_t e1 = t[(at.zero + 1) % 3], e2 = t[(at.zero + 2) % 3];
  return e1 == w ? e2 : (e2 == w ? e1 : kNone);
}

BaseCharts::BaseCharts(const Mesh& base) : pos_(base.positions), tris_(base.triangles) {
  const size_t nf = tris_.size();
  nb_.assign(nf, {kNone, kNone, kNone});
  std::unordered_map<uint64_t, uint32_t> directed;
  directed.reserve(nf * 3);
  for (uint32_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) directed[(uint64_t(tris_[f][e]) << 32) | tris_[f][(e + 1) % 3]] = f;
  for (uint32_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = tris_[f][(e + 1) % 3], b = tris_[f][(e + 2) % 3];
      auto it = directed.find((uint64_t(b) << 32) | a);
      if (it != directed.end()) nb_[f][e] = it->second;
    }
  layout_.resize(nf);
  for (uint32_t f = 0; f < nf; ++f) {
    const Vec3 p0 = pos_[tris_[f][0]], e1 = pos_[tris_[f][1]] - p0, e2 = pos_[tris_[f][2]] - p0;
    const double l = std::max(norm(e1), 1e-300);
    layout_[f] = {Vec2{0, 0}, Vec2{l, 0}, Vec2{dot(e2, e1) / l, norm(cross(e1, e2)) / l}};
  }
  unfold_.resize(nf);
  for (uint32_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const uint32_t g = nb_[f][e];
      if (g == kNone) continue;
      const uint32_t va = tris_[f][(e + 1) % 3], vb = tris_[f][(e + 2) % 3];
      uint32_t vd = tris_[g][0];
      for (uint32_t w : tris_[g])
        if (w != va && w != vb) vd = w;
      const Vec2 A = layout_[f][(e + 1) % 3], B = layout_[f][(e + 2) % 3];
      const double a = norm(pos_[vd] - pos_[va]), b = norm(pos_[vd] - pos_[vb]);
      const double c = std::max(std::hypot(B.x - A.x, B.y - A.y), 1e-300);
      const double x = (a * a - b * b + c * c) / (2 * c), h = std::sqrt(std::max(0.0, a * a - x * x));
      const Vec2 t{(B.x - A.x) / c, (B.y - A.y) / c};
      unfold_[f][e] = {A.x + x * t.x + h * t.y, A.y + x * t.y - h * t.x};
    }
  vertex_faces_.assign(pos_.size(), {});
  vertex_open_.assign(pos_.size(), 0);
  for (uint32_t f = 0; f < nf; ++f)
    for (uint32_t w : tris_[f]) vertex_faces_[w].push_back(f);
  // Order each star CCW: face (w, a, b) is followed by the face (w, b, .).
  for (uint32_t w = 0; w < pos_.size(); ++w) {
    auto& fs = vertex_faces_[w];
    const size_t k = fs.size();
    if (k < 2) continue;
    auto ab = [&](uint32_t f, int which) {
      const Tri& t = tris_[f];
      const int c = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
      return t[(c + 1 + which) % 3];
    };
    size_t start = 0;
    for (size_t i = 0; i < k; ++i) {
      bool has_pred = false;
      for (size_t j = 0; j < k && !has_pred; ++j) has_pred = ab(fs[j], 1) == ab(fs[i], 0);
      if (!has_pred) start = i, vertex_open_[w] = 1;
    }
    std::vector<uint32_t> ordered{fs[start]};
    std::vector<uint8_t> used(k, 0);
    used[start] = 1;
    while (ordered.size() < k) {
      const uint32_t b = ab(ordered.back(), 1);
      size_t nxt = k;
      for (size_t j = 0; j < k; ++j)
        if (!used[j] && ab(fs[j], 0) == b) nxt = j;
      if (nxt == k) break;
      used[nxt] = 1;
      ordered.push_back(fs[nxt]);
    }
    if (ordered.size() == k) fs = ordered;
  }
  // A hinge chart is injective when, at each corner, the face and its two neighbours there
  // turn less than a full turn (faces sharing a corner occupy their own sectors around it,
  // and every two faces of a hinge share a corner).
  hinge_injective_.assign(nf, 1);
  for (uint32_t f = 0; f < nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const uint32_t w = tris_[f][c];
      double turn = apex_angle(f, w);
      for (int e : {(c + 1) % 3, (c + 2) % 3})
        if (nb_[f][e] != kNone) turn += apex_angle(nb_[f][e], w);
      if (turn > kMaxFanSpan) hinge_injective_[f] = 0;
    }
}

bool chart_position(const BaseCharts& charts, const Chart& chart, const ParamPoint& p, Vec2* q) {
  if (p.face >= charts.num_faces()) return false;
  for (size_t i = 0; i < chart.faces.size(); ++i)
    if (chart.faces[i] == p.face) {
      *q = planar_combine(chart.uv[i], p.b);
      return true;
    }
  const FacePlace at = face_place(p);
  const int nz = at.zeros, zi = at.zero, nzi = at.corner;
  const Tri& pt = charts.tri(p.face);
  if (nz == 1) {
    const uint32_t g = charts.neighbor(p.face, zi);
    for (size_t i = 0; i < chart.faces.size(); ++i) {
      if (chart.faces[i] != g) continue;
      std::array<double, 3> b{0, 0, 0};
      for (int k = 1; k <= 2; ++k) {
        const int j = (zi + k) % 3;
        for (int m = 0; m < 3; ++m)
          if (charts.tri(g)[m] == pt[j]) b[m] += p.b[j];
      }
      *q = planar_combine(chart.uv[i], b);
      return true;
    }
    return false;
  }
  if (nz == 2 && nzi >= 0) {
    const uint32_t w = pt[nzi];
    for (size_t i = 0; i < chart.faces.size(); ++i)
      for (int k = 0; k < 3; ++k)
        if (charts.tri(chart.faces[i])[k] == w) {
          *q = chart.uv[i][k];
          return true;
        }
  }
  return false;
}

bool chart_locate(const Chart& chart, const Vec2& q, ParamPoint* p, double tolerance) {
  double best = -1e300;
  size_t bi = 0;
  std::array<double, 3> bb{1, 0, 0};
  for (size_t i = 0; i < chart.faces.size(); ++i) {
    const auto b = planar_barycentrics(chart.uv[i], q);
    const double mn = std::min({b[0], b[1], b[2]});
    if (mn > best + 1e-14) best = mn, bi = i, bb = b;
  }
  if (chart.faces.empty() || best < -tolerance) return false;
  for (double& x : bb) x = std::max(x, 0.0);
  const double s = bb[0] + bb[1] + bb[2];
  for (double& x : bb) x /= s;
  p->face = chart.faces[bi];
  p->b = bb;
  return true;
}

bool BaseCharts::fan_chart(uint32_t w, const ParamPoint* pts, int n, Chart* chart, bool ccw_from_first) const {
  if (w >= vertex_faces_.size() || vertex_faces_[w].empty()) return false;
  const auto& fs = vertex_faces_[w];
  const int k = int(fs.size());
  auto index_of = [&](uint32_t f) {
    for (int i = 0; i < k; ++i)
      if (fs[i] == f) return i;
    return -1;
  };
  std::vector<int> used;
  std::vector<std::pair<int, ParamPoint>> point_face;  // star index of each non-centre point
  for (int i = 0; i < n; ++i) {
    const ParamPoint& p = pts[i];
    if (p.face >= tris_.size()) return false;
    int idx = index_of(p.face);
    if (ccw_from_first && (i == 0 || i == n - 1)) {
      // A corner x next to w starts (ends) the wedge at the spoke (w, x): the face where x
      // comes right after (before) w.
      // Likewise a point on a spoke (w, x).
      const uint32_t x = spoke_end(p, w);
      if (x != kNone) {
        for (int j = 0; j < k; ++j) {
          const Tri& t = tris_[fs[j]];
          const int cw = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
          if (t[(cw + (i == 0 ? 1 : 2)) % 3] == x) idx = j;
        }
      }
    }
    if (idx < 0) {
      const FacePlace at = face_place(p);
      if (at.zeros == 1) idx = index_of(nb_[p.face][at.zero]);
      if (at.zeros == 2) {
        const uint32_t x = tris_[p.face][at.corner];
        if (x == w) continue;  // the centre is in every face of the fan
        for (int j = 0; j < k && idx < 0; ++j)
          for (uint32_t y : tris_[fs[j]])
            if (y == x) idx = j;
      }
    }
    if (idx < 0) return false;
    used.push_back(idx);
    point_face.push_back({idx, p});
  }
  const int from = used.empty() ? 0 : used.front(), to = used.empty() ? 0 : used.back();
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  int first = 0, count = k;
  if (used.empty()) {
    count = 1;
  } else if (ccw_from_first) {
    first = from;
    count = (to - from + k) % k + 1;
    if (vertex_open_[w] && to < from) return false;
  } else if (vertex_open_[w]) {
    first = used.front();
    count = used.back() - used.front() + 1;
  } else {
    // Cut the cycle at the widest angular gap between the points (their polar angles
    // around w in the isometric unfolding), so straight segments between them stay inside.
    std::vector<double> cum(k + 1, 0.0);
    for (int j = 0; j < k; ++j) {
      const Tri& t = tris_[fs[j]];
      const int cw = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
      const Vec3 da = pos_[t[(cw + 1) % 3]] - pos_[w], db = pos_[t[(cw + 2) % 3]] - pos_[w];
      cum[j + 1] = cum[j] + std::atan2(norm(cross(da, db)), dot(da, db));
    }
    std::vector<std::pair<double, int>> polar;  // (angle, face index)
    for (size_t i = 0; i < point_face.size(); ++i) {
      const int j = point_face[i].first;
      const ParamPoint& p = point_face[i].second;
      const Tri& t = tris_[fs[j]];
      const int cw = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
      const Vec3 da = pos_[t[(cw + 1) % 3]] - pos_[w], db = pos_[t[(cw + 2) % 3]] - pos_[w];
      const double la = norm(da), lb = norm(db), th = cum[j + 1] - cum[j];
      // Barycentrics of the point in fs[j] (it may come through an edge of another face).
      double wa = 0, wb = 0;
      for (int c = 0; c < 3; ++c) {
        if (tris_[p.face][c] == t[(cw + 1) % 3]) wa = p.b[c];
        if (tris_[p.face][c] == t[(cw + 2) % 3]) wb = p.b[c];
      }
      const double x = wa * la + wb * lb * std::cos(th), y = wb * lb * std::sin(th);
      polar.push_back({cum[j] + std::clamp(std::atan2(y, x), 0.0, th), j});
    }
    std::sort(polar.begin(), polar.end());
    double best_gap = -1;
    int from = 0, to = 0;
    for (size_t i = 0; i < polar.size(); ++i) {
      const size_t nx = (i + 1) % polar.size();
      const double g = (nx == 0 ? polar[0].first + cum[k] : polar[nx].first) - polar[i].first;
      if (g > best_gap) best_gap = g, from = polar[nx].second, to = polar[i].second;
    }
    first = from;
    count = (to - from + k) % k + 1;
  }
  chart->faces.clear();
  chart->uv.clear();
  // The unfolding is injective exactly when the faces' angles at w sum to less than a full
  // turn (each face then owns its own sector around w). A wider fan (a saddle, or a
  // boundary vertex whose faces turn more than 360 degrees) would lay its last faces over
  // its first ones, and a point located in the chart could land in the wrong face: such a
  // fan is laid out with all its angles at w scaled to fit (kMaxFanSpan), as MAPS
  // flattens its 1-rings.
  double span = 0;
  for (int s = 0; s < count; ++s) span += apex_angle(fs[(first + s) % k], w);
  if (span > kMaxFanSpan) {
    const double scale = kMaxFanSpan / span;
    double angle = 0;
    for (int s = 0; s < count; ++s) {
      const uint32_t f = fs[(first + s) % k];
      const Tri& t = tris_[f];
      const int cw = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
      const double ra = norm(pos_[t[(cw + 1) % 3]] - pos_[w]), rd = norm(pos_[t[(cw + 2) % 3]] - pos_[w]);
      const double next = angle + scale * apex_angle(f, w);
      std::array<Vec2, 3> c;
      c[cw] = {0, 0};
      c[(cw + 1) % 3] = {ra * std::cos(angle), ra * std::sin(angle)};
      c[(cw + 2) % 3] = {rd * std::cos(next), rd * std::sin(next)};
      chart->faces.push_back(f);
      chart->uv.push_back(c);
      angle = next;
    }
    return true;
  }
  for (int s = 0; s < count; ++s) {
    const uint32_t f = fs[(first + s) % k];
    std::array<Vec2, 3> c;
    if (s == 0) {
      c = layout_[f];
    } else {
      // Attach f to the previous face across their shared edge (w, a_f).
      const uint32_t prev = chart->faces.back();
      const auto& pc = chart->uv.back();
      const Tri& pt = tris_[prev];
      const Tri& t = tris_[f];
      const int cw = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
      const uint32_t a = t[(cw + 1) % 3], d = t[(cw + 2) % 3];
      Vec2 A{}, B{};
      for (int j = 0; j < 3; ++j) {
        if (pt[j] == a) A = pc[j];
        if (pt[j] == w) B = pc[j];
      }
      // In prev the edge runs a -> w (CCW), so f's far vertex lies to its right.
      const double la = norm(pos_[d] - pos_[a]), lb = norm(pos_[d] - pos_[w]);
      const double lc = std::max(std::hypot(B.x - A.x, B.y - A.y), 1e-300);
      const double x = (la * la - lb * lb + lc * lc) / (2 * lc), h = std::sqrt(std::max(0.0, la * la - x * x));
      const Vec2 tt{(B.x - A.x) / lc, (B.y - A.y) / lc};
      c[cw] = B;
      c[(cw + 1) % 3] = A;
      c[(cw + 2) % 3] = {A.x + x * tt.x + h * tt.y, A.y + x * tt.y - h * tt.x};
    }
    chart->faces.push_back(f);
    chart->uv.push_back(c);
  }
  return true;
}

double BaseCharts::apex_angle(uint32_t f, uint32_t w) const {
  const Tri& t = tris_[f];
  const int cw = t[0] == w ? 0 : (t[1] == w ? 1 : 2);
  const Vec3 da = pos_[t[(cw + 1) % 3]] - pos_[w], db = pos_[t[(cw + 2) % 3]] - pos_[w];
  return std::atan2(norm(cross(da, db)), dot(da, db));
}

bool BaseCharts::any_fan_chart(const ParamPoint* pts, int n, Chart* chart) const {
  if (n <= 0) return false;
  // Clean: every point on a spoke (w, x) has both faces of the spoke in the fan, so it is
  // not placed through one side only.
  auto clean = [&](uint32_t w, const Chart& ch) {
    for (int i = 0; i < n; ++i) {
      const uint32_t x = spoke_end(pts[i], w);
      if (x == kNone) continue;
      int sides = 0;
      for (uint32_t f : ch.faces) {
        bool hw = false, hx = false;
        for (uint32_t y : tris_[f]) hw |= y == w, hx |= y == x;
        sides += hw && hx;
      }
      if (sides == 1) return false;
    }
    return true;
  };
  std::vector<uint32_t> tried;
  Chart cand_chart;
  bool have = false;
  for (int i = 0; i < n; ++i) {
    if (pts[i].face >= tris_.size()) return false;
    uint32_t cand[3] = {tris_[pts[i].face][0], tris_[pts[i].face][1], tris_[pts[i].face][2]};
    std::sort(cand, cand + 3);
    for (uint32_t w : cand) {
      if (std::find(tried.begin(), tried.end(), w) != tried.end()) continue;
      tried.push_back(w);
      if (!fan_chart(w, pts, n, &cand_chart)) continue;
      if (clean(w, cand_chart)) {
        *chart = std::move(cand_chart);
        return true;
      }
      if (!have) *chart = cand_chart, have = true;
    }
  }
  return have;
}

bool BaseCharts::corners_in_hinge(uint32_t center, uint32_t g, std::array<Vec2, 3>* c) const {
  if (g == center) {
    *c = layout_[center];
    return true;
  }
  for (int e = 0; e < 3; ++e) {
    if (nb_[center][e] != g) continue;
    const uint32_t va = tris_[center][(e + 1) % 3], vb = tris_[center][(e + 2) % 3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t w = tris_[g][k];
      (*c)[k] = w == va ? layout_[center][(e + 1) % 3] : (w == vb ? layout_[center][(e + 2) % 3] : unfold_[center][e]);
    }
    return true;
  }
  return false;
}

bool BaseCharts::first_hinge_holds(const ParamPoint* pts, int n, Vec2* q) const {
  if (n <= 0) return false;
  const uint32_t f = pts[0].face;
  if (f >= tris_.size() || !hinge_injective_[f]) return false;
  const Tri& ct = tris_[f];
  for (int i = 0; i < n; ++i) {
    const ParamPoint& p = pts[i];
    if (p.face >= tris_.size()) return false;
    const FacePlace at = face_place(p);
    if (at.zeros >= 2) return false;
    if (at.zeros == 1 && p.face != f) {
      // On an edge of a neighbour: to_hinge calls it ambiguous unless it is one of f's.
      const uint32_t e1 = tris_[p.face][(at.zero + 1) % 3], e2 = tris_[p.face][(at.zero + 2) % 3];
      bool inner = false;
      for (int e = 0; e < 3; ++e)
        inner |= (ct[e] == e1 && ct[(e + 1) % 3] == e2) || (ct[e] == e2 && ct[(e + 1) % 3] == e1);
      if (!inner) return false;
    }
    std::array<Vec2, 3> c;
    if (!corners_in_hinge(f, p.face, &c)) return false;
    q[i] = planar_combine(c, p.b);
  }
  return true;
}

int BaseCharts::hinge_faces(uint32_t center, uint32_t out[4]) const {
  int n = 0;
  out[n++] = center;
  for (int e = 0; e < 3; ++e)
    if (nb_[center][e] != kNone) out[n++] = nb_[center][e];
  return n;
}

bool BaseCharts::to_hinge(uint32_t center, const ParamPoint& p, Vec2* q, uint32_t hint, bool* ambiguous) const {
  if (p.face >= tris_.size() || center >= tris_.size()) return false;
  const FacePlace at = face_place(p);
  const int nz = at.zeros, zi = at.zero, nzi = at.corner;
  if (nz == 1 && ambiguous) {
    // A point on a base edge has one position per side unless the chart holds both faces
    // joined across that edge (the edge is one of the centre's).
    const uint32_t e1 = tris_[p.face][(zi + 1) % 3], e2 = tris_[p.face][(zi + 2) % 3];
    const Tri& ct = tris_[center];
    bool inner = false;
    for (int e = 0; e < 3; ++e)
      inner |= (ct[e] == e1 && ct[(e + 1) % 3] == e2) || (ct[e] == e2 && ct[(e + 1) % 3] == e1);
    if (!inner) *ambiguous = true;
  }
  std::array<Vec2, 3> c;
  if (corners_in_hinge(center, p.face, &c)) {
    *q = planar_combine(c, p.b);
    return true;
  }
  if (nz == 1) {
    const uint32_t g = nb_[p.face][zi];
    if (g == kNone || !corners_in_hinge(center, g, &c)) return false;
    std::array<double, 3> b{0, 0, 0};
    for (int k = 1; k <= 2; ++k) {
      const int i = (zi + k) % 3;
      const uint32_t w = tris_[p.face][i];
      for (int j = 0; j < 3; ++j)
        if (tris_[g][j] == w) b[j] += p.b[i];
    }
    *q = planar_combine(c, b);
    return true;
  }
  if (nz == 2 && nzi >= 0) {
    const uint32_t w = tris_[p.face][nzi];
    uint32_t faces[4];
    const int n = hinge_faces(center, faces);
    // The hint first: a corner can appear twice in a chart (as the far vertex of two
    // neighbours).
    bool found = false;
    for (int pass = 0; pass < 2; ++pass)
      for (int i = 0; i < n; ++i) {
        const uint32_t g = faces[i];
        if ((pass == 0) != (g == hint)) continue;
        for (int k = 0; k < 3; ++k)
          if (tris_[g][k] == w) {
            corners_in_hinge(center, g, &c);
            if (!found) {
              *q = c[k];
              found = true;
              if (!ambiguous) return true;
            } else if (c[k].x != q->x || c[k].y != q->y) {
              *ambiguous = true;
              return true;
            }
          }
      }
    if (found) return true;
  }
  return false;
}

void BaseCharts::from_hinge(uint32_t center, const Vec2& q, ParamPoint* p, double* min_bary) const {
  uint32_t faces[4];
  const int n = hinge_faces(center, faces);
  double best = -1e300;
  std::array<double, 3> bb{1, 0, 0};
  uint32_t bf = center;
  std::array<Vec2, 3> c;
  for (int i = 0; i < n; ++i) {
    corners_in_hinge(center, faces[i], &c);
    const auto b = planar_barycentrics(c, q);
    const double mn = std::min({b[0], b[1], b[2]});
    if (mn > best + 1e-14) {
      best = mn;
      bb = b;
      bf = faces[i];
    }
  }
  for (double& x : bb) x = std::max(x, 0.0);
  const double s = bb[0] + bb[1] + bb[2];
  if (s > 0)
    for (double& x : bb) x /= s;
  p->face = bf;
  p->b = bb;
  if (min_bary) *min_bary = best;
}

uint32_t BaseCharts::covering_center(const ParamPoint* pts, int n, bool canonical, uint32_t* hint_out,
                                     bool* clean) const {
  if (clean) *clean = true;
  uint32_t hint = kNone;
  for (int i = 0; i < n && hint == kNone; ++i) {
    if (face_place(pts[i]).zeros < 2) hint = pts[i].face;
  }
  if (hint_out) *hint_out = hint;
  // 0: no, 1: yes but a corner is ambiguous, 2: yes. `spread`: the summed distances between
  // the points in that chart.
  auto covers = [&](uint32_t c, double* spread = nullptr) {
    if (!hinge_injective_[c]) return 0;
    Vec2 q[4];
    bool amb = false;
    for (int i = 0; i < n; ++i)
      if (!to_hinge(c, pts[i], &q[std::min(i, 3)], hint, &amb)) return 0;
    if (spread) {
      *spread = 0;
      for (int i = 0; i < std::min(n, 4); ++i)
        for (int j = i + 1; j < std::min(n, 4); ++j) *spread += std::hypot(q[i].x - q[j].x, q[i].y - q[j].y);
    }
    return amb ? 1 : 2;
  };
  for (int i = 0; i < n; ++i)
    if (pts[i].face >= tris_.size()) return kNone;
  if (!canonical && n > 0 && covers(pts[0].face) == 2) return pts[0].face;
  // Candidates: the points' faces (and the faces sharing their edge or corner), then
  // the neighbours of those.
  uint32_t buf[96];
  int nc = 0;
  auto add = [&](uint32_t f) {
    if (f == kNone || nc == 96) return;
    for (int i = 0; i < nc; ++i)
      if (buf[i] == f) return;
    buf[nc++] = f;
  };
  for (int i = 0; i < n; ++i) {
    const ParamPoint& p = pts[i];
    add(p.face);
    const FacePlace at = face_place(p);
    if (at.zeros == 1) add(nb_[p.face][at.zero]);
    if (at.zeros == 2)
      for (uint32_t f : vertex_faces_[tris_[p.face][at.corner]]) add(f);
  }
  const int direct = nc;
  for (int i = 0; i < direct; ++i)
    for (int e = 0; e < 3; ++e) add(nb_[buf[i]][e]);
  uint32_t fallback = kNone;
  if (canonical) {
    // The chart where the points lie closest together, smallest id on a tie: the straight
    // segments of another can run the long way round a sharp base vertex (two faces
    // across an edge, laid out on either side of a third: a midpoint on the far side of
    // a horn, mannequin-devil).
    std::sort(buf, buf + nc);
    uint32_t best = kNone;
    double best_spread = HUGE_VAL;
    for (int i = 0; i < nc; ++i) {
      double spread;
      const int cv = covers(buf[i], &spread);
      if (cv == 2 && spread < best_spread * (1 - 1e-9)) best = buf[i], best_spread = spread;
      if (cv == 1 && fallback == kNone) fallback = buf[i];
    }
    if (best != kNone) return best;
  } else {
    for (int i = 0; i < nc; ++i) {
      const int cv = covers(buf[i]);
      if (cv == 2) return buf[i];
      if (cv == 1 && fallback == kNone) fallback = buf[i];
    }
  }
  if (clean) *clean = false;
  return fallback;
}

Chart BaseCharts::hinge_chart(uint32_t center) const {
  Chart ch;
  uint32_t faces[4];
  const int n = hinge_faces(center, faces);
  for (int i = 0; i < n; ++i) {
    std::array<Vec2, 3> c;
    corners_in_hinge(center, faces[i], &c);
    ch.faces.push_back(faces[i]);
    ch.uv.push_back(c);
  }
  return ch;
}

}  // namespace nmsh

namespace nmsh {

std::array<Vec2, 3> BaseCharts::unfold_across(uint32_t f, int e, const std::array<Vec2, 3>& fc, uint32_t g) const {
  const uint32_t va = tris_[f][(e + 1) % 3], vb = tris_[f][(e + 2) % 3];
  const Vec2 A = fc[(e + 1) % 3], B = fc[(e + 2) % 3];
  uint32_t vd = tris_[g][0];
  for (uint32_t w : tris_[g])
    if (w != va && w != vb) vd = w;
  const double a = norm(pos_[vd] - pos_[va]), b = norm(pos_[vd] - pos_[vb]);
  const double c = std::max(std::hypot(B.x - A.x, B.y - A.y), 1e-300);
  const double x = (a * a - b * b + c * c) / (2 * c), h = std::sqrt(std::max(0.0, a * a - x * x));
  const Vec2 t{(B.x - A.x) / c, (B.y - A.y) / c};
  const Vec2 D{A.x + x * t.x + h * t.y, A.y + x * t.y - h * t.x};
  std::array<Vec2, 3> gc;
  for (int k = 0; k < 3; ++k) gc[k] = tris_[g][k] == va ? A : (tris_[g][k] == vb ? B : D);
  return gc;
}

bool BaseCharts::tree_chart(uint32_t root, int depth, const ParamPoint* pts, int n, Chart* chart) const {
  if (root >= tris_.size()) return false;
  chart->faces.assign(1, root);
  chart->uv.assign(1, layout_[root]);
  std::vector<int> level(1, 0);
  Vec2 q;
  auto all_in = [&] {
    for (int i = 0; i < n; ++i)
      if (!chart_position(*this, *chart, pts[i], &q)) return false;
    return true;
  };
  for (size_t head = 0; head < chart->faces.size(); ++head) {
    if (all_in()) return true;
    if (level[head] >= depth) continue;
    const uint32_t f = chart->faces[head];
    for (int e = 0; e < 3; ++e) {
      const uint32_t g = nb_[f][e];
      if (g == kNone || std::find(chart->faces.begin(), chart->faces.end(), g) != chart->faces.end()) continue;
      const std::array<Vec2, 3> gc = unfold_across(f, e, chart->uv[head], g);
      chart->faces.push_back(g);
      chart->uv.push_back(gc);
      level.push_back(level[head] + 1);
    }
  }
  return all_in();
}

bool BaseCharts::fan_ring_chart(uint32_t w, const ParamPoint& first, const ParamPoint* pts, int n,
                                Chart* chart) const {
  if (w >= vertex_faces_.size() || vertex_faces_[w].empty()) return false;
  const auto& fs = vertex_faces_[w];
  const int k = int(fs.size());
  int start = 0;
  if (!vertex_open_[w])
    for (int j = 0; j < k; ++j)
      if (fs[j] == first.face) start = j;
  // All faces around w, CCW from `start`: reuse fan_chart with a point in the first and one
  // in the last face.
  ParamPoint a{fs[start], {1.0 / 3, 1.0 / 3, 1.0 / 3}}, b{fs[(start + k - 1) % k], {1.0 / 3, 1.0 / 3, 1.0 / 3}};
  const ParamPoint ends[2] = {a, b};
  if (!fan_chart(w, ends, 2, chart, true)) return false;
  // One layer outside: unfold each fan face's neighbour across its outer edge.
  const size_t nfan = chart->faces.size();
  for (size_t i = 0; i < nfan; ++i) {
    const uint32_t f = chart->faces[i];
    const int cw = tris_[f][0] == w ? 0 : (tris_[f][1] == w ? 1 : 2);
    const uint32_t g = nb_[f][cw];  // across the edge opposite w
    if (g == kNone || std::find(chart->faces.begin(), chart->faces.end(), g) != chart->faces.end()) continue;
    const std::array<Vec2, 3> gc = unfold_across(f, cw, chart->uv[i], g);
    chart->faces.push_back(g);
    chart->uv.push_back(gc);
  }
  Vec2 q;
  for (int i = 0; i < n; ++i)
    if (!chart_position(*this, *chart, pts[i], &q)) return false;
  return true;
}

bool BaseCharts::chart_covering(const ParamPoint* pts, int n, Chart* chart, bool canonical) const {
  if (!chart_covering_first(pts, n, chart, canonical)) return false;
  if (n < 2 || n > 4) return true;
  // Prefer a chart that also holds the straight segments between the points (charts are
  // not convex): try the fans around the points' base vertices.
  auto segments_inside = [&](const Chart& ch) {
    Vec2 q[4];
    for (int i = 0; i < n; ++i)
      if (!chart_position(*this, ch, pts[i], &q[i])) return false;
    ParamPoint tmp;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        for (double t : {0.25, 0.5, 0.75})
          if (!chart_locate(ch, Vec2{q[i].x + t * (q[j].x - q[i].x), q[i].y + t * (q[j].y - q[i].y)}, &tmp, 1e-9))
            return false;
    return true;
  };
  if (segments_inside(*chart)) return true;
  Chart alt;
  std::vector<uint32_t> cand;
  for (int i = 0; i < n; ++i)
    for (uint32_t w : tris_[pts[i].face]) cand.push_back(w);
  std::sort(cand.begin(), cand.end());
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  for (uint32_t w : cand)
    if (fan_chart(w, pts, n, &alt) && segments_inside(alt)) {
      *chart = std::move(alt);
      return true;
    }
  return true;
}

bool BaseCharts::chart_covering_first(const ParamPoint* pts, int n, Chart* chart, bool canonical) const {
  if (n <= 0) return false;
  for (int i = 0; i < n; ++i)
    if (pts[i].face >= tris_.size()) return false;
  // A point at a base vertex: the fan around it (a hinge chart may reach the others around
  // the wrong side of that vertex).
  for (int i = 0; i < n; ++i) {
    const FacePlace at = face_place(pts[i]);
    if (at.zeros == 2 && fan_chart(tris_[pts[i].face][at.corner], pts, n, chart)) return true;
  }
  bool clean;
  const uint32_t c = covering_center(pts, n, canonical, nullptr, &clean);
  if (c != kNone && !clean && any_fan_chart(pts, n, chart)) return true;
  if (c != kNone) {
    chart->faces.clear();
    chart->uv.clear();
    uint32_t faces[4];
    const int m = hinge_faces(c, faces);
    for (int i = 0; i < m; ++i) {
      std::array<Vec2, 3> uv;
      corners_in_hinge(c, faces[i], &uv);
      chart->faces.push_back(faces[i]);
      chart->uv.push_back(uv);
    }
    return true;
  }
  if (any_fan_chart(pts, n, chart)) return true;
  return tree_chart(pts[0].face, 3, pts, n, chart);
}

}  // namespace nmsh

namespace nmsh {

bool triangle_chart_image(const BaseCharts& charts, const ParamPoint pts[3], uint32_t* center, std::array<Vec2, 3>* x,
                          Chart* fan) {
  // All three corners in the hinge chart of the first one's face, none at a base vertex:
  // no fan is tried, and covering_center returns that chart; the same image without the
  // search.
  if (std::array<Vec2, 3> y; charts.first_hinge_holds(pts, 3, y.data())) {
    *center = pts[0].face;
    *x = y;
    return true;
  }
  Chart local;
  Chart* ch = fan ? fan : &local;
  // A corner at a base vertex w: the fan around w, opening CCW from the next vertex's face
  // to the previous one's, as the triangle does (a hinge chart could reach the other
  // vertices around the wrong side of w).
  // With corners at two or three base vertices, the first whose fan gives a positive
  // image wins (another corner's fan can run around the wrong side of a thin triangle
  // along a base edge); if none does, the first fan found, as before.
  bool found = false;
  int corner = -1;
  uint32_t corner_vertex = BaseCharts::kNone;
  Chart first_fan;
  for (int i = 0; i < 3; ++i) {
    const ParamPoint& p = pts[i];
    const FacePlace at = face_place(p);
    if (at.zeros != 2) continue;
    const int nzi = at.corner;
    const ParamPoint rest[2] = {pts[(i + 1) % 3], pts[(i + 2) % 3]};
    if (corner < 0) corner = i, corner_vertex = charts.tri(p.face)[nzi];
    if (!charts.fan_chart(charts.tri(p.face)[nzi], rest, 2, ch, true)) continue;
    std::array<Vec2, 3> y;
    bool all = true;
    for (int k = 0; k < 3 && all; ++k) all = chart_position(charts, *ch, pts[k], &y[k]);
    if (all && orient2(y[0], y[1], y[2]) > 0) {
      *center = BaseCharts::kNone;
      *x = y;
      return true;
    }
    if (!found) first_fan = *ch, found = true;
  }
  if (found) *ch = first_fan;
  // The other vertices reach beyond the star of the corner: its fan plus one ring.
  if (!found && corner >= 0) found = charts.fan_ring_chart(corner_vertex, pts[(corner + 1) % 3], pts, 3, ch);
  *center = BaseCharts::kNone;
  if (!found) {
    // A hinge chart, unless it would have to place a point on a base edge through one
    // side only (then a fan around the edge's end, where both sides are joined, first).
    uint32_t hint;
    bool clean;
    const uint32_t c = charts.covering_center(pts, 3, false, &hint, &clean);
    if (c != BaseCharts::kNone && (clean || !charts.any_fan_chart(pts, 3, ch))) {
      *center = c;
      for (int i = 0; i < 3; ++i) charts.to_hinge(c, pts[i], &(*x)[i], hint);
      return true;
    }
    found = c != BaseCharts::kNone;  // the fan chart was found instead
  }
  if (!found && !charts.any_fan_chart(pts, 3, ch) && !charts.tree_chart(pts[0].face, 6, pts, 3, ch)) return false;
  for (int i = 0; i < 3; ++i)
    if (!chart_position(charts, *ch, pts[i], &(*x)[i])) return false;
  return true;
}

double stretch_ratio(const Vec3& p0, const Vec3& p1, const Vec3& p2, const std::array<Vec2, 3>& x) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const double l1 = norm(e1);
  if (!(l1 > 0)) return INFINITY;
  const double ex = dot(e2, e1) / l1, ey = norm(cross(e1, e2)) / l1;  // 3D triangle laid flat
  const double det_e = l1 * ey;
  const double u1x = x[1].x - x[0].x, u1y = x[1].y - x[0].y, u2x = x[2].x - x[0].x, u2y = x[2].y - x[0].y;
  if (!(det_e > 0)) return INFINITY;
  // J = U * E^{-1}, E = [[l1, ex], [0, ey]].
  const double i00 = 1 / l1, i01 = -ex / det_e, i11 = 1 / ey;
  const double a = u1x * i00, b = u1x * i01 + u2x * i11, c = u1y * i00, d = u1y * i01 + u2y * i11;
  const double det = a * d - b * c;
  if (!(det > 0)) return INFINITY;
  const double f = a * a + b * b + c * c + d * d;
  const double disc = std::sqrt(std::max(0.0, f * f - 4 * det * det));
  const double s1 = std::sqrt(0.5 * (f + disc)), s2 = std::sqrt(std::max(0.0, 0.5 * (f - disc)));
  return s2 > 0 ? s1 / s2 : INFINITY;
}

}  // namespace nmsh
