#include "codec/remesh/base_grid_choice.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "codec/geometry/bvh.h"
#include "codec/remesh/coder_cost.h"
#include "common/vec3.h"

namespace nmsh {
namespace {

// Updates the models as the range encoder would, and writes nothing.
struct ModelCoder : CostingCoder {
  ModelCoder() { count = false; }
};

// The model coder that also picks each grid point (format/base_coding.h choose_grid_point).
// With `free` off it only counts the rounded points' bits, for comparison.
struct ChoosingCoder : ModelCoder {
  const std::vector<Vec3>& target;     // exact positions, in grid units
  const std::vector<uint32_t>& first;  // per vertex: its constraint directions in `normal`
  const std::vector<Vec3>& normal;
  const std::vector<uint32_t>& fan_first;  // per vertex: its faces' other corners in `fan`,
  const std::vector<std::array<uint32_t, 2>>& fan;  // counter-clockwise after it
  double normal_half, tangent_half;
  bool free = true;
  double bits = 0;  // of the positions, as the models price each when it is coded
  // Bits per step^2 of error: at a step s a vertex's three residuals cost 3 log2(1/s) bits
  // and its error is D ~ s^2, so one unit of D is worth 3 / (2 ln 2 D) bits at the D the
  // choices reach (their running mean, from rounding's 1/12).
  double error_sum = 1.0 / 12, error_count = 1;
  std::vector<Vec3> placed = {};  // per vertex: its chosen point once coded, else its exact one
  double lambda() const { return 3.0 / (2.0 * std::log(2.0) * (error_sum / error_count)); }

  void choose(coding::IntModels& mg, int cls, uint32_t v, const int64_t pred[3], IVec3& g) {
    if (!free) {
      bits += cost(mg, cls, pred, g);
      error_sum += error(v, g), error_count += 1;
      place(v, g);
      return;
    }
    const Vec3 t = target[v];
    const double r = std::max(normal_half, tangent_half);
    const IVec3 rounded = g;
    IVec3 best = g;
    const double lambda = this->lambda();
    double best_bits = HUGE_VAL, best_err = HUGE_VAL, best_score = HUGE_VAL;
    int lo[3], hi[3];
    for (int d = 0; d < 3; ++d) {
      lo[d] = int(std::ceil(t[d] - r));
      hi[d] = int(std::floor(t[d] + r));
    }
    auto for_each_candidate = [&](auto&& f) {
      IVec3 p;
      for (p[0] = lo[0]; p[0] <= hi[0]; ++p[0])
        for (p[1] = lo[1]; p[1] <= hi[1]; ++p[1])
          for (p[2] = lo[2]; p[2] <= hi[2]; ++p[2]) {
            const Vec3 d = point(p) - t;
            if (dot(d, d) <= tangent_half * tangent_half || p == rounded) f(p);
          }
    };
    // The fan distances (closest points) only for a point that would be taken.
    for_each_candidate([&](const IVec3& p) {
      double err;
      if (plane_distance(v, p, &err) > normal_half) return;
      const double b = cost(mg, cls, pred, p), score = b + lambda * err;
      if ((score < best_score - 1e-9 || (score < best_score + 1e-9 && err < best_err)) && fan_distance(v, p) <= normal_half)
        best = p, best_bits = b, best_err = err, best_score = score;
    });
    if (best_score == HUGE_VAL) {  // none within the bounds: the point nearest the surface
      double nearest = HUGE_VAL;
      for_each_candidate([&](const IVec3& p) {
        double err;
        const double dist = std::max(plane_distance(v, p, &err), fan_distance(v, p));
        if (dist < nearest) nearest = dist, best = p;
      });
      best_bits = cost(mg, cls, pred, best), best_err = error(v, best);
    }
    g = best;
    bits += best_bits;
    error_sum += best_err, error_count += 1;
    place(v, g);
  }
  static Vec3 point(const IVec3& p) { return {double(p[0]), double(p[1]), double(p[2])}; }
  void place(uint32_t v, const IVec3& g) { placed[v] = point(g); }
  static double cost(coding::IntModels& mg, int cls, const int64_t pred[3], IVec3 p) {
    CostingCoder c;  // what the value costs under the models as they stand: no update
    c.adapt = false;
    coding::code_grid_point(c, mg, cls, pred, p);
    return c.bits;
  }
  // Both sides of the error, each within the normal freedom: the point across the input's
  // faces (and rims), and the input vertex across the faces the point makes with its
  // neighbours as placed so far; and the distance of each to the other's fan, which is
  // what the Hausdorff distance sees at a vertex. A point slid along the surface keeps the
  // plane distances small, but where the surface bends (a tip, a ridge) it can leave the
  // input vertex off every face of its new fan.
  // The largest plane distance (steps); err: the mean of the plane distances' squares.
  double plane_distance(uint32_t v, const IVec3& g, double* err) const {
    const Vec3 P = point(g), d = P - target[v];
    double e = 0, worst = 0;
    for (uint32_t i = first[v]; i < first[v + 1]; ++i) {
      const double x = dot(normal[i], d);
      worst = std::max(worst, std::abs(x));
      e += x * x;
    }
    for (uint32_t i = fan_first[v]; i < fan_first[v + 1]; ++i) {
      const double x = dot(normalized_or(cross(placed[fan[i][0]] - P, placed[fan[i][1]] - P), Vec3{0, 0, 0}), d);
      worst = std::max(worst, std::abs(x));
      e += x * x;
    }
    const uint32_t count = first[v + 1] - first[v] + fan_first[v + 1] - fan_first[v];
    *err = count ? e / count : dot(d, d);
    return worst;
  }
  // The larger of the two fan distances (steps; 0 without faces).
  double fan_distance(uint32_t v, const IVec3& g) const {
    if (fan_first[v + 1] == fan_first[v]) return 0;
    const Vec3 T = target[v], P = point(g);
    double in2 = HUGE_VAL, out2 = HUGE_VAL;
    for (uint32_t i = fan_first[v]; i < fan_first[v + 1]; ++i) {
      in2 = std::min(in2, closest_point_on_triangle(T, P, placed[fan[i][0]], placed[fan[i][1]]).dist2);
      out2 = std::min(out2, closest_point_on_triangle(P, T, target[fan[i][0]], target[fan[i][1]]).dist2);
    }
    return std::sqrt(std::max(in2, out2));
  }
  double error(uint32_t v, const IVec3& g) const {
    double err;
    plane_distance(v, g, &err);
    return err;
  }
};

}  // namespace

void choose_base_grid(const Mesh& base, int format_version,
                      const BaseGridFreedom& freedom, QuantizedBase* q) {
  if (freedom.tangent <= 1 || format_version < 2 || !(q->step > 0)) return;
  const size_t V = q->grid.size();
  // Per vertex, the directions it may not move along: its faces' normals and, on a
  // boundary, the rim's outward direction in each boundary face's plane.
  coding::EdgeMap directed;
  directed.reserve(3 * base.triangles.size());
  for (uint32_t f = 0; f < base.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      directed.insert(coding::detail::edge_key(base.triangles[f][k], base.triangles[f][(k + 1) % 3]), f);
  // Two passes over the faces: count, then fill (flat arrays, no per-vertex vector).
  std::vector<uint32_t> first(V + 1, 0);
  std::vector<Vec3> normal;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint32_t> fill;
    if (pass == 1) {
      for (size_t v = 0; v < V; ++v) first[v + 1] += first[v];
      normal.resize(first[V]);
      fill.assign(first.begin(), first.end() - 1);
    }
    auto add = [&](uint32_t v, const Vec3& n) {
      if (pass == 0) ++first[v + 1];
      else normal[fill[v]++] = n;
    };
    for (uint32_t f = 0; f < base.triangles.size(); ++f) {
      const Tri& t = base.triangles[f];
      const Vec3 n = normalized_or(
          cross(base.positions[t[1]] - base.positions[t[0]], base.positions[t[2]] - base.positions[t[0]]), Vec3{0, 0, 0});
      if (dot(n, n) == 0) continue;
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[k], b = t[(k + 1) % 3];
        add(a, n);
        if (directed.find(coding::detail::edge_key(b, a)) == coding::EdgeMap::kAbsent) {
          const Vec3 out = normalized_or(cross(base.positions[b] - base.positions[a], n), Vec3{0, 0, 0});
          add(a, out);
          add(b, out);
        }
      }
    }
  }
  std::vector<Vec3> target(V);
  for (size_t v = 0; v < V; ++v) target[v] = (base.positions[v] - q->origin) / q->step;
  std::vector<uint32_t> fan_first(V + 1, 0);
  for (const Tri& t : base.triangles)
    for (int k = 0; k < 3; ++k) ++fan_first[t[k] + 1];
  for (size_t v = 0; v < V; ++v) fan_first[v + 1] += fan_first[v];
  std::vector<std::array<uint32_t, 2>> fan(fan_first[V]);
  {
    std::vector<uint32_t> fill(fan_first.begin(), fan_first.end() - 1);
    for (const Tri& t : base.triangles)
      for (int k = 0; k < 3; ++k) fan[fill[t[k]]++] = {t[(k + 1) % 3], t[(k + 2) % 3]};
  }

