#include "codec/param/maps_parameterization.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "codec/param/param_smoothing.h"
#include "codec/param/param_stretch.h"
#include "common/parallel.h"

namespace nmsh {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Separating-axis test of two planar triangles, touching (within eps) counts as overlap.
bool triangles_overlap(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b, double eps) {
  auto separated = [&](const std::array<Vec2, 3>& s, const std::array<Vec2, 3>& o) {
    for (int e = 0; e < 3; ++e) {
      const Vec2 p = s[e], q = s[(e + 1) % 3];
      const Vec2 n{-(q.y - p.y), q.x - p.x};
      double smin = 1e300, smax = -1e300, omin = 1e300, omax = -1e300;
      for (const Vec2& v : s) {
        const double d = n.x * v.x + n.y * v.y;
        smin = std::min(smin, d), smax = std::max(smax, d);
      }
      for (const Vec2& v : o) {
        const double d = n.x * v.x + n.y * v.y;
        omin = std::min(omin, d), omax = std::max(omax, d);
      }
      const double tol = eps * std::sqrt(n.x * n.x + n.y * n.y);
      if (omin > smax + tol || smin > omax + tol) return true;
    }
    return false;
  };
  return !separated(a, b) && !separated(b, a);
}

}  // namespace

MapsParameterization::MapsParameterization(const Mesh& input, SimplifyResult&& s)
    : input_(input),
      base_(std::move(s.base)),
      origin_(std::move(s.origin)),
      params_(std::move(s.params)),
      constrained_(std::move(s.constrained)),
      base_feature_edges_(std::move(s.base_feature_edges)),
      charts_(base_) {
  stats_.base_vertices = base_.positions.size();
  stats_.base_faces = base_.triangles.size();
  stats_.feature_edges = s.feature_edges;
  stats_.rounds = s.rounds;
  vertex_tri_.assign(input_.positions.size(), UINT32_MAX);
  for (uint32_t t = 0; t < input_.triangles.size(); ++t)
    for (uint32_t w : input_.triangles[t]) vertex_tri_[w] = t;
}

bool MapsParameterization::triangle_image(uint32_t t, uint32_t* center, std::array<Vec2, 3>* x, Chart* fan) const {
  const Tri& tri = input_.triangles[t];
  const ParamPoint pts[3] = {params_[tri[0]], params_[tri[1]], params_[tri[2]]};
  return triangle_chart_image(charts_, pts, center, x, fan);
}

void MapsParameterization::measure_distortion(double* median, double* p95, double* max) const {
  std::vector<double> r;
  r.reserve(input_.triangles.size());
  for (uint32_t t = 0; t < input_.triangles.size(); ++t) {
    uint32_t c;
    std::array<Vec2, 3> x;
    if (!triangle_image(t, &c, &x)) continue;
    const Tri& tri = input_.triangles[t];
    const double s = stretch_ratio(input_.positions[tri[0]], input_.positions[tri[1]], input_.positions[tri[2]], x);
    if (std::isfinite(s)) r.push_back(s);
  }
  if (r.empty()) {
    *median = *p95 = *max = 0;
    return;
  }
  const size_t m = r.size() / 2, q = std::min(r.size() - 1, size_t(0.95 * double(r.size())));
  std::nth_element(r.begin(), r.begin() + m, r.end());
  *median = r[m];
  std::nth_element(r.begin(), r.begin() + q, r.end());
  *p95 = r[q];
  *max = *std::max_element(r.begin(), r.end());
}

void MapsParameterization::finish(const ParamOptions& opt) {
  relax(opt);
  complete();
}

