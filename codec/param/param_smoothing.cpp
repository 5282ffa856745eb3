#include "codec/param/param_smoothing.h"

#include <algorithm>
#include <cmath>

namespace nmsh {

SmoothingReport smooth_parameterization(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed,
                                        int sweeps, std::vector<ParamPoint>& params) {
  SmoothingReport rep;
  const size_t nv = input.positions.size(), nt = input.triangles.size();
  // Vertex -> incident triangles (CSR).
  std::vector<uint32_t> tstart(nv + 1, 0), tlist(nt * 3);
  for (const Tri& t : input.triangles)
    for (uint32_t w : t) ++tstart[w + 1];
  for (size_t i = 0; i < nv; ++i) tstart[i + 1] += tstart[i];
  {
    std::vector<uint32_t> fill(tstart.begin(), tstart.end() - 1);
    for (uint32_t f = 0; f < nt; ++f)
      for (uint32_t w : input.triangles[f]) tlist[fill[w]++] = f;
  }
  // Vertex -> neighbours with mean value weights tan(a/2)/|e| summed over both sides.
  std::vector<uint32_t> nstart(nv + 1, 0), nlist;
  std::vector<double> nweight;
  nlist.reserve(nt * 3);
  nweight.reserve(nt * 3);
  for (uint32_t i = 0; i < nv; ++i) {
    nstart[i] = uint32_t(nlist.size());
    const Vec3 pi = input.positions[i];
    for (uint32_t k = tstart[i]; k < tstart[i + 1]; ++k) {
      const Tri& t = input.triangles[tlist[k]];
      const int c = t[0] == i ? 0 : (t[1] == i ? 1 : 2);
      const uint32_t a = t[(c + 1) % 3], b = t[(c + 2) % 3];
      const Vec3 da = input.positions[a] - pi, db = input.positions[b] - pi;
      const double la = norm(da), lb = norm(db);
      const double ang = std::atan2(norm(cross(da, db)), dot(da, db));
      const double th = std::tan(0.5 * ang);
      for (int side = 0; side < 2; ++side) {
        const uint32_t w = side ? b : a;
        const double l = side ? lb : la;
        const double add = l > 0 ? th / l : 0;
        size_t j = nstart[i];
        while (j < nlist.size() && nlist[j] != w) ++j;
        if (j == nlist.size()) {
          nlist.push_back(w);
          nweight.push_back(0);
        }
        nweight[j] += add;
      }
    }
  }
  nstart[nv] = uint32_t(nlist.size());

  std::vector<ParamPoint> pts;
  std::vector<Vec2> P;
  Chart chart, scratch;
  // A move may raise the worst stretch of its triangles up to this, not beyond.
  constexpr double kAcceptableStretch = 2.0;
  for (int s = 0; s < sweeps; ++s) {
    size_t moved = 0;
    for (uint32_t i = 0; i < nv; ++i) {
      if (fixed[i] || params[i].face >= charts.num_faces()) continue;
      const uint32_t n0 = nstart[i], n1 = nstart[i + 1];
      if (n1 - n0 < 3) continue;
      pts.clear();
      pts.push_back(params[i]);
      bool ok = true;
      for (uint32_t j = n0; j < n1; ++j) {
        if (params[nlist[j]].face >= charts.num_faces()) ok = false;
        pts.push_back(params[nlist[j]]);
      }
      if (!ok) continue;
      uint32_t hint;
      const uint32_t center = charts.covering_center(pts.data(), int(pts.size()), false, &hint);
      P.resize(pts.size());
      if (center != BaseCharts::kNone) {
        for (size_t j = 0; j < pts.size(); ++j) charts.to_hinge(center, pts[j], &P[j], hint);
      } else {
        // Near a base vertex or across several patches: a fan or tree chart.
        if (!charts.chart_covering(pts.data(), int(pts.size()), &chart, false)) continue;
        bool all = true;
        for (size_t j = 0; j < pts.size() && all; ++j) all = chart_position(charts, chart, pts[j], &P[j]);
        if (!all) continue;
      }
      Vec2 target{0, 0};
      double wsum = 0, scale2 = 0;
      for (uint32_t j = n0; j < n1; ++j) {
        const double w = nweight[j];
        const Vec2& q = P[1 + j - n0];
        target.x += w * q.x;
        target.y += w * q.y;
        wsum += w;
        scale2 = std::max(scale2, (q.x - P[0].x) * (q.x - P[0].x) + (q.y - P[0].y) * (q.y - P[0].y));
      }
      if (!(wsum > 0)) continue;
      target.x /= wsum;
      target.y /= wsum;
      // Converged here (the move would be under 0.1% of the ring size): skip the checks.
      const double dx = target.x - P[0].x, dy = target.y - P[0].y;
      if (dx * dx + dy * dy < 1e-6 * scale2) continue;
      // Judge a move by the canonical images of the incident triangles (the same ones
      // the fold count and evaluate use): folded count and worst stretch.
      auto assess = [&](int* bad, double* worst) {
        *bad = 0;
        *worst = 1;
        for (uint32_t k = tstart[i]; k < tstart[i + 1]; ++k) {
          const Tri& t = input.triangles[tlist[k]];
          const ParamPoint tp[3] = {params[t[0]], params[t[1]], params[t[2]]};
          uint32_t c;
          std::array<Vec2, 3> x;
          if (!triangle_chart_image(charts, tp, &c, &x, &scratch) || !(orient2(x[0], x[1], x[2]) > 0)) {
            ++*bad;
            continue;
          }
          const double s = stretch_ratio(input.positions[t[0]], input.positions[t[1]], input.positions[t[2]], x);
          *worst = std::max(*worst, s);
        }
      };
      int bad_before;
      double worst_before;
      assess(&bad_before, &worst_before);
      const ParamPoint old = params[i];
      double step = 1;
      for (int attempt = 0; attempt < 4; ++attempt, step *= 0.5) {
        const Vec2 x{P[0].x + step * (target.x - P[0].x), P[0].y + step * (target.y - P[0].y)};
        ParamPoint np;
        if (center != BaseCharts::kNone) {
          double mb;
          charts.from_hinge(center, x, &np, &mb);
          if (mb < -1e-12) continue;  // left the chart
        } else if (!chart_locate(chart, x, &np, 1e-12)) {
          continue;
        }
        params[i] = np;
        int bad_after;
        double worst_after;
        assess(&bad_after, &worst_after);
        if (bad_after < bad_before ||
            (bad_after == 0 && (worst_after <= worst_before || worst_after <= kAcceptableStretch))) {
          ++moved;
          break;
        }
        params[i] = old;
      }
    }
    rep.moves += moved;
    ++rep.sweeps;
    if (moved == 0) break;
  }
  return rep;
}

}  // namespace nmsh
