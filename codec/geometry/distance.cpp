// Metro distance: sampling, BVH closest points in Morton order, chunked reduction on the task pool.
#include "codec/geometry/distance.h"

#include <algorithm>
#include <chrono>
#include <cfloat>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/geometry/sampling.h"
#include "common/parallel.h"

namespace nmsh {

bool measurable(const Mesh& m, std::string* why) {
  auto refuse = [&](std::string reason) {
    *why = std::move(reason);
    return false;
  };
  if (m.positions.empty()) return refuse("empty mesh (no vertices)");
  if (m.triangles.empty()) return refuse("no triangles");
  for (size_t i = 0; i < m.positions.size(); ++i)
    if (!is_finite(m.positions[i])) return refuse("vertex " + std::to_string(i) + " has a non-finite coordinate");
  const size_t V = m.positions.size();
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (m.triangles[t][k] >= V)
        return refuse("triangle " + std::to_string(t) + " has vertex index " + std::to_string(m.triangles[t][k]) +
                      " out of range (" + std::to_string(V) + " vertices)");
  return true;
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr size_t kChunk = 4096;  // fixed work unit: results do not depend on thread count
constexpr double kInf = std::numeric_limits<double>::infinity();

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Sums {
  double max = 0, sum = 0, sum2 = 0;
  size_t n = 0;
};

// Distances of `points` (Morton-sorted) to `target`, folded into one Sums per chunk.
// Within a chunk each query is bounded by the distance to the previous sample's closest
// point: that point lies on the surface, so the true answer is never farther.
void measure_chunk(const std::vector<Vec3>& points, size_t begin, size_t end, const TriangleBVH& target,
                   double floor, double tiny2, Sums& out) {
  Sums s;
  Vec3 prev;
  bool have_prev = false;
  for (size_t i = begin; i < end; ++i) {
    const Vec3& p = points[i];
    TriangleBVH::Closest c;
    if (have_prev) c = target.closest_point(p, norm2(p - prev) * (1 + 1e-9) + tiny2);
    if (c.face == UINT32_MAX) c = target.closest_point(p);
    double d = kInf;
    if (c.face != UINT32_MAX) {
      prev = c.point;
      have_prev = true;
      d = std::sqrt(c.dist2);
      if (d <= floor) d = 0;
    }
    s.max = std::max(s.max, d);
    s.sum += d;
    s.sum2 += d * d;
    ++s.n;
  }
  out = s;
}

Sums measure(const std::vector<Vec3>& points, const TriangleBVH& target, double floor, double tiny2, int threads) {
  const size_t chunks = (points.size() + kChunk - 1) / kChunk;
  std::vector<Sums> partial(chunks);
  parallel_for(chunks, threads, [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c)
      measure_chunk(points, c * kChunk, std::min(points.size(), (c + 1) * kChunk), target, floor, tiny2, partial[c]);
  }, 1);
  Sums total;
  for (const Sums& s : partial) {  // chunk order: bit-identical for any thread count
    total.max = std::max(total.max, s.max);
    total.sum += s.sum;
    total.sum2 += s.sum2;
    total.n += s.n;
  }
  return total;
}

// One surface prepared for measuring: its BVH (as target) and its samples (as source).
// The BVH builds while the surface is sampled.
// A BVH given to it (over the same mesh) is used as is.
struct Side {
  const Mesh& mesh;
  std::shared_ptr<const TriangleBVH> bvh;
  std::vector<Vec3> samples, vertices;
  double max_coordinate = 0;
  // n == 0: a target only (its BVH and vertices, no area samples).
  Side(const Mesh& m, size_t n, uint64_t seed, int threads, std::shared_ptr<const TriangleBVH> built = nullptr)
      : mesh(m), bvh(std::move(built)) {
    const auto sample = [&] {
      if (n > 0) {
        sample_surface(m, n, seed, samples);
        sort_morton(samples);
      }
      vertices = referenced_vertices(m);
      for (const Vec3& p : vertices)
        max_coordinate = std::max({max_coordinate, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
      sort_morton(vertices);
    };
    if (bvh)
      sample();
    else
      parallel_invoke(threads, [&] { bvh = std::make_shared<const TriangleBVH>(m); }, sample);
  }
};

// The chunks of `points` in index order, a fixed number at a time, until their sum of
// squared distances exceeds `stop_sum2` (or all are measured); the sums of the chunks
// measured. The stopping point does not depend on the thread count.
Sums measure_until(const std::vector<Vec3>& points, const TriangleBVH& target, double floor, double tiny2,
                   int threads, double stop_sum2, bool* stopped) {
  constexpr size_t kChunksPerStep = 8;
  const size_t chunks = (points.size() + kChunk - 1) / kChunk;
  std::vector<Sums> partial(chunks);
  Sums total;
  *stopped = false;
  for (size_t c0 = 0; c0 < chunks; c0 += kChunksPerStep) {
    const size_t c1 = std::min(chunks, c0 + kChunksPerStep);
    parallel_for(c1 - c0, threads, [&](size_t b, size_t e) {
      for (size_t c = c0 + b; c < c0 + e; ++c)
        measure_chunk(points, c * kChunk, std::min(points.size(), (c + 1) * kChunk), target, floor, tiny2, partial[c]);
    }, 1);
    for (size_t c = c0; c < c1; ++c) {
      total.max = std::max(total.max, partial[c].max);
      total.sum += partial[c].sum;
      total.sum2 += partial[c].sum2;
      total.n += partial[c].n;
    }
    if (c1 < chunks && total.sum2 > stop_sum2) {
      *stopped = true;
      break;
    }
  }
  return total;
}

DirectedDistance directed(const Side& from, const Side& to, double diag, double floor, double tiny2, int threads,
                          bool vertex_max) {
  const auto t0 = Clock::now();
  const Sums area = measure(from.samples, *to.bvh, floor, tiny2, threads);
  // Without vertex_max the vertices are still needed when there is no area to sample.
  const Sums verts = vertex_max || area.n == 0 ? measure(from.vertices, *to.bvh, floor, tiny2, threads) : Sums{};
  const Sums& avg = area.n > 0 ? area : verts;  // zero-area surface: its vertices are all there is
  DirectedDistance d;
  d.samples = area.n;
  d.vertices = verts.n;
  d.max_abs = std::max(area.max, verts.max);
  d.mean_abs = avg.n > 0 ? avg.sum / static_cast<double>(avg.n) : 0.0;
  d.rms_abs = avg.n > 0 ? std::sqrt(avg.sum2 / static_cast<double>(avg.n)) : 0.0;
  const auto frac = [diag](double x) { return diag > 0 ? x / diag : (x == 0 ? 0.0 : kInf); };
  d.max = frac(d.max_abs);
  d.mean = frac(d.mean_abs);
  d.rms = frac(d.rms_abs);
  d.seconds = seconds_since(t0);
  return d;
}

uint64_t seed_of_b(uint64_t seed) { return seed ^ 0x5bd1e9955bd1e995ULL; }  // B's samples independent of A's

DistanceReport compare(const Side& side_a, const Side& side_b, int threads, bool vertex_max, Clock::time_point t0) {
  DistanceReport r;
  r.diag = bounding_box(side_a.vertices).diagonal();
  const double floor = 16 * DBL_EPSILON * std::max(side_a.max_coordinate, side_b.max_coordinate);
  const double tiny2 = floor * floor;
  r.a_to_b = directed(side_a, side_b, r.diag, floor, tiny2, threads, vertex_max);
  r.b_to_a = directed(side_b, side_a, r.diag, floor, tiny2, threads, vertex_max);
  r.hausdorff_abs = std::max(r.a_to_b.max_abs, r.b_to_a.max_abs);
  r.mean_abs = std::max(r.a_to_b.mean_abs, r.b_to_a.mean_abs);
  r.rms_abs = std::max(r.a_to_b.rms_abs, r.b_to_a.rms_abs);
  r.hausdorff = std::max(r.a_to_b.max, r.b_to_a.max);
  r.mean = std::max(r.a_to_b.mean, r.b_to_a.mean);
  r.rms = std::max(r.a_to_b.rms, r.b_to_a.rms);
  r.psnr = r.rms > 0 ? -20.0 * std::log10(r.rms) : kInf;
  r.seconds = seconds_since(t0);
  return r;
}

}  // namespace

struct DistanceReference::Impl {
  DistanceOptions options;
  Side side;
  Impl(const Mesh& a, const DistanceOptions& o, std::shared_ptr<const TriangleBVH> bvh)
      : options(o), side(a, o.samples, o.seed, resolve_threads(o.threads), std::move(bvh)) {}
};

DistanceReference::DistanceReference(const Mesh& a, const DistanceOptions& options)
    : impl_(std::make_unique<Impl>(a, options, nullptr)) {}

DistanceReference::DistanceReference(const Mesh& a, std::shared_ptr<const TriangleBVH> bvh,
                                     const DistanceOptions& options)
    : impl_(std::make_unique<Impl>(a, options, bvh && &bvh->mesh() == &a ? std::move(bvh) : nullptr)) {}

DistanceReference::~DistanceReference() = default;

double DistanceReference::diagonal() const { return bounding_box(impl_->side.vertices).diagonal(); }

DistanceReport DistanceReference::measure(const Mesh& b) const {
  const auto t0 = Clock::now();
  const int threads = resolve_threads(impl_->options.threads);
  const Side side_b(b, impl_->options.samples, seed_of_b(impl_->options.seed), threads);
  return compare(impl_->side, side_b, threads, impl_->options.vertex_max, t0);
}

double DistanceReference::psnr_upper_bound(const Mesh& b) const {
  const int threads = resolve_threads(impl_->options.threads);
  const Side side_b(b, 0, 0, threads);
  const Side& side_a = impl_->side;
  // compare()'s numbers for the direction A -> B, which measure(b) takes the larger of.
  const double diag = bounding_box(side_a.vertices).diagonal();
  const double floor = 16 * DBL_EPSILON * std::max(side_a.max_coordinate, side_b.max_coordinate);
  const DirectedDistance d = directed(side_a, side_b, diag, floor, floor * floor, threads, impl_->options.vertex_max);
  return d.rms > 0 ? -20.0 * std::log10(d.rms) : kInf;
}

double DistanceReference::psnr_upper_bound(const Mesh& b, double below, bool* early) const {
  *early = false;
  const Side& side_a = impl_->side;
  if (side_a.samples.empty() || !std::isfinite(below)) return psnr_upper_bound(b);
  const int threads = resolve_threads(impl_->options.threads);
  const Side side_b(b, 0, 0, threads);
  const double diag = bounding_box(side_a.vertices).diagonal();
  if (!(diag > 0)) return psnr_upper_bound(b);
  const double floor = 16 * DBL_EPSILON * std::max(side_a.max_coordinate, side_b.max_coordinate);
  // PSNR < below  <=>  sum2 / n > (diag 10^(-below/20))^2, n = every sample; stop with a
  // relative margin far above the rounding of any order of summation.
  const double n = double(side_a.samples.size());
  const double rms_below = diag * std::pow(10.0, -below / 20.0);
  const double stop_sum2 = rms_below * rms_below * n * (1 + 1e-9);
  bool stopped = false;
  const Sums s = measure_until(side_a.samples, *side_b.bvh, floor, floor * floor, threads, stop_sum2, &stopped);
  if (stopped) {
    *early = true;
    // The samples measured so far, as if the rest were at distance 0: still >= the bound.
    const double rms = std::sqrt(s.sum2 / n) / diag;
    return std::min(rms > 0 ? -20.0 * std::log10(rms) : kInf, std::nextafter(below, -kInf));
  }
  const double rms = std::sqrt(s.sum2 / double(s.n)) / diag;
  return rms > 0 ? -20.0 * std::log10(rms) : kInf;
}

DistanceReport mesh_distance(const Mesh& a, const Mesh& b, const DistanceOptions& options) {
  const auto t0 = Clock::now();
  const int threads = resolve_threads(options.threads);
  const Side side_a(a, options.samples, options.seed, threads);
  const Side side_b(b, options.samples, seed_of_b(options.seed), threads);
  return compare(side_a, side_b, threads, options.vertex_max, t0);
}

}  // namespace nmsh