void MapsParameterization::relax(const ParamOptions& opt) {
  // Without smoothing nothing moves but the hair below: the figures before are those after
  // (complete() copies them), measured once (the input as its own base: a tenth of its time).
  diagnostics_ = opt.diagnostics;
  before_measured_ = opt.smooth && opt.diagnostics;
  if (before_measured_) {
    measure_distortion(&stats_.distortion_median_before, &stats_.distortion_p95_before,
                       &stats_.distortion_max_before);
    const StretchStats s = measure_stretch(input_, charts_, params_);
    stats_.stretch_l2_before = s.l2, stats_.stretch_linf_p99_before = s.linf_p99;
    stats_.area_p99_before = s.area_p99, stats_.area_over4_before = s.area_over4_fraction;
  }
  const auto t0 = Clock::now();
  std::vector<uint8_t> fixed = constrained_;
  for (uint32_t o : origin_) fixed[o] = 1;
  if (opt.smooth && opt.smooth_iterations > 0) {
    const SmoothingReport rep = smooth_parameterization(input_, charts_, fixed, opt.smooth_iterations, params_);
    if (opt.verbose) std::fprintf(stderr, "maps: smoothing %d sweeps, %zu moves\n", rep.sweeps, rep.moves);
  }
  stats_.smooth_seconds = seconds_since(t0);
  const auto ts = Clock::now();
  if (opt.smooth && opt.stretch_rounds > 0) {
    constexpr int kSweepsPerRound = 2;
    const SmoothingReport rep = minimize_stretch(input_, charts_, fixed, opt.stretch_rounds, kSweepsPerRound, params_);
    if (opt.verbose) std::fprintf(stderr, "maps: stretch relaxation %d sweeps, %zu moves\n", rep.sweeps, rep.moves);
  }
  stats_.stretch_seconds = seconds_since(ts);
  // A free vertex exactly on a base edge (or corner) has one position per side in charts
  // that hold only one of the faces; move it a hair into its face so every chart agrees.
  {
    for (size_t i = 0; i < params_.size(); ++i) {
      if (fixed[i] || params_[i].face >= base_.triangles.size()) continue;
      auto& b = params_[i].b;
      if (std::min({b[0], b[1], b[2]}) > BaseCharts::kOnEdge) continue;
      for (double& x : b) x = std::max(x, 1e-9);
      const double sum = b[0] + b[1] + b[2];
      for (double& x : b) x /= sum;
    }
  }
}

void MapsParameterization::complete() {
  if (diagnostics_) measure_distortion(&stats_.distortion_median, &stats_.distortion_p95, &stats_.distortion_max);
  {
    const StretchStats s = measure_stretch(input_, charts_, params_);
    stats_.stretch_l2 = s.l2, stats_.stretch_linf_median = s.linf_median, stats_.stretch_linf_p99 = s.linf_p99;
    stats_.stretch_linf_max = s.linf_max, stats_.area_median = s.area_median, stats_.area_p99 = s.area_p99;
    stats_.area_max = s.area_max, stats_.area_over4 = s.area_over4_fraction;
  }
  if (!before_measured_) {
    stats_.distortion_median_before = stats_.distortion_median, stats_.distortion_p95_before = stats_.distortion_p95;
    stats_.distortion_max_before = stats_.distortion_max, stats_.stretch_l2_before = stats_.stretch_l2;
    stats_.stretch_linf_p99_before = stats_.stretch_linf_p99, stats_.area_p99_before = stats_.area_p99;
    stats_.area_over4_before = stats_.area_over4;
  }
  const auto t1 = Clock::now();
  build_index();
  stats_.index_seconds = seconds_since(t1);
  stats_.unmapped_vertices = 0;
  for (uint32_t w = 0; w < params_.size(); ++w)
    if (params_[w].face >= base_.triangles.size() || vertex_tri_[w] == UINT32_MAX) ++stats_.unmapped_vertices;
}

