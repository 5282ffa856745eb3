// TriangleBVH: closest points and line hits against brute force, edge/vertex robustness,
// degenerate triangles.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <thread>

#include "codec/geometry/bvh.h"
#include "codec/geometry/sampling.h"
#include "codec/mesh/generators.h"
#include "common/parallel.h"

using namespace nmsh;

namespace {

// The generators' planar n x n grid over [0,1]^2, lifted to z = height(x, y).
template <class F>
Mesh height_grid(int n, F height) {
  Mesh m = grid(n, n);
  for (Vec3& p : m.positions) p.z = height(p.x, p.y);
  return m;
}

// Rotation about a fixed oblique axis, so no coordinate is exactly representable.
Vec3 rotate(const Vec3& p) {
  const Vec3 k = Vec3{0.3, -0.5, 0.8} / norm(Vec3{0.3, -0.5, 0.8});
  const double c = std::cos(0.7), s = std::sin(0.7);
  return p * c + cross(k, p) * s + k * (dot(k, p) * (1 - c));
}

Vec3 random_point(Rng& rng, const Vec3& lo, const Vec3& hi) {
  return {lo.x + (hi.x - lo.x) * rng.uniform(), lo.y + (hi.y - lo.y) * rng.uniform(),
          lo.z + (hi.z - lo.z) * rng.uniform()};
}

Vec3 random_direction(Rng& rng) {
  for (;;) {
    const Vec3 d{2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1};
    if (norm2(d) > 0.01 && norm2(d) <= 1) return d / norm(d);
  }
}

// Independent reference: project onto the plane; inside -> plane distance, else the
// nearest of the three edges (or vertices for a point-like triangle).
double reference_dist2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  auto seg = [&](const Vec3& u, const Vec3& v) {
    const Vec3 e = v - u;
    const double l2 = norm2(e);
    const double s = l2 > 0 ? std::clamp(dot(p - u, e) / l2, 0.0, 1.0) : 0.0;
    return norm2(p - (u + e * s));
  };
  const double edges = std::min({seg(a, b), seg(b, c), seg(c, a)});
  const Vec3 n = cross(b - a, c - a);
  const double n2 = norm2(n);
  if (!(n2 > 0)) return edges;
  const Vec3 q = p - n * (dot(p - a, n) / n2);
  const double wa = dot(cross(b - q, c - q), n), wb = dot(cross(c - q, a - q), n), wc = dot(cross(a - q, b - q), n);
  if (wa >= 0 && wb >= 0 && wc >= 0) return std::min(edges, norm2(p - q));
  return edges;
}

double brute_force_dist2(const Mesh& m, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Tri& f : m.triangles)
    best = std::min(best, reference_dist2(p, m.positions[f[0]], m.positions[f[1]], m.positions[f[2]]));
  return best;
}

std::vector<TriangleBVH::LineHit> brute_force_hits(const Mesh& m, const Vec3& o, const Vec3& d, double t0, double t1) {
  std::vector<TriangleBVH::LineHit> hits;
  for (uint32_t f = 0; f < m.triangles.size(); ++f) {
    TriangleBVH::LineHit h;
    h.face = f;
    const Tri& t = m.triangles[f];
    if (line_triangle(o, d, m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], h.t, h.b) && h.t >= t0 && h.t <= t1)
      hits.push_back(h);
  }
  return hits;
}

bool face_has_vertex(const Mesh& m, uint32_t face, uint32_t v) {
  const Tri& t = m.triangles[face];
  return t[0] == v || t[1] == v || t[2] == v;
}

}  // namespace

