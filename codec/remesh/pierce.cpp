#include "codec/remesh/pierce.h"

#include <atomic>
#include <cmath>

namespace nmsh {

namespace {
double dist2d(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }
}  // namespace

void pierce_level(const Parameterization& param, const TriangleBVH& bvh, const LevelTopology& topo,
                  const std::vector<ParamPoint>& U, const OddPrediction& pred, double aperture, double foot_reach,
                  int threads, PierceResult* out) {
  const uint32_t E = topo.edge_count();
  out->normal.assign(E, 0);
  out->param.assign(E, ParamPoint{});
  out->point.assign(E, Vec3{});
  out->t.assign(E, 0.0);
  const double reach = bounding_box(param.input().positions).diagonal();

  // Fallback: a non-normal vertex at the point of R closest to the prediction.
  auto place_at_closest = [&](size_t e) {
    const TriangleBVH::Closest c = bvh.closest_point(pred.point[e]);
    param.invert(SurfacePoint{c.face, {c.b[0], c.b[1], c.b[2]}}, &out->param[e]);
    out->point[e] = c.point;
  };
  auto work = [&](size_t begin, size_t end, size_t* no_chart) {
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
        ++*no_chart;
        continue;
      }
      const double radius = aperture * length;
      // Boundary edges: the new vertex stays on the input's boundary (a normal line
      // through a boundary edge would leave it).
      const bool boundary = topo.edge_faces[e][1] == kNoFace;
      if (boundary) hits.clear();
      else bvh.intersect_line(pred.point[e], pred.normal[e], -reach, reach, hits);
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
  std::atomic<size_t> no_chart{0};
  parallel_for(E, threads, [&](size_t b, size_t e) {
    size_t n = 0;
    work(b, e, &n);
    no_chart += n;
  }, 64);
  out->no_chart = no_chart;
}

}  // namespace nmsh