void MapsParameterization::build_index() {
  const size_t nf = base_.triangles.size();
  stats_.folds = 0;
  stats_.no_chart_triangles = 0;
  // Each fixed chunk of input triangles on a worker, the chunks' entries then joined in
  // chunk order: the same entries in the same order as one loop over the triangles.
  struct Part {
    std::vector<std::pair<uint32_t, Entry>> raw;
    size_t no_chart = 0, folds = 0, fan = 0;
  };
  constexpr size_t kChunk = 4096;
  const size_t nt = input_.triangles.size(), nchunks = (nt + kChunk - 1) / kChunk;
  std::vector<Part> parts(nchunks);
  parallel_for(nchunks, 0, [&](size_t cb, size_t ce) {
    Chart fan;
    for (size_t ci = cb; ci < ce; ++ci) {
      Part& part = parts[ci];
      part.raw.reserve(2 * kChunk);
      for (uint32_t t = uint32_t(ci * kChunk); t < std::min(nt, (ci + 1) * kChunk); ++t) {
        uint32_t c;
        std::array<Vec2, 3> x;
        if (!triangle_image(t, &c, &x, &fan)) {
          ++part.no_chart;
          continue;
        }
        if (!(orient2(x[0], x[1], x[2]) > 0)) ++part.folds;
        uint32_t hinge[4];
        const bool in_hinge = c != BaseCharts::kNone;
        const int n = in_hinge ? charts_.hinge_faces(c, hinge) : int(fan.faces.size());
        if (!in_hinge) ++part.fan;  // fan or tree chart
        // A fan's faces share its centre; a wider chart (fan + ring, tree) is less consistent
        // with its neighbours' charts, so evaluate prefers the others where images overlap.
        uint32_t wide = 0;
        if (!in_hinge) {
          const Tri& f0 = charts_.tri(fan.faces[0]);
          bool common = false;
          for (uint32_t w : f0) {
            bool all = true;
            for (uint32_t g : fan.faces) {
              const Tri& tg = charts_.tri(g);
              all = all && (tg[0] == w || tg[1] == w || tg[2] == w);
            }
            common = common || all;
          }
          wide = common ? 0 : 1;
        }
        for (int i = 0; i < n; ++i) {
          const uint32_t face = in_hinge ? hinge[i] : fan.faces[i];
          std::array<Vec2, 3> cg;
          if (in_hinge)
            charts_.corners_in_hinge(c, face, &cg);
          else
            cg = fan.uv[i];
          Entry e;
          e.tri = t;
          e.wide = wide;
          for (int k = 0; k < 3; ++k) e.y[k] = planar_combine(charts_.layout(face), planar_barycentrics(cg, x[k]));
          const auto& L = charts_.layout(face);
          const double scale = std::max({std::fabs(L[1].x), std::fabs(L[2].x), std::fabs(L[2].y)});
          if (triangles_overlap(e.y, L, 1e-9 * scale)) part.raw.push_back({face, e});
        }
      }
    }
  }, 1);
  // Group by face (counting sort over the chunks in order), then one uniform grid per face.
  face_first_.assign(nf + 1, 0);
  for (const Part& part : parts) {
    for (const auto& r : part.raw) ++face_first_[r.first + 1];
    stats_.no_chart_triangles += part.no_chart;
    stats_.folds += part.folds;
    stats_.fan_chart_triangles += part.fan;
  }
  for (size_t f = 0; f < nf; ++f) face_first_[f + 1] += face_first_[f];
  entries_.resize(face_first_[nf]);
  {
    std::vector<uint32_t> fill(face_first_.begin(), face_first_.end() - 1);
    for (Part& part : parts) {
      for (const auto& r : part.raw) entries_[fill[r.first]++] = r.second;
      std::vector<std::pair<uint32_t, Entry>>().swap(part.raw);
    }
  }
  std::vector<Part>().swap(parts);
  grids_.assign(nf, Grid{});
  cell_start_.clear();
  cell_items_.clear();
  std::vector<uint32_t> counts;
  for (uint32_t f = 0; f < nf; ++f) {
    const auto& L = charts_.layout(f);
    Grid& g = grids_[f];
    const uint32_t e0 = face_first_[f], e1 = face_first_[f + 1];
    g.n = std::clamp(int(std::ceil(std::sqrt(double(e1 - e0) / 2.0))), 1, 512);
    double lox = std::min({L[0].x, L[1].x, L[2].x}), hix = std::max({L[0].x, L[1].x, L[2].x});
    double loy = std::min({L[0].y, L[1].y, L[2].y}), hiy = std::max({L[0].y, L[1].y, L[2].y});
    const double size = std::max({hix - lox, hiy - loy, 1e-300});
    g.lo = {lox, loy};
    g.inv_cell = double(g.n) / size;
    g.first_cell = uint32_t(cell_start_.size());
    const int ncell = g.n * g.n;
    auto cell_range = [&](const Entry& e, int* x0, int* x1, int* y0, int* y1) {
      const double ax = std::min({e.y[0].x, e.y[1].x, e.y[2].x}), bx = std::max({e.y[0].x, e.y[1].x, e.y[2].x});
      const double ay = std::min({e.y[0].y, e.y[1].y, e.y[2].y}), by = std::max({e.y[0].y, e.y[1].y, e.y[2].y});
      auto cl = [&](double v) { return std::clamp(int(std::floor(v)), 0, g.n - 1); };
      *x0 = cl((ax - g.lo.x) * g.inv_cell), *x1 = cl((bx - g.lo.x) * g.inv_cell);
      *y0 = cl((ay - g.lo.y) * g.inv_cell), *y1 = cl((by - g.lo.y) * g.inv_cell);
    };
    counts.assign(ncell + 1, 0);
    for (uint32_t k = e0; k < e1; ++k) {
      int x0, x1, y0, y1;
      cell_range(entries_[k], &x0, &x1, &y0, &y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) ++counts[y * g.n + x + 1];
    }
    for (int c = 0; c < ncell; ++c) counts[c + 1] += counts[c];
    const uint32_t base = uint32_t(cell_items_.size());
    for (int c = 0; c <= ncell; ++c) cell_start_.push_back(base + counts[c]);
    cell_items_.resize(base + counts[ncell]);
    for (uint32_t k = e0; k < e1; ++k) {
      int x0, x1, y0, y1;
      cell_range(entries_[k], &x0, &x1, &y0, &y1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) cell_items_[base + counts[y * g.n + x]++] = k;
    }
  }
}