TEST_CASE("point-triangle closest point matches an independent reference") {
  Rng rng(7);
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a = random_point(rng, {-1, -1, -1}, {1, 1, 1});
    const Vec3 b = random_point(rng, {-1, -1, -1}, {1, 1, 1});
    // Every fourth triangle is a sliver: c almost on segment ab.
    const Vec3 c = i % 4 ? random_point(rng, {-1, -1, -1}, {1, 1, 1}) : a + (b - a) * rng.uniform() + Vec3{1e-7, 0, 0};
    const Vec3 p = random_point(rng, {-2, -2, -2}, {2, 2, 2});
    const PointTriangle r = closest_point_on_triangle(p, a, b, c);
    CHECK(r.dist2 == doctest::Approx(reference_dist2(p, a, b, c)).epsilon(1e-12).scale(1.0));
    // The point is where the barycentrics say, and the distance is to that point.
    const Vec3 q = a * r.b[0] + b * r.b[1] + c * r.b[2];
    CHECK(norm(q - r.point) < 1e-12);
    CHECK(r.dist2 == doctest::Approx(norm2(p - r.point)).epsilon(1e-12));
    CHECK(std::min({r.b[0], r.b[1], r.b[2]}) >= -1e-12);
    CHECK(r.b[0] + r.b[1] + r.b[2] == doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("degenerate triangles give finite, exact closest points") {
  // Collinear, two equal corners (the 0/0 case of Ericson's edge regions), a single point.
  const Vec3 tris[][3] = {{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}},
                          {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}},
                          {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}},
                          {{0, 0, 0}, {2, 0, 0}, {1, 0, 0}}};
  Rng rng(3);
  for (const auto& t : tris) {
    for (int i = 0; i < 2000; ++i) {
      // Include points exactly perpendicular to the segment through a corner.
      const Vec3 p = i % 10 == 0 ? t[0] + Vec3{0, 0, 1.0 + i} : random_point(rng, {-3, -3, -3}, {3, 3, 3});
      const PointTriangle r = closest_point_on_triangle(p, t[0], t[1], t[2]);
      REQUIRE(std::isfinite(r.dist2));
      REQUIRE(is_finite(r.point));
      CHECK(r.dist2 == doctest::Approx(reference_dist2(p, t[0], t[1], t[2])).epsilon(1e-12).scale(1.0));
    }
  }
  // The same triangles inside a BVH: queries, line hits and sampling stay finite.
  Mesh m;
  for (const auto& t : tris) {
    const uint32_t base = static_cast<uint32_t>(m.positions.size());
    for (int k = 0; k < 3; ++k) m.positions.push_back(t[k]);
    m.triangles.push_back({base, base + 1, base + 2});
  }
  TriangleBVH bvh(m);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 p = random_point(rng, {-3, -3, -3}, {3, 3, 3});
    const TriangleBVH::Closest c = bvh.closest_point(p);
    REQUIRE(c.face < m.triangles.size());
    CHECK(std::isfinite(c.dist2));
    CHECK(c.dist2 == doctest::Approx(brute_force_dist2(m, p)).epsilon(1e-12).scale(1.0));
    std::vector<TriangleBVH::LineHit> hits;
    bvh.intersect_line(p, random_direction(rng), -1e9, 1e9, hits);
    CHECK(hits.empty());  // zero-area triangles are never hit
  }
  std::vector<Vec3> samples;
  sample_surface(m, 1000, 1, samples);
  CHECK(samples.empty());
}

TEST_CASE("BVH closest point equals brute force on random points") {
  // A rotated bumpy grid (open, non-convex) and a perturbed sphere.
  Mesh a = height_grid(40, [](double x, double y) { return 0.1 * std::sin(9 * x) * std::cos(7 * y); });
  for (Vec3& p : a.positions) p = rotate(p);
  Mesh b = icosphere(3, 1.0);
  Rng jitter(11);
  for (Vec3& p : b.positions) p = p * (1 + 0.05 * (jitter.uniform() - 0.5));
  for (const Mesh* m : {&a, &b}) {
    TriangleBVH bvh(*m);
    CHECK(bvh.num_nodes() > 1);
    const BBox box = bounding_box(m->positions);
    const Vec3 margin = (box.hi - box.lo) * 0.5;
    Rng rng(5);
    for (int i = 0; i < 3000; ++i) {
      // Points near the surface (the hard, common case) and far from it.
      const Vec3 p = i % 2 ? random_point(rng, box.lo - margin, box.hi + margin)
                           : m->positions[rng.next() % m->positions.size()] + random_direction(rng) * 1e-3;
      const TriangleBVH::Closest c = bvh.closest_point(p);
      REQUIRE(c.face < m->triangles.size());
      CHECK(c.dist2 == doctest::Approx(brute_force_dist2(*m, p)).epsilon(1e-12).scale(1.0));
      const Tri& f = m->triangles[c.face];
      const Vec3 q = m->positions[f[0]] * c.b[0] + m->positions[f[1]] * c.b[1] + m->positions[f[2]] * c.b[2];
      CHECK(norm(q - c.point) < 1e-12);
      CHECK(norm2(p - c.point) == doctest::Approx(c.dist2).epsilon(1e-12).scale(1.0));
      // The bound: just below the answer finds nothing, at or above it finds the same.
      if (c.dist2 > 1e-20) {
        CHECK(bvh.closest_point(p, c.dist2 * (1 - 1e-9)).face == UINT32_MAX);
        const TriangleBVH::Closest bounded = bvh.closest_point(p, c.dist2 * (1 + 1e-9));
        CHECK(bounded.dist2 == c.dist2);
        CHECK(bounded.face == c.face);
      }
    }
  }
}

