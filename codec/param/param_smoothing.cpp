#include "codec/param/param_smoothing.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "codec/param/param_stretch.h"
#include "common/parallel.h"

namespace nmsh {

namespace {

// Vertex -> incident triangles and vertex -> neighbours with mean value weights (CSR).
struct Rings {
  std::vector<uint32_t> tstart, tlist, nstart, nlist;
  std::vector<double> nweight;
};

Rings build_rings(const Mesh& input) {
  Rings r;
  const size_t nv = input.positions.size(), nt = input.triangles.size();
  auto& tstart = r.tstart;
  auto& tlist = r.tlist;
  auto& nstart = r.nstart;
  auto& nlist = r.nlist;
  auto& nweight = r.nweight;
  tstart.assign(nv + 1, 0);
  tlist.resize(nt * 3);
  // Vertex -> incident triangles (CSR).
  for (const Tri& t : input.triangles)
    for (uint32_t w : t) ++tstart[w + 1];
  for (size_t i = 0; i < nv; ++i) tstart[i + 1] += tstart[i];
  {
    std::vector<uint32_t> fill(tstart.begin(), tstart.end() - 1);
    for (uint32_t f = 0; f < nt; ++f)
      for (uint32_t w : input.triangles[f]) tlist[fill[w]++] = f;
  }
  // Vertex -> neighbours with mean value weights tan(a/2)/|e| summed over both sides.
  nstart.assign(nv + 1, 0);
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

  return r;
}

// Vertices per block of the relaxation's schedule (contiguous index ranges).
constexpr uint32_t kBlock = 256;

// The blocks of kBlock consecutive vertices that hold a vertex the relaxation may move
// (free, mapped, with 3 or more neighbours), in colour classes: two blocks conflict when a
// movable vertex of one shares a triangle with a movable vertex of the other; greedy in
// block order, a block takes the lowest class none of its conflicting lower blocks has.
// Returns the blocks class after class, ascending within a class; (*start)[c] is where
// class c begins.
std::vector<uint32_t> block_classes(const Rings& R, const std::vector<uint8_t>& fixed,
                                    const std::vector<ParamPoint>& params, size_t num_faces, uint32_t min_blocks,
                                    std::vector<uint32_t>* start) {
  const uint32_t nv = uint32_t(fixed.size()), nb = (nv + kBlock - 1) / kBlock;
  if (nb < min_blocks) {  // one block of every vertex (kSmoothingMinBlocks)
    start->assign({0, 1});
    return {0};
  }
  constexpr uint32_t kNoClass = UINT32_MAX;
  auto movable = [&](uint32_t i) {
    return !fixed[i] && params[i].face < num_faces && R.nstart[i + 1] - R.nstart[i] >= 3;
  };
  std::vector<uint32_t> cls(nb, kNoClass), used, count;
  for (uint32_t b = 0; b < nb; ++b) {
    bool any = false;
    for (uint32_t i = b * kBlock; i < std::min(nv, (b + 1) * kBlock); ++i) {
      if (!movable(i)) continue;
      any = true;
      for (uint32_t j = R.nstart[i]; j < R.nstart[i + 1]; ++j) {
        const uint32_t w = R.nlist[j], c = cls[w / kBlock];
        if (w / kBlock == b || c == kNoClass || !movable(w)) continue;
        if (used.size() <= c) used.resize(c + 1, UINT32_MAX);
        used[c] = b;
      }
    }
    if (!any) continue;
    uint32_t c = 0;
    while (c < used.size() && used[c] == b) ++c;
    cls[b] = c;
    if (count.size() <= c) count.resize(c + 1, 0);
    ++count[c];
  }
  start->assign(count.size() + 1, 0);
  for (size_t c = 0; c < count.size(); ++c) (*start)[c + 1] = (*start)[c] + count[c];
  std::vector<uint32_t> order(start->back());
  std::vector<uint32_t> fill(start->begin(), start->end() - 1);
  for (uint32_t b = 0; b < nb; ++b)
    if (cls[b] != kNoClass) order[fill[cls[b]]++] = b;
  return order;
}

// One incident triangle's part of a move's acceptance test.
struct TriangleTerm {
  double value = 0;  // stretch ratio (kConformal) or stretch energy (kEnergy)
  uint8_t bad = 1;   // folded or without a chart
};

enum class Accept {
  kConformal,  // no new fold, worst sigma_max/sigma_min at most max(before, 2)
  kEnergy,     // no new fold, lower Sander L2 stretch energy of the incident triangles
};

// Gauss-Seidel sweeps moving each free vertex toward the weighted average of its
// neighbours (weights: mean value weights times nscale of the neighbour, if given), in
// block order (block_classes), each class's blocks on `threads` workers.
SmoothingReport relax(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed, const Rings& R,
                      const std::vector<double>& nscale, const std::vector<double>& face_scale2, Accept mode, int sweeps,
                      int threads, uint32_t min_blocks, std::vector<ParamPoint>& params);

}  // namespace

namespace {

SmoothingReport relax(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed, const Rings& R,
                      const std::vector<double>& nscale, const std::vector<double>& face_scale2, Accept mode, int sweeps,
                      int threads, uint32_t min_blocks, std::vector<ParamPoint>& params) {
  SmoothingReport rep;
  // Per input triangle: its term of the acceptance test at the current parameters, kept
  // while none of its corners moves (each vertex's "before" terms are then all cached).
  std::vector<TriangleTerm> cache(input.triangles.size());
  std::vector<uint8_t> cached(input.triangles.size(), 0);
  // A move may raise the worst stretch of its triangles up to this, not beyond.
  constexpr double kAcceptableStretch = 2.0;
  const auto& tstart = R.tstart;
  const auto& tlist = R.tlist;
  const auto& nstart = R.nstart;
  const auto& nlist = R.nlist;
  // Blocks of consecutive vertices by colour class: no movable vertex of a block shares a
  // triangle with a movable vertex of another block of its class, so the blocks of a class
  // read and write disjoint data (their vertices' parameters, their triangles' cached
  // terms) and read only other classes' parameters. A sweep moves the classes one after
  // the other, a class's blocks at once, each block's vertices in index order (the old
  // sweep's order, but across blocks of different classes): the result does not depend on
  // the thread count.
  std::vector<uint32_t> class_start;
  const std::vector<uint32_t> order = block_classes(R, fixed, params, charts.num_faces(), min_blocks, &class_start);
  const uint32_t nv = uint32_t(input.positions.size());
  const bool single = (nv + kBlock - 1) / kBlock < min_blocks;  // one block of all vertices
  // Per worker: the ring's points and the charts.
  struct Scratch {
    std::vector<ParamPoint> pts;
    std::vector<Vec2> P;
    Chart chart, scratch;
    std::vector<TriangleTerm> before, after;
  };
  // One vertex's move; true if taken.
  auto move_vertex = [&](uint32_t i, Scratch& w) -> bool {
    auto& pts = w.pts;
    auto& P = w.P;
    auto& chart = w.chart;
    auto& scratch = w.scratch;
    auto& before = w.before;
    auto& after = w.after;
    if (fixed[i] || params[i].face >= charts.num_faces()) return false;
    const uint32_t n0 = nstart[i], n1 = nstart[i + 1];
    if (n1 - n0 < 3) return false;
    pts.clear();
    pts.push_back(params[i]);
    bool ok = true;
    for (uint32_t j = n0; j < n1; ++j) {
      if (params[nlist[j]].face >= charts.num_faces()) ok = false;
      pts.push_back(params[nlist[j]]);
    }
    if (!ok) return false;
    uint32_t hint;
    P.resize(pts.size());
    // A ring in the hinge chart of its centre's face: covering_center's answer (its first
    // candidate) and to_hinge's positions, without the search.
    const bool first_hinge = charts.first_hinge_holds(pts.data(), int(pts.size()), P.data());
    const uint32_t center =
        first_hinge ? pts[0].face : charts.covering_center(pts.data(), int(pts.size()), false, &hint);
    if (first_hinge) {
      // P is written.
    } else if (center != BaseCharts::kNone) {
      for (size_t j = 0; j < pts.size(); ++j) charts.to_hinge(center, pts[j], &P[j], hint);
    } else {
      // Near a base vertex or across several patches: a fan or tree chart.
      if (!charts.chart_covering(pts.data(), int(pts.size()), &chart, false)) return false;
      bool all = true;
      for (size_t j = 0; j < pts.size() && all; ++j) all = chart_position(charts, chart, pts[j], &P[j]);
      if (!all) return false;
    }
    Vec2 target{0, 0};
    double wsum = 0, scale2 = 0;
    for (uint32_t j = n0; j < n1; ++j) {
      const double w = nscale.empty() ? R.nweight[j] : R.nweight[j] * nscale[nlist[j]];
      const Vec2& q = P[1 + j - n0];
      target.x += w * q.x;
      target.y += w * q.y;
      wsum += w;
      scale2 = std::max(scale2, (q.x - P[0].x) * (q.x - P[0].x) + (q.y - P[0].y) * (q.y - P[0].y));
    }
    if (!(wsum > 0)) return false;
    target.x /= wsum;
    target.y /= wsum;
    // Converged here (the move would be under 0.1% of the ring size, 1% for the stretch
    // relaxation, which is a refinement): skip the checks.
    const double dx = target.x - P[0].x, dy = target.y - P[0].y;
    if (dx * dx + dy * dy < (mode == Accept::kEnergy ? 1e-4 : 1e-6) * scale2) return false;
    // Judge a move by the canonical images of the incident triangles (the same ones
    // the fold count and evaluate use): folded count and worst stretch (kConformal) or
    // the stretch energy (kEnergy), from each triangle's term (`bad` or `value`).
    auto term = [&](uint32_t tri, TriangleTerm* out) {
      const Tri& t = input.triangles[tri];
      const ParamPoint tp[3] = {params[t[0]], params[t[1]], params[t[2]]};
      uint32_t c;
      std::array<Vec2, 3> x;
      out->bad = 1;
      if (!triangle_chart_image(charts, tp, &c, &x, &scratch) || !(orient2(x[0], x[1], x[2]) > 0)) return;
      const Vec3 &p0 = input.positions[t[0]], &p1 = input.positions[t[1]], &p2 = input.positions[t[2]];
      if (mode == Accept::kConformal) {
        out->value = stretch_ratio(p0, p1, p2, x);
      } else {
        double G, g;
        if (!sander_singular_values(p0, p1, p2, x, &G, &g)) return;
        const uint32_t home = image_home_face(charts, c, scratch, x, tp[0].face);
        out->value = 0.5 * norm(cross(p1 - p0, p2 - p0)) * (G * G + g * g) * face_scale2[home];
      }
      out->bad = 0;
    };
    // Folded count and worst stretch / energy of the terms, in incidence order.
    auto combine = [&](const TriangleTerm* terms, int* bad, double* worst) {
      *bad = 0;
      *worst = mode == Accept::kConformal ? 1 : 0;
      for (uint32_t k = 0; k < tstart[i + 1] - tstart[i]; ++k) {
        if (terms[k].bad) {
          ++*bad;
        } else if (mode == Accept::kConformal) {
          *worst = std::max(*worst, terms[k].value);
        } else {
          *worst += terms[k].value;
        }
      }
    };
    // The terms before the move: cached unless a corner moved since (a triangle's term
    // depends only on its corners' parameters, so the cache gives the same numbers).
    before.resize(tstart[i + 1] - tstart[i]);
    for (uint32_t k = tstart[i]; k < tstart[i + 1]; ++k) {
      const uint32_t tri = tlist[k];
      if (!cached[tri]) term(tri, &cache[tri]), cached[tri] = 1;
      before[k - tstart[i]] = cache[tri];
    }
    int bad_before;
    double worst_before;
    combine(before.data(), &bad_before, &worst_before);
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
      after.resize(before.size());
      for (uint32_t k = tstart[i]; k < tstart[i + 1]; ++k) term(tlist[k], &after[k - tstart[i]]);
      int bad_after;
      double worst_after;
      combine(after.data(), &bad_after, &worst_after);
      const bool better = mode == Accept::kConformal
                              ? worst_after <= worst_before || worst_after <= kAcceptableStretch
                              : worst_after < worst_before;
      if (bad_after < bad_before || (bad_after == 0 && better)) {
        for (uint32_t k = tstart[i]; k < tstart[i + 1]; ++k) cache[tlist[k]] = after[k - tstart[i]];
        return true;
      }
      params[i] = old;  // the cached terms still hold
    }
    return false;
  };
  Workers workers(threads);
  const size_t classes = class_start.size() - 1;
  for (int s = 0; s < sweeps; ++s) {
    std::atomic<size_t> moved{0};
    for (size_t c = 0; c < classes; ++c) {
      const uint32_t c0 = class_start[c], c1 = class_start[c + 1];
      workers.parallel_for(c1 - c0, [&](size_t b, size_t e) {
        Scratch w;
        size_t m = 0;
        for (size_t k = b; k < e; ++k) {
          const uint32_t blk = order[c0 + k];
          const uint32_t i0 = single ? 0 : blk * kBlock, i1 = single ? nv : std::min(nv, (blk + 1) * kBlock);
          for (uint32_t i = i0; i < i1; ++i) m += move_vertex(i, w);
        }
        moved += m;
      }, 1);
    }
    rep.moves += moved;
    ++rep.sweeps;
    if (moved == 0) break;
  }
  return rep;
}

// Squared face-unit scale of every base face: area / (input surface area / faces).
std::vector<double> face_unit_scale2(const Mesh& input, const BaseCharts& charts) {
  double surface = 0;
  for (const Tri& t : input.triangles) {
    const Vec3 &a = input.positions[t[0]], &b = input.positions[t[1]], &c = input.positions[t[2]];
    surface += 0.5 * norm(cross(b - a, c - a));
  }
  const double unit = surface / double(std::max<size_t>(1, charts.num_faces()));
  std::vector<double> s2(charts.num_faces(), 1);
  for (uint32_t f = 0; f < charts.num_faces(); ++f) {
    const auto& L = charts.layout(f);
    const double a = 0.5 * std::fabs(orient2(L[0], L[1], L[2]));
    s2[f] = unit > 0 && a > 0 ? a / unit : 1;
  }
  return s2;
}

}  // namespace