bool MapsParameterization::evaluate(const ParamPoint& p, SurfacePoint* on_input, Vec3* position) const {
  if (p.face >= base_.triangles.size()) return false;
  const Vec2 q = planar_combine(charts_.layout(p.face), p.b);
  const Grid& g = grids_[p.face];
  const int cx = std::clamp(int(std::floor((q.x - g.lo.x) * g.inv_cell)), 0, g.n - 1);
  const int cy = std::clamp(int(std::floor((q.y - g.lo.y) * g.inv_cell)), 0, g.n - 1);
  double best = -1e300;
  uint32_t best_tri = UINT32_MAX;
  bool best_wide = true;
  std::array<double, 3> best_b{1, 0, 0};
  auto test = [&](uint32_t k) {
    const Entry& e = entries_[k];
    const auto b = planar_barycentrics(e.y, q);
    const double mn = std::min({b[0], b[1], b[2]});
    // Containing images from hinge/fan charts win over wide ones; else the most inside.
    const bool inside = mn >= -1e-12, best_inside = best >= -1e-12;
    const bool better = inside && best_inside && e.wide != uint32_t(best_wide) ? !e.wide : mn > best;
    if (better) best = mn, best_tri = e.tri, best_b = b, best_wide = e.wide;
  };
  const uint32_t c = g.first_cell + uint32_t(cy * g.n + cx);
  for (uint32_t i = cell_start_[c]; i < cell_start_[c + 1]; ++i) test(cell_items_[i]);
  if (best < -1e-9)  // numerical gap or no cover: nearest image in the face
    for (uint32_t k = face_first_[p.face]; k < face_first_[p.face + 1]; ++k) test(k);
  if (best_tri == UINT32_MAX) {
    // No input triangle registered in this face: fall back to its nearest corner's vertex.
    const int corner = int(std::max_element(p.b.begin(), p.b.end()) - p.b.begin());
    const uint32_t w = origin_[base_.triangles[p.face][corner]];
    best_tri = vertex_tri_[w];
    if (best_tri == UINT32_MAX) return false;
    const Tri& t = input_.triangles[best_tri];
    best_b = {t[0] == w ? 1.0 : 0.0, t[1] == w ? 1.0 : 0.0, t[2] == w ? 1.0 : 0.0};
  }
  for (double& x : best_b) x = std::max(x, 0.0);
  const double s = best_b[0] + best_b[1] + best_b[2];
  for (double& x : best_b) x /= s;
  const Tri& t = input_.triangles[best_tri];
  if (on_input) *on_input = SurfacePoint{best_tri, best_b};
  if (position)
    *position = input_.positions[t[0]] * best_b[0] + input_.positions[t[1]] * best_b[1] +
                input_.positions[t[2]] * best_b[2];
  return true;
}

bool MapsParameterization::invert(const SurfacePoint& s, ParamPoint* p) const {
  if (s.face >= input_.triangles.size()) return false;
  uint32_t c;
  std::array<Vec2, 3> x;
  Chart fan;
  if (!triangle_image(s.face, &c, &x, &fan)) return false;
  const Vec2 q = planar_combine(x, s.b);
  if (c != BaseCharts::kNone) {
    double mb;
    charts_.from_hinge(c, q, p, &mb);
    return true;
  }
  if (chart_locate(fan, q, p)) return true;
  return chart_locate(fan, q, p, 1e300);  // clamp a point just outside the fan
}