TEST_CASE("BVH line hits equal brute force for random lines") {
  Mesh m = icosphere(3, 1.0);
  Rng jitter(2);
  for (Vec3& p : m.positions) p = p * (1 + 0.3 * (jitter.uniform() - 0.5));  // non-convex
  TriangleBVH bvh(m);
  Rng rng(9);
  std::vector<TriangleBVH::LineHit> hits;
  size_t total = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 o = random_point(rng, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5});
    const Vec3 d = random_direction(rng) * (0.5 + rng.uniform());
    const double t0 = i % 3 == 0 ? 0.0 : -1e300, t1 = 1e300;  // rays and full lines
    bvh.intersect_line(o, d, t0, t1, hits);
    std::vector<TriangleBVH::LineHit> ref = brute_force_hits(m, o, d, t0, t1);
    REQUIRE(hits.size() == ref.size());  // generic lines: no edge/vertex hits to merge
    std::sort(ref.begin(), ref.end(), [](auto& x, auto& y) { return std::fabs(x.t) < std::fabs(y.t); });
    for (size_t k = 0; k < hits.size(); ++k) {
      CHECK(hits[k].face == ref[k].face);
      CHECK(hits[k].t == ref[k].t);
      if (k > 0) CHECK(std::fabs(hits[k - 1].t) <= std::fabs(hits[k].t));
      const Tri& f = m.triangles[hits[k].face];
      const Vec3 q = m.positions[f[0]] * hits[k].b[0] + m.positions[f[1]] * hits[k].b[1] + m.positions[f[2]] * hits[k].b[2];
      CHECK(norm(q - (o + d * hits[k].t)) < 1e-9);
    }
    total += hits.size();
  }
  CHECK(total > 2000);  // the lines do hit the surface
}

TEST_CASE("lines through grid vertices and edges are never missed and counted once") {
  for (bool rotated : {false, true}) {
    Mesh m = height_grid(16, [](double, double) { return 0.0; });
    if (rotated)
      for (Vec3& p : m.positions) p = rotate(p);
    const Vec3 normal = rotated ? rotate({0, 0, 1}) : Vec3{0, 0, 1};
    TriangleBVH bvh(m);
    Rng rng(rotated ? 21 : 20);
    std::vector<TriangleBVH::LineHit> hits;
    auto check_line = [&](const Vec3& through, uint32_t vertex) {
      Vec3 d = random_direction(rng);
      if (std::fabs(dot(d, normal)) < 0.2) d = d + normal;  // not grazing
      const Vec3 o = through - d * (0.5 + rng.uniform());  // the line meets the grid at t = |...|
      bvh.intersect_line(o, d, -1e300, 1e300, hits);
      REQUIRE(hits.size() == 1);
      const Vec3 h = o + d * hits[0].t;
      CHECK(norm(h - through) < 1e-12);
      if (vertex != UINT32_MAX) CHECK(face_has_vertex(m, hits[0].face, vertex));
    };
    // Every interior and boundary vertex, the midpoint of every edge.
    for (uint32_t v = 0; v < m.positions.size(); ++v) check_line(m.positions[v], v);
    for (const Tri& f : m.triangles)
      for (int k = 0; k < 3; ++k) check_line((m.positions[f[k]] + m.positions[f[(k + 1) % 3]]) * 0.5, UINT32_MAX);
  }
}

