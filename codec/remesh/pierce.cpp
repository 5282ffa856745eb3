#include "codec/remesh/pierce.h"

#include <atomic>
#include <cmath>

#include "codec/mesh/topology.h"
#include "codec/param/base_charts.h"

namespace nmsh {

namespace {
double dist2d(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }
// A point of R this close (in barycentrics) to an input edge lies on it.
constexpr double kOnCreaseBary = 1e-9;
}  // namespace

void pierce_level(const Parameterization& param, const TriangleBVH& bvh, const LevelTopology& topo,
                  const std::vector<ParamPoint>& U, const OddPrediction& pred, double aperture, double foot_reach,
                  int threads, PierceResult* out, const FeatureCurves* curves) {
  const uint32_t E = topo.edge_count();
  out->normal.assign(E, 0);
  out->param.assign(E, ParamPoint{});
  out->point.assign(E, Vec3{});
  out->t.assign(E, 0.0);
  out->mid.assign(E, ParamPoint{});
  out->on_curve.assign(E, 0);
  const double reach = bounding_box(param.input().positions).diagonal();

  // Fallback: a non-normal vertex at the point of R closest to the prediction.
  auto place_at_closest = [&](size_t e) {
    const TriangleBVH::Closest c = bvh.closest_point(pred.point[e]);
    param.invert(SurfacePoint{c.face, {c.b[0], c.b[1], c.b[2]}}, &out->param[e]);
    out->point[e] = c.point;
  };
  auto work = [&](size_t begin, size_t end, size_t* no_chart, size_t* curve_edges) {
    std::vector<TriangleBVH::LineHit> hits;
    Chart chart, around, at_foot;
    // A hit outside the aperture around the midpoint is still taken when it lies within
    // the aperture around the foot of the predicted point on R (where a line from vertices
    // that no longer interpolate R, after a VNM solve, naturally lands) and within
    // foot_reach apertures of the midpoint (the paper's fold-free region, the "red
    // diamond", reaches half an edge along it).
    // The foot is found on first need (most edges take their first hit by the midpoint rule).
    int foot_state = 0;  // 0: not looked up yet, 1: found, 2: none
    ParamPoint foot;
    auto near_foot = [&](size_t e, const ParamPoint& hit, double to_mid, double radius) {
      if (foot_reach <= 0 || to_mid > foot_reach * radius) return false;
      if (foot_state == 0) {
        const TriangleBVH::Closest cf = bvh.closest_point(pred.point[e]);
        foot_state = param.invert(SurfacePoint{cf.face, {cf.b[0], cf.b[1], cf.b[2]}}, &foot) ? 1 : 2;
      }
      if (foot_state != 1) return false;
      const ParamPoint fp[2] = {foot, hit};
      Vec2 qf, qh;
      if (!param.chart_for(fp, 2, &at_foot) || !param.to_plane(at_foot, fp[0], &qf) ||
          !param.to_plane(at_foot, fp[1], &qh))
        return false;
      return dist2d(qf, qh) <= radius;
    };
    // An edge along a crease that a base edge follows: its parametric midpoint lies on the
    // base edge and maps onto a sharp input edge.
    auto on_crease = [&](const ParamPoint& m) {
      if (face_place(m).zeros < 1) return false;
      SurfacePoint s;
      if (!param.evaluate(m, &s, nullptr)) return false;
      for (int k = 0; k < 3; ++k)  // on the input edge opposite corner k: half-edge 3f + k + 1
        if (std::abs(s.b[k]) <= kOnCreaseBary && curves->is_crease(3 * s.face + uint32_t(k + 1) % 3)) return true;
      return false;
    };
    for (size_t e = begin; e < end; ++e) {
      const ParamPoint ends[2] = {U[topo.edge_vertices[e][0]], U[topo.edge_vertices[e][1]]};
      const ParamPoint rev[2] = {ends[1], ends[0]};
      // Parametric midpoint and length in a chart holding both endpoints; a second
      // chart (found from the other endpoint) when the first one's union of faces is
      // not convex enough to hold the midpoint.
      ParamPoint m;
      double length = 0;
      bool have_mid = false;
      for (const ParamPoint* pts : {ends, rev}) {
        Vec2 qa, qb;
        if (!param.chart_for(pts, 2, &chart) || !param.to_plane(chart, pts[0], &qa) ||
            !param.to_plane(chart, pts[1], &qb))
          continue;
        if (!param.from_plane(chart, Vec2{(qa.x + qb.x) * 0.5, (qa.y + qb.y) * 0.5}, &m)) continue;
        length = dist2d(qa, qb);
        have_mid = true;
        break;
      }
      if (!have_mid) {
        // The edge spans more than any flattened neighbourhood.
        place_at_closest(e);
        out->mid[e] = out->param[e];
        ++*no_chart;
        continue;
      }
      out->mid[e] = m;
      const double radius = aperture * length;
      // Boundary edges: the new vertex stays on the input's boundary (a normal line
      // through a boundary edge would leave it).
      const bool boundary = topo.edge_faces[e][1] == kNoFace;
      if (boundary || (curves && on_crease(m))) {
        ++*curve_edges;
        // The walk along the curve goes no further than the edge's chord on R is long.
        SurfacePoint s, hit;
        Vec3 a, b;
        if (curves && pred.frames && param.evaluate(m, &s, nullptr) && param.evaluate(ends[0], nullptr, &a) &&
            param.evaluate(ends[1], nullptr, &b) &&
            curves->cross_plane(s, pred.point[e], pred.tangent[e], norm(b - a), &hit, &out->point[e]) &&
            param.invert(hit, &out->param[e])) {
          out->on_curve[e] = PierceResult::kInPlane;
          continue;
        }
        out->on_curve[e] = PierceResult::kAtMidpoint;
        hits.clear();
      } else {
        bvh.intersect_line(pred.point[e], pred.normal[e], -reach, reach, hits);
      }
      bool accepted = false;
      foot_state = 0;
      for (const auto& h : hits) {  // sorted by |t|: the first acceptable hit is the nearest
        // Judge each hit in a chart holding it and the midpoint: the aperture disk may
        // straddle base faces around a base vertex.
        ParamPoint pair[2] = {m, {}};
        Vec2 qm, q;
        if (!param.invert(SurfacePoint{h.face, {h.b[0], h.b[1], h.b[2]}}, &pair[1]) ||
            !param.chart_for(pair, 2, &around) || !param.to_plane(around, pair[0], &qm) ||
            !param.to_plane(around, pair[1], &q))
          continue;
        if (dist2d(q, qm) > radius && !near_foot(e, pair[1], dist2d(q, qm), radius)) continue;
        out->normal[e] = 1;
        out->param[e] = pair[1];
        out->t[e] = h.t;
        out->point[e] = pred.point[e] + pred.normal[e] * h.t;
        accepted = true;
        break;
      }
      if (accepted) continue;
      out->param[e] = m;
      param.evaluate(m, nullptr, &out->point[e]);
    }
  };
  // Load-balanced pieces of edges (hit counts vary a lot); each edge's result depends on
  // that edge only, so any split gives the same output.
  std::atomic<size_t> no_chart{0}, curve_edges{0};
  parallel_for(E, threads, [&](size_t b, size_t e) {
    size_t n = 0, c = 0;
    work(b, e, &n, &c);
    no_chart += n;
    curve_edges += c;
  }, 64);
  out->no_chart = no_chart;
  out->curve_edges = curve_edges;
}

bool param_area(const Parameterization& param, const ParamPoint& a, const ParamPoint& b, const ParamPoint& c,
                Chart* chart, double* area) {
  const ParamPoint pts[3] = {a, b, c};
  Vec2 q[3];
  if (!param.triangle_chart(pts, chart, q)) return false;
  *area = 0.5 * ((q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x));
  return true;
}

size_t untangle_level(const Parameterization& param, const LevelTopology& fine, uint32_t V,
                      const std::vector<double>& nominal, double min_area_fraction, int threads,
                      std::vector<ParamPoint>* FU, PierceResult* pr, std::vector<uint8_t>* stuck) {
  const size_t F = fine.triangles.size();
  // folded[t]: t's parameter image is folded or has no chart, as last judged; a triangle
  // is judged again whenever one of its vertices moves, so the flags stay current.
  std::vector<uint8_t> check(F, 1), revert(pr->normal.size(), 0), folded(F, 0);
  size_t reverted = 0;
  for (;;) {
    // Judge the triangles to check (all at first, then those next to a reverted vertex);
    // the triangles of one thread chunk only write the flags of their own odd vertices,
    // which other chunks may share: a byte store of the same value 1 is benign but not
    // race-free in C++, so each chunk collects its own list.
    const int T = std::max(threads, 1);
    std::vector<std::vector<uint32_t>> marks(T);
    const size_t chunk = (F + T - 1) / T;
    parallel_for(T, T, [&](size_t b, size_t e) {
      Chart chart;
      for (size_t i = b; i < e; ++i)
        for (size_t t = i * chunk; t < std::min(F, (i + 1) * chunk); ++t) {
          if (!check[t]) continue;
          const Tri& f = fine.triangles[t];
          double area = 0;
          const bool ok = param_area(param, (*FU)[f[0]], (*FU)[f[1]], (*FU)[f[2]], &chart, &area);
          folded[t] = !(ok && area > 0);
          if (ok && area >= min_area_fraction * nominal[t]) continue;
          for (uint32_t w : f)
            if (w >= V && pr->normal[w - V]) marks[i].push_back(w - V);
        }
    }, 0);
    std::fill(check.begin(), check.end(), 0);
    size_t now = 0;
    for (const auto& m : marks)
      for (uint32_t e : m)
        if (pr->normal[e] || pr->on_curve[e] == PierceResult::kInPlane) {
          pr->normal[e] = 0;
          if (pr->on_curve[e]) pr->on_curve[e] = PierceResult::kAtMidpoint;
          pr->param[e] = pr->mid[e];
          (*FU)[V + e] = pr->mid[e];
          param.evaluate(pr->mid[e], nullptr, &pr->point[e]);
          revert[e] = 1;
          ++now;
        }
    if (now == 0) break;
    reverted += now;
    for (size_t t = 0; t < F; ++t)
      for (uint32_t w : fine.triangles[t])
        if (w >= V && revert[w - V]) check[t] = 1;
    std::fill(revert.begin(), revert.end(), 0);
  }
  // Triangles still folded (every odd vertex already at its midpoint: the charts of the
  // parent and the child go different ways around a base vertex): their vertices are
  // reported so the variational solve holds them where they are.
  if (stuck) {
    stuck->assign(fine.vertex_count, 0);
    for (size_t t = 0; t < F; ++t)
      if (folded[t])
        for (uint32_t w : fine.triangles[t]) (*stuck)[w] = 1;
  }
  return reverted;
}

}  // namespace nmsh