bool MapsParameterization::chart_for(const ParamPoint* pts, int n, Chart* chart) const {
  if (n <= 0) return false;
  for (int i = 0; i < n; ++i)
    if (pts[i].face >= base_.triangles.size()) return false;
  return charts_.chart_covering(pts, n, chart, true);
}

bool MapsParameterization::triangle_chart(const ParamPoint pts[3], Chart* chart, Vec2 q[3]) const {
  for (int i = 0; i < 3; ++i)
    if (pts[i].face >= base_.triangles.size()) return false;
  uint32_t center;
  std::array<Vec2, 3> x;
  if (!triangle_chart_image(charts_, pts, &center, &x, chart)) return false;
  if (center != BaseCharts::kNone) *chart = charts_.hinge_chart(center);
  for (int k = 0; k < 3; ++k) q[k] = x[k];
  return true;
}

bool MapsParameterization::to_plane(const Chart& chart, const ParamPoint& p, Vec2* q) const {
  return chart_position(charts_, chart, p, q);
}

bool MapsParameterization::from_plane(const Chart& chart, Vec2 q, ParamPoint* p) const {
  return chart_locate(chart, q, p);
}

bool MapsParameterization::fixed_for_smoothing(const std::vector<uint32_t>& tris) const {
  std::vector<uint8_t> base(input_.positions.size(), 0);
  for (uint32_t o : origin_) base[o] = 1;
  for (uint32_t t : tris)
    for (uint32_t w : input_.triangles[t])
      if (!base[w] && !constrained_[w] && params_[w].face < base_.triangles.size()) return false;
  return true;
}

// Flags of every input triangle on every core, then the flagged ones in index order.
template <class Flag>
std::vector<uint32_t> flagged_triangles(size_t nt, Flag&& flag) {
  std::vector<uint8_t> f(nt, 0);
  parallel_for(nt, 0, [&](size_t b, size_t e) {
    Chart scratch;
    for (size_t t = b; t < e; ++t) f[t] = flag(uint32_t(t), &scratch);
  }, 1024);
  std::vector<uint32_t> out;
  for (uint32_t t = 0; t < nt; ++t)
    if (f[t]) out.push_back(t);
  return out;
}

std::vector<uint32_t> MapsParameterization::bad_triangles() const {
  return flagged_triangles(input_.triangles.size(), [&](uint32_t t, Chart* scratch) {
    uint32_t c;
    std::array<Vec2, 3> x;
    return !triangle_image(t, &c, &x, scratch) || !(orient2(x[0], x[1], x[2]) > 0);
  });
}

std::vector<uint32_t> MapsParameterization::overstretched_triangles(double limit) const {
  const double unit = face_unit_area(input_, charts_);
  return flagged_triangles(input_.triangles.size(), [&](uint32_t t, Chart* scratch) {
    double G, g;
    return triangle_stretch(input_, charts_, params_, unit, t, scratch, &G, &g) && G > limit;
  });
}