TEST_CASE("lines through the centre of a sphere cross it exactly twice, even through vertices") {
  const Mesh m = icosphere(3, 1.0);
  TriangleBVH bvh(m);
  std::vector<TriangleBVH::LineHit> hits;
  std::vector<Vec3> targets = m.positions;  // vertices, edge midpoints, centroids
  for (const Tri& f : m.triangles) {
    targets.push_back((m.positions[f[0]] + m.positions[f[1]]) * 0.5);
    targets.push_back((m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]) / 3.0);
  }
  for (const Vec3& p : targets) {
    bvh.intersect_line({0, 0, 0}, p, -1e300, 1e300, hits);
    REQUIRE(hits.size() == 2);
    CHECK(std::fabs(hits[0].t) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(std::fabs(hits[1].t) == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(hits[0].t * hits[1].t < 0);
    // Clamped to a ray: only the forward crossing.
    bvh.intersect_line({0, 0, 0}, p, 0, 1e300, hits);
    REQUIRE(hits.size() == 1);
    CHECK(hits[0].t == doctest::Approx(1.0).epsilon(1e-12));
    // A segment stopping short of the surface: nothing.
    bvh.intersect_line({0, 0, 0}, p, 0, 0.5, hits);
    CHECK(hits.empty());
  }
}

TEST_CASE("concurrent queries give the same answers as serial ones") {
  const Mesh m = icosphere(4, 1.0);
  TriangleBVH bvh(m);
  std::vector<Vec3> pts;
  Rng rng(4);
  for (int i = 0; i < 20000; ++i) pts.push_back(random_point(rng, {-2, -2, -2}, {2, 2, 2}));
  std::vector<double> serial(pts.size()), par(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) serial[i] = bvh.closest_point(pts[i]).dist2;
  auto run = [&](size_t begin, size_t step) {
    for (size_t i = begin; i < pts.size(); i += step) par[i] = bvh.closest_point(pts[i]).dist2;
  };
  std::thread t1(run, 0, 2), t2(run, 1, 2);
  t1.join();
  t2.join();
  CHECK(serial == par);
}

TEST_CASE("a BVH large enough to build in parallel has the same layout and answers for 1 and 4 threads") {
  Mesh m = icosphere(6, 1.0);  // 81920 triangles: its top levels split into tasks
  Rng jitter(12);
  for (Vec3& p : m.positions) p = p * (1 + 0.02 * (jitter.uniform() - 0.5));
  std::vector<Vec3> pts;
  Rng rng(6);
  for (int i = 0; i < 4000; ++i)
    pts.push_back(i % 2 ? random_point(rng, {-1.5, -1.5, -1.5}, {1.5, 1.5, 1.5})
                        : m.positions[rng.next() % m.positions.size()] + random_direction(rng) * 1e-3);
  std::vector<TriangleBVH::Closest> answers[2];
  size_t nodes[2];
  for (int run = 0; run < 2; ++run) {
    const ThreadLimit limit(run == 0 ? 1 : 4);
    const TriangleBVH bvh(m);
    nodes[run] = bvh.num_nodes();
    for (const Vec3& p : pts) answers[run].push_back(bvh.closest_point(p));
  }
  CHECK(nodes[0] == nodes[1]);
  for (size_t i = 0; i < pts.size(); ++i) {
    const TriangleBVH::Closest &a = answers[0][i], &b = answers[1][i];
    REQUIRE(a.face == b.face);
    CHECK(a.dist2 == b.dist2);
    CHECK((a.b[0] == b.b[0] && a.b[1] == b.b[1] && a.b[2] == b.b[2]));
    if (i % 40 == 0) CHECK(a.dist2 == doctest::Approx(brute_force_dist2(m, pts[i])).epsilon(1e-12).scale(1.0));
  }
}

TEST_CASE("empty mesh: no closest point, no hits") {
  Mesh m;
  TriangleBVH bvh(m);
  CHECK(bvh.closest_point({1, 2, 3}).face == UINT32_MAX);
  std::vector<TriangleBVH::LineHit> hits{{0, 0, {0, 0, 0}}};
  bvh.intersect_line({0, 0, 0}, {1, 0, 0}, -1, 1, hits);
  CHECK(hits.empty());
}