SmoothingReport smooth_parameterization(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed,
                                        int sweeps, std::vector<ParamPoint>& params, int threads,
                                        uint32_t min_blocks) {
  const Rings R = build_rings(input);
  return relax(input, charts, fixed, R, {}, {}, Accept::kConformal, sweeps, threads, min_blocks, params);
}

SmoothingReport minimize_stretch(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed,
                                 int rounds, int sweeps, std::vector<ParamPoint>& params, int threads,
                                        uint32_t min_blocks) {
  SmoothingReport rep;
  if (rounds <= 0 || input.triangles.empty()) return rep;
  const Rings R = build_rings(input);
  const std::vector<double> s2 = face_unit_scale2(input, charts);
  const size_t nv = input.positions.size();
  std::vector<double> scale(nv, 1.0), num(nv), den(nv);
  Chart scratch;
  for (int r = 0; r < rounds; ++r) {
    // Vertex stretch sigma(v) = sqrt(sum A (G^2 + g^2)/2 / sum A) over its triangles.
    std::fill(num.begin(), num.end(), 0.0);
    std::fill(den.begin(), den.end(), 0.0);
    for (const Tri& t : input.triangles) {
      const ParamPoint tp[3] = {params[t[0]], params[t[1]], params[t[2]]};
      if (tp[0].face >= charts.num_faces() || tp[1].face >= charts.num_faces() || tp[2].face >= charts.num_faces())
        continue;
      uint32_t c;
      std::array<Vec2, 3> x;
      double G, g;
      const Vec3 &p0 = input.positions[t[0]], &p1 = input.positions[t[1]], &p2 = input.positions[t[2]];
      if (!triangle_chart_image(charts, tp, &c, &x, &scratch) || !sander_singular_values(p0, p1, p2, x, &G, &g))
        continue;
      const double a = 0.5 * norm(cross(p1 - p0, p2 - p0));
      const double e = 0.5 * (G * G + g * g) * s2[image_home_face(charts, c, scratch, x, tp[0].face)];
      for (uint32_t w : t) num[w] += a * e, den[w] += a;
    }
    // Yoshizawa et al.: w_ij <- w_ij / sigma(j): vertices move away from compressed
    // neighbours (high stretch), which spreads those regions out in the parameter domain.
    for (size_t v = 0; v < nv; ++v) {
      const double sigma = den[v] > 0 && num[v] > 0 ? std::sqrt(num[v] / den[v]) : 1;
      scale[v] /= sigma;
    }
    double mx = 0;
    for (double x : scale) mx = std::max(mx, x);
    if (mx > 0)
      for (double& x : scale) x /= mx;  // only ratios matter; keep them in range
    const SmoothingReport one = relax(input, charts, fixed, R, scale, s2, Accept::kEnergy, sweeps, threads, min_blocks, params);
    rep.moves += one.moves;
    rep.sweeps += one.sweeps;
    if (one.moves == 0) break;
  }
  return rep;
}

}  // namespace nmsh
