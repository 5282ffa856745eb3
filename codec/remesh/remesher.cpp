#include "codec/remesh/remesher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "codec/remesh/base_grid_choice.h"
#include "codec/remesh/coder_cost.h"
#include "codec/remesh/fit_bound.h"
#include "codec/remesh/grid_alignment.h"
#include "codec/remesh/pierce.h"
#include "codec/remesh/variational_solve.h"
#include "format/base_coding.h"
#include "format/coefficient_coding.h"
#include "format/header.h"
#include "format/reconstruct.h"

namespace nmsh {

const char* method_name(RemeshMethod m) {
  switch (m) {
    case RemeshMethod::INM: return "inm";
    case RemeshMethod::VNM: return "vnm";
    case RemeshMethod::VVM: return "vvm";
  }
  return "?";
}

bool parse_method(const std::string& s, RemeshMethod* m) {
  if (s == "inm") *m = RemeshMethod::INM;
  else if (s == "vnm") *m = RemeshMethod::VNM;
  else if (s == "vvm") *m = RemeshMethod::VVM;
  else return false;
  return true;
}

int auto_levels(size_t base_triangles, size_t input_triangles) {
  int L = 0;
  for (size_t f = std::max<size_t>(base_triangles, 1); f < input_triangles && L < 12; f *= 4) ++L;
  return std::max(L, 1);
}

namespace {

// Uniform quantizer with a dead zone: |x| rounds up from `offset` of a step (0.5 is
// plain rounding; less zeroes more small coefficients, which the entropy coder sells
// cheaply, at a small distortion cost). A value per remesh() call, never shared state:
// two encodes may run at once with different options.
struct Quantizer {
  double offset = 0.5;
  int32_t operator()(double x, double step) const {
    const double a = std::floor(std::fabs(x) / step + offset);
    const double q = std::copysign(a, x);
    const double lim = 1073741823.0;  // 2^30 - 1: far beyond any sane coefficient
    return static_cast<int32_t>(std::fmax(-lim, std::fmin(lim, q)));
  }
  IVec3 in_frame(const Vec3& v, const Vec3& n, const Vec3& t, double step, double tstep) const {
    const Vec3 u = cross(n, t);
    return {(*this)(dot(v, n), step), (*this)(dot(v, t), tstep), (*this)(dot(v, u), tstep)};
  }
};

// Bits of an Exp-Golomb-like code of q: a rough stand-in for the entropy coder's cost.
double coefficient_bits(int32_t q) {
  if (q == 0) return 1;
  return 2.0 * std::floor(std::log2(std::fabs(double(q)))) + 3;
}

// The range coder's cost of a level's coefficients, with fresh models: exact where the
// encoder chooses between two codings of a level.
double coded_bits(const LevelTopology& topo, const coding::ParentView& parent, QuantizedLevel q,
                  const uint32_t* hint) {
  CostingCoder c;
  auto models = std::make_unique<coding::ChunkModels>();
  coding::code_level(c, *models, topo, parent, q, hint);
  return c.bits;
}

// Format version 7: whether the level's non-normal vertices (boundary and crease vertices,
// placed on their curves) cost less from the curve stencil of their chains
// (format/reconstruct.h) than from the midpoint and normal offset, by the range coder's
// own cost. Sets q->params.curve and re-quantizes those vertices if so. target[e]: where
// non-normal odd vertex e must go. The stencil's 4-point rule is exact for cubics, the
// midpoint for lines: smooth curves (circles, boundaries of scans) gain, polygons with
// corners may lose, hence the choice per level.
void choose_curve_predictor(const LevelTopology& topo, const std::vector<Vec3>& P, const OddPrediction& pred,
                            const Vec3* target, const Quantizer& quantize, const coding::ParentView& parent,
                            const uint32_t* hint, QuantizedLevel* q) {
  const uint32_t V = topo.vertex_count, E = topo.edge_count();
  std::vector<uint8_t> count(V);
  std::vector<uint32_t> other(2 * size_t(V));
  curve_chains(view_of(topo), q->non_normal.data(), count.data(), other.data());
  const double s = q->params.step, ts = q->params.tangent_step;
  QuantizedLevel with = *q;
  with.params.curve = true;
  bool any = false;
  for (uint32_t e = 0; e < E; ++e) {
    if (!q->non_normal[e]) continue;
    Vec3 o;
    if (!curve_stencil(P.data(), count.data(), other.data(), topo.edge_vertices[e][0], topo.edge_vertices[e][1],
                       pred.tangent[e], &o))
      continue;
    with.odd_vector[e] = quantize.in_frame(target[e] - pred.point[e] - o, pred.normal[e], pred.tangent[e], s, ts);
    any = true;
  }
  if (any && coded_bits(topo, parent, with, hint) < coded_bits(topo, parent, *q, hint)) *q = std::move(with);
}

// The base mesh in the stream's traversal order (format/base_coding.h): the writer
// codes it as it stands. The pyramid never refers to the parameterization's face
// numbers, only to parameter points, so renumbering is free.
Mesh base_in_coding_order(const Mesh& base, int format_version, std::vector<uint32_t>* order) {
  Mesh out;
  const uint32_t V = static_cast<uint32_t>(base.positions.size());
  if (!coding::base_traversal_order(base.triangles, V, &out.triangles, order, format_version)) {
    out.triangles = base.triangles;  // build_base_topology reports what is wrong
    order->resize(V);
    for (uint32_t v = 0; v < V; ++v) (*order)[v] = v;
  }
  for (uint32_t v : *order) out.positions.push_back(base.positions[v]);
  return out;
}

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

bool remesh(const Parameterization& param, const TriangleBVH& bvh, const RemeshOptions& opt, RemeshResult* out,
            std::string* error) {
  const double t_start = now_seconds();
  const Quantizer quantize{opt.rounding_offset};
  const Mesh& input = param.input();
  const double diag = bounding_box(input.positions).diagonal();
  if (!(diag > 0)) {
    *error = "input has an empty bounding box";
    return false;
  }
  const int L = opt.base_only     ? 0
                : opt.levels > 0 ? opt.levels
                                 : auto_levels(param.base().triangles.size(), input.triangles.size());
  // Steps and the base origin are binary32 values: the stream stores them as such.
  auto f32 = [](double x) { return wire::round_to_f32(x); };
  auto step_of = [&](int level) {  // level >= 1
    if (!opt.level_steps.empty())
      return f32(opt.level_steps[std::min<size_t>(level - 1, opt.level_steps.size() - 1)]);
    return f32(opt.step > 0 ? opt.step : 1e-7 * diag);
  };

  // Level 0: the base mesh in coding order, quantized on a grid.
  std::vector<uint32_t> base_order;  // new base vertex -> parameterization's base vertex
  const Mesh base = base_in_coding_order(param.base(), opt.format_version, &base_order);
  QuantizedPyramid& P = out->pyramid;
  P = QuantizedPyramid{};
  const Vec3 lo = bounding_box(base.positions).lo;
  P.base.origin = {f32(lo.x), f32(lo.y), f32(lo.z)};
  P.base.step = opt.base_step > 0 ? f32(opt.base_step) : step_of(1);
  if (opt.base_only) P.base.step = f32(aligned_grid_step(base, P.base.origin, P.base.step));
  P.base.triangles = base.triangles;
  for (const Vec3& p : base.positions) {
    const Vec3 d = (p - P.base.origin) / P.base.step;
    P.base.grid.push_back({quantize(d.x, 1), quantize(d.y, 1), quantize(d.z, 1)});
  }
  if (opt.base_only) choose_base_grid(base, opt.format_version, opt.base_freedom, &P.base);
  LevelTopology topo;
  if (!build_base_topology(P.base.triangles, static_cast<uint32_t>(P.base.grid.size()), &topo, error)) return false;
  LevelGeometry geom;
  reconstruct_base(P.base, topo, &geom);
  std::vector<ParamPoint> U(base.positions.size());
  for (size_t i = 0; i < U.size(); ++i) U[i] = param.vertex_params()[param.base_vertex_origin()[base_order[i]]];

  // Nominal parameter area of each triangle of the current level (untangle_level).
  std::vector<double> nominal(topo.triangles.size(), 0.0);
  {
    Chart chart;
    for (size_t t = 0; t < nominal.size(); ++t) {
      const Tri& f = topo.triangles[t];
      double a = 0;
      nominal[t] = param_area(param, U[f[0]], U[f[1]], U[f[2]], &chart, &a) ? std::max(a, 0.0) : 0.0;
    }
  }

  const FeatureCurves curves(param.input(), L > 0 ? opt.crease_angle_deg : 0.0);
  out->levels.assign(1, Mesh{geom.positions, topo.triangles});
  out->vertex_kind.assign(1, std::vector<uint8_t>(geom.positions.size(), 0));
  out->stats.clear();

  // The previous level's coefficients as the coder's contexts see them (the curve
  // predictor's choice codes a level).
  coding::ParentView parent;
  std::vector<int32_t> parent_coef;
  std::vector<uint8_t> parent_flag;
  for (int level = 1; level <= L; ++level) {
    if (opt.on_level) opt.on_level(level, L);
    const double t0 = now_seconds();
    RemeshLevelStats st;
    st.level = level;
    OddPrediction pred;
    predict_odd(topo, geom.positions, opt.predictor, &pred);
    PierceResult pr;
    pierce_level(param, bvh, topo, U, pred, opt.aperture, opt.foot_reach, opt.threads, &pr, &curves);
    st.no_chart = pr.no_chart;
    st.curve_edges = pr.curve_edges;

    LevelTopology fine;
    refine_topology(topo, &fine);
    const uint32_t V = topo.vertex_count, E = topo.edge_count(), FV = fine.vertex_count;
    std::vector<ParamPoint> FU;
    FU.reserve(FV);
    FU.insert(FU.end(), U.begin(), U.end());
    FU.insert(FU.end(), pr.param.begin(), pr.param.end());
    std::vector<double> fine_nominal(fine.triangles.size());
    for (size_t t = 0; t < fine_nominal.size(); ++t) fine_nominal[t] = 0.25 * nominal[t / 4];
    std::vector<uint8_t> stuck;
    if (opt.min_param_area > 0)
      st.untangled =
          untangle_level(param, fine, topo.vertex_count, fine_nominal, opt.min_param_area, opt.threads, &FU, &pr, &stuck);
    st.on_curve = size_t(std::count(pr.on_curve.begin(), pr.on_curve.end(), uint8_t(PierceResult::kInPlane)));
    pr.param = {};  // memory: the finest level is the peak, free what is done with

    QuantizedLevel q;
    q.params.step = step_of(level);
    q.params.predictor = opt.predictor;
    q.params.tangent_step = f32(q.params.step * opt.tangent_step_factor);
    const double s = q.params.step, ts = q.params.tangent_step;
    q.non_normal.assign(E, 0);
    q.odd_scalar.assign(E, 0);
    q.odd_vector.assign(E, IVec3{0, 0, 0});

    const double ratio = double(input.triangles.size()) / double(fine.triangles.size());
    const int side = std::clamp(static_cast<int>(std::ceil(2 * std::sqrt(ratio))), opt.min_quadrature_side,
                                opt.max_quadrature_side);
    SolveStats ss;
    std::vector<uint8_t> coded_normal(E, 0);  // odd vertices coded as a scalar
    // VNM may be limited to the finest levels (interpolating below them).
    const RemeshMethod method =
        opt.method == RemeshMethod::VNM && opt.vnm_levels > 0 && level <= L - opt.vnm_levels ? RemeshMethod::INM
                                                                                            : opt.method;
    if (method == RemeshMethod::VVM) {
      q.params.even = EvenUpdate::Vector;
      q.params.odd = OddCoding::AllVector;
      std::vector<Vec3> origin(FV), c(FV, Vec3{});
      for (uint32_t i = 0; i < V; ++i) origin[i] = geom.positions[i];
      for (uint32_t e = 0; e < E; ++e) {
        origin[V + e] = pred.point[e];
        c[V + e] = pr.point[e] - pred.point[e];
      }
      solve_free(param, fine, FU, origin, side, opt.threads, &c, &ss);
      q.even_vector.resize(V);
      for (uint32_t i = 0; i < V; ++i) {
        const Vec3& n = geom.normals[i];
        q.even_vector[i] = quantize.in_frame(c[i], n, even_tangent(n), s, ts);
      }
      for (uint32_t e = 0; e < E; ++e) {
        q.non_normal[e] = 1;
        q.odd_vector[e] = quantize.in_frame(c[V + e] - pred.normal[e] * pred.offset[e], pred.normal[e], pred.tangent[e], s, ts);
      }
    } else {
      // Normal lines: even vertices keep theirs; a normal odd vertex's line is the
      // predicted one; a non-normal vertex's is translated to R(parametric midpoint).
      std::vector<Vec3> origin(FV), dir(FV);
      std::vector<double> c(FV, 0.0);
      for (uint32_t i = 0; i < V; ++i) {
        origin[i] = geom.positions[i];
        dir[i] = geom.normals[i];
      }
      // On a VNM level every odd vertex off the feature curves is normal: one whose hit
      // was missed or reverted keeps its parameter at the midpoint (so the domain stays
      // unfolded) but starts on its normal line at the point nearest R(midpoint), and the
      // fit moves it along the line (the paper's VNM: every vertex on its normal line).
      // Only on the finest level: not at interpolating levels (nothing would bring it back
      // onto R), nor at a coarser VNM level of the paper's every-level VNM, whose finer
      // levels pierce from it with the parameter left at the midpoint (fandisk: finest RMS
      // 0.011 -> 0.20 % of the diagonal); nor for a vertex the solve holds where it is (a
      // folded parameter triangle's).
      const bool lines_for_all = method == RemeshMethod::VNM && level == L;
      std::vector<uint8_t> off_line(FV, 0);  // started on a line that misses its interpolating point
      for (uint32_t e = 0; e < E; ++e) {
        dir[V + e] = pred.normal[e];
        origin[V + e] = pr.normal[e] ? pred.point[e] : pr.point[e];
        c[V + e] = pr.normal[e] ? pr.t[e] : 0.0;
        if (lines_for_all && !pr.normal[e] && !pr.on_curve[e] && topo.edge_faces[e][1] != kNoFace &&
            !(V + e < stuck.size() && stuck[V + e])) {
          c[V + e] = dot(pr.point[e] - pred.point[e], pred.normal[e]);
          origin[V + e] = pred.point[e];
          pr.normal[e] = 1;
          off_line[V + e] = 1;
          ++st.on_line;
        }
      }
      std::vector<Vec3> interp;  // the interpolating level, for the fit's bound
      if (method == RemeshMethod::VNM && opt.bound_fit_moves) {
        interp.reserve(FV);
        interp.insert(interp.end(), geom.positions.begin(), geom.positions.begin() + V);
        interp.insert(interp.end(), pr.point.begin(), pr.point.end());
      }
      pr.point = {};
      pr.t = {};
      if (method == RemeshMethod::VNM) {
        q.params.even = EvenUpdate::Scalar;
        // Boundary vertices stay where they are, on the input's boundary: moving them along
        // lines normal to the surface would pull the boundary off the input's and turn the
        // next level's boundary vertices non-normal.
        // So do the vertices of triangles folded in the parameter domain: the quadrature
        // cannot map those, and a vertex left with no data drifts off the surface.
        std::vector<uint8_t> on_boundary(FV, 0);
        for (size_t i = 0; i < stuck.size(); ++i) on_boundary[i] = stuck[i];
        for (uint32_t e = 0; e < fine.edge_count(); ++e)
          if (fine.edge_faces[e][1] == kNoFace)
            on_boundary[fine.edge_vertices[e][0]] = on_boundary[fine.edge_vertices[e][1]] = 1;
        const std::vector<double> c_start = c;
        solve_normal_lines(param, fine, FU, origin, dir, side, opt.threads, &c, &ss, &on_boundary,
                           opt.closest_point_fit ? &bvh : nullptr);
        if (opt.bound_fit_moves) {
          std::vector<uint8_t> leave;
          st.left_line = bound_fit_moves(input, bvh, fine, FitLines{origin, dir, c_start, interp, off_line}, 0.5 * s,
                                         opt.threads, &c, &leave);
          for (uint32_t e = 0; e < E; ++e)
            if (leave[V + e]) {  // back to its interpolating point, coded as a vector
              pr.normal[e] = 0;
              origin[V + e] = interp[V + e];
              c[V + e] = 0;
            }
        }
        q.even_scalar.resize(V);
        for (uint32_t i = 0; i < V; ++i) q.even_scalar[i] = quantize(c[i], s);
      }
      if (q.params.predictor == OddPredictor::Butterfly && opt.adaptive_predictor) {
        // Butterfly offsets shrink the coefficients of smooth surfaces but overshoot at
        // creases (fandisk at 70 dB: 43.6 % -> 63.0 % of Draco's bytes): the level keeps
        // whichever predictor leaves the cheaper normal coefficients (the lines and the
        // geometry are the same either way).
        double bits[2] = {0, 0};
        for (uint32_t e = 0; e < E; ++e)
          if (pr.normal[e]) {
            bits[0] += coefficient_bits(quantize(c[V + e], s));
            bits[1] += coefficient_bits(quantize(c[V + e] - pred.offset[e], s));
          }
        if (bits[0] <= bits[1]) {
          q.params.predictor = OddPredictor::Midpoint;
          std::fill(pred.offset.begin(), pred.offset.end(), 0.0);
        }
      }
      for (uint32_t e = 0; e < E; ++e) {
        if (pr.normal[e]) {
          coded_normal[e] = 1;
          q.odd_scalar[e] = quantize(c[V + e] - pred.offset[e], s);
        } else {
          const Vec3 target = origin[V + e] + dir[V + e] * c[V + e];
          const IVec3 v = quantize.in_frame(target - pred.point[e] - pred.normal[e] * pred.offset[e], pred.normal[e],
                                            pred.tangent[e], s, ts);
          if (v[1] == 0 && v[2] == 0) {
            // Its tangential part is below the quantizer's resolution: a scalar says the
            // same, and a rare flag costs more than the vector saves.
            q.odd_scalar[e] = v[0];
            coded_normal[e] = 1;
          } else {
            q.non_normal[e] = 1;
            q.odd_vector[e] = v;
            ++st.non_normal;
            origin[V + e] = target;  // kept for the curve predictor below
          }
        }
      }
      if (opt.format_version >= wire::kCurvePredictorVersion && st.non_normal > 0) {
        std::vector<uint32_t> hint;
        coding::offset_hints(pred.offset, s, &hint);
        choose_curve_predictor(topo, geom.positions, pred, origin.data() + V, quantize, parent, hint.data(), &q);
      }
    }
    st.quadrature_skipped = ss.skipped_triangles;
    st.cg_iterations = ss.iterations;

    LevelGeometry fine_geom;
    apply_level(topo, geom, pred, q, &fine_geom);
    if (opt.format_version >= wire::kCurvePredictorVersion && level < L) {
      coding::collect_parent(q, V, E, &parent_coef, &parent_flag);
      parent = {true, V, E, q.params.even != EvenUpdate::None, parent_coef.data(), parent_flag.data()};
    }
    P.levels.push_back(std::move(q));
    topo = std::move(fine);
    geom = std::move(fine_geom);
    U = std::move(FU);
    nominal = std::move(fine_nominal);

    std::vector<uint8_t> kind(FV, 0);
    for (uint32_t e = 0; e < E; ++e) kind[V + e] = coded_normal[e] ? 1 : 2;
    out->vertex_kind.push_back(std::move(kind));
    out->levels.push_back(Mesh{geom.positions, topo.triangles});
    st.vertices = FV;
    st.triangles = topo.triangles.size();
    if (method == RemeshMethod::VVM) st.non_normal = E;
    st.seconds = now_seconds() - t0;
    if (opt.verbose)
      std::fprintf(stderr,
                   "level %d: %zu vertices, %zu non-normal (%zu untangled), %zu no-chart, %zu skipped, cg %d%s (%.2fs), "
                   "%.2fs\n",
                   level, st.vertices, st.non_normal, st.untangled, st.no_chart, st.quadrature_skipped, st.cg_iterations,
                   ss.factorizations ? " + LDLT" : ss.unconverged ? " (not converged)" : "", ss.solve_seconds, st.seconds);
    out->stats.push_back(st);
  }
  out->finest_params = std::move(U);
  out->seconds = now_seconds() - t_start;
  return true;
}

}  // namespace nmsh