  coding::ChunkModels after_connectivity;
  ModelCoder mc;
  std::vector<Tri> tris = q->triangles;
  std::vector<uint32_t> order;
  std::vector<coding::VertexBirth> births;
  if (!coding::code_base_connectivity(mc, after_connectivity, uint32_t(V), tris, &order, &births, format_version))
    return;
  const coding::Parallelograms pg(tris, V);
  // The predictor the writer would take for the rounded grid, then the choice under it;
  // kept only if it is cheaper at equal error (the choice is greedy: a moved vertex changes
  // later predictions, and on CAD faces on grid planes rounding is hard to beat).
  ChoosingCoder coder{{}, target, first, normal, fan_first, fan, 0.5 * freedom.normal, 0.5 * freedom.tangent};
  struct Outcome {
    double bits = HUGE_VAL, error = 0;  // error: summed over the vertices, in steps^2
  };
  auto run = [&](coding::BasePredictor p, bool free, std::vector<IVec3>* grid) {
    auto models = std::make_unique<coding::ChunkModels>(after_connectivity);
    coder.free = free;
    coder.bits = 0;
    coder.error_sum = 1.0 / 12, coder.error_count = 1;
    coder.placed = target;
    *grid = q->grid;
    Outcome o;
    if (coding::code_base_positions(coder, *models, tris, births, p, *grid, &pg))
      o = {coder.bits, coder.error_sum - 1.0 / 12};
    return o;
  };
  std::vector<IVec3> grid;
  coding::BasePredictor best{};
  Outcome plain;
  for (const coding::BasePredictor& p : coding::base_predictor_candidates(format_version)) {
    const Outcome o = run(p, false, &grid);
    if (o.bits < plain.bits) plain = o, best = p;
  }
  // Compared at equal error under the same model (bits = c - 3/2 V log2 D): the vertex
  // choices' linear price of error, exact for small changes, overvalues a large one.
  const Outcome chosen = run(best, true, &grid);
  auto at_equal_error = [&](const Outcome& o) { return o.bits + 1.5 * double(V) * std::log2(std::max(o.error, 1e-12) / double(V)); };
  if (at_equal_error(chosen) < at_equal_error(plain)) q->grid = std::move(grid);
}

}  // namespace nmsh