// The rings grow from the bad triangles only: growing every kept vertex's neighbourhood on
// each retry (as before) dilated earlier retries' regions too, and the kept set doubled with
// each retry until almost nothing was simplified (an OpenSCAD text part: 287 -> 706 -> 1,631
// -> ... -> 4,160 of 4,679 vertices; now 371, a base of 1,028).
size_t keep_around(const Mesh& mesh, const std::vector<uint32_t>& bad, int rings, std::vector<uint8_t>& keep) {
  const size_t nv = mesh.positions.size();
  // Vertex -> triangles, flat (CSR).
  std::vector<uint32_t> start(nv + 1, 0), tris(3 * mesh.triangles.size());
  for (const Tri& t : mesh.triangles)
    for (uint32_t w : t) ++start[w + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (uint32_t f = 0; f < mesh.triangles.size(); ++f)
    for (uint32_t w : mesh.triangles[f]) tris[fill[w]++] = f;
  // Breadth-first from the bad triangles' corners: ring r = r triangle steps away.
  std::vector<uint8_t> seen(nv, 0);
  std::vector<uint32_t> front, next;
  bool added = false;
  for (uint32_t t : bad)
    for (uint32_t w : mesh.triangles[t])
      if (!seen[w]) {
        seen[w] = 1;
        front.push_back(w);
        if (!keep[w]) keep[w] = 1, added = true;
      }
  for (int ring = 0; !front.empty() && (ring < rings || !added); ++ring) {
    next.clear();
    for (uint32_t v : front)
      for (uint32_t k = start[v]; k < start[v + 1]; ++k)
        for (uint32_t w : mesh.triangles[tris[k]])
          if (!seen[w]) {
            seen[w] = 1;
            next.push_back(w);
            if (!keep[w]) keep[w] = 1, added = true;
          }
    front.swap(next);
  }
  // Every vertex the bad triangles reach is kept already: keep them all (the identity map),
  // so the retries end.
  if (!added) std::fill(keep.begin(), keep.end(), uint8_t(1));
  size_t now = 0;
  for (uint8_t k : keep) now += k;
  return now;
}



std::unique_ptr<Parameterization> build_maps_parameterization(const Mesh& input, const ParamOptions& opt,
                                                              std::string& error) {
  const auto t0 = Clock::now();
  SimplifyOptions so;
  so.target_vertices = opt.target_base_vertices;
  so.feature_angle_deg = opt.feature_angle_deg;
  so.max_area_ratio = opt.max_base_area_ratio;
  so.verbose = opt.verbose;
  so.checkpoints = opt.checkpoints.get();  // only the first attempt's (no kept vertices) records or resumes
  // The simplifier's guards are local; on some inputs a fold survives them. Then the
  // vertices of every folded (or chartless) input triangle and a ring around them stay in
  // the base, and the mesh is simplified again (after four retries with twice the rings each time). Every
  // retry keeps more vertices, and a base that keeps them all is the input itself (the
  // identity map cannot fold), so this ends with a fold-free, fully charted map.
  const size_t nv = input.positions.size();
  size_t kept = 0;
  int stretch_retries = 0;
  for (int attempt = 0;; ++attempt) {
    SimplifyResult sr;
    if (!maps_simplify(input, so, sr, error)) return nullptr;
    auto p = std::make_unique<MapsParameterization>(input, std::move(sr));
    // The relaxation moves only free vertices and takes no move that folds a triangle of a
    // vertex without folds around it; so when every folded (or chartless) triangle has its
    // three corners fixed, the same triangles are bad after it: simplify again at once,
    // keeping the same vertices the relaxed map would have (horse: its one fold joins a
    // base vertex to two feature points; the relaxation was a tenth of the encode).
    std::vector<uint32_t> bad;
    if (opt.smooth) bad = p->bad_triangles();
    const bool unrepairable = !bad.empty() && p->fixed_for_smoothing(bad);
    if (unrepairable) {
      if (opt.verbose) std::fprintf(stderr, "maps: %zu folded triangles with fixed corners: not smoothed\n", bad.size());
    } else {
      p->relax(opt);
      bad = p->bad_triangles();
    }
    // A map that folds is simplified again: its statistics and index would be thrown away.
    if (bad.empty()) p->complete();
    // Softer: input triangles stretched far beyond the rest (a remesh resolves them only
    // log2(stretch) levels later) also keep their vertices, for a few retries.
    if (bad.empty() && opt.retry_folds && stretch_retries < opt.max_stretch_retries && opt.max_stretch > 0) {
      bad = p->overstretched_triangles(opt.max_stretch * p->stats().stretch_linf_median);
      if (!bad.empty()) ++stretch_retries;
    }
    if (bad.empty()) {
      ParamStats& st = p->mutable_stats();
      st.fold_retries = attempt;
      st.kept_for_folds = kept;
      st.seconds = seconds_since(t0);
      st.simplify_seconds = st.seconds - st.smooth_seconds - st.stretch_seconds - st.index_seconds;
      return p;
    }
    if (!opt.retry_folds) {
      error = std::to_string(bad.size()) + " input triangles fold (not simplified again)";
      return nullptr;
    }
    if (kept == nv) {
      error = std::to_string(bad.size()) + " input triangles fold even with every vertex in the base";
      return nullptr;
    }
    if (so.keep.empty()) so.keep.assign(nv, 0);
    kept = keep_around(input, bad, attempt < 4 ? 1 : 1 << (attempt - 3), so.keep);
    if (opt.verbose)
      std::fprintf(stderr, "maps: %zu folded or chartless triangles; simplifying again keeping %zu vertices\n",
                   bad.size(), kept);
  }
}

}  // namespace nmsh
