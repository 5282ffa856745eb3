// Metro distance: known answers (self, translated cube, concentric spheres), sampling
// exactness, determinism, degenerate and empty inputs.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <tuple>

#include "codec/geometry/bvh.h"
#include "codec/geometry/distance.h"
#include "codec/geometry/sampling.h"
#include "codec/mesh/generators.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

// Surface of the unit cube [0,1]^3, each face a k x k grid.
Mesh grid_cube(int k) {
  Mesh m = cube(1.0, k);
  for (Vec3& p : m.positions) p += Vec3{0.5, 0.5, 0.5};
  return m;
}

Mesh transformed(Mesh m, double scale, const Vec3& shift) {
  for (Vec3& p : m.positions) p = p * scale + shift;
  return m;
}

Vec3 rotate(const Vec3& p) {
  const Vec3 k = Vec3{0.3, -0.5, 0.8} / norm(Vec3{0.3, -0.5, 0.8});
  const double c = std::cos(0.7), s = std::sin(0.7);
  return p * c + cross(k, p) * s + k * (dot(k, p) * (1 - c));
}

void check_no_nan(const DistanceReport& r) {
  for (double x : {r.hausdorff, r.mean, r.rms, r.psnr, r.diag, r.a_to_b.max, r.a_to_b.mean, r.a_to_b.rms,
                   r.b_to_a.max, r.b_to_a.mean, r.b_to_a.rms})
    CHECK(!std::isnan(x));
}

bool same(const DirectedDistance& x, const DirectedDistance& y) {
  return x.max == y.max && x.mean == y.mean && x.rms == y.rms && x.samples == y.samples && x.vertices == y.vertices;
}

}  // namespace

TEST_CASE("sampling gives each triangle floor or ceil of its share, inside the triangle") {
  // Two triangles with areas 1 : 3 and a zero-area one.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {5, 0, 0}, {8, 0, 0}, {5, 2, 0}, {9, 9, 9}, {9, 9, 9}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}, {6, 7, 6}};
  for (size_t n : {1u, 7u, 1000u, 12345u}) {
    std::vector<Vec3> pts;
    std::vector<uint32_t> faces;
    sample_surface(m, n, 42, pts, &faces);
    REQUIRE(pts.size() == faces.size());
    size_t count[3] = {0, 0, 0};
    for (size_t i = 0; i < pts.size(); ++i) {
      ++count[faces[i]];
      const Vec3& p = pts[i];
      CHECK(p.z == 0);
      if (faces[i] == 0) CHECK((p.x >= 0 && p.y >= 0 && 2 * p.x + p.y <= 2 + 1e-12));
      if (faces[i] == 1) CHECK((p.x >= 5 && p.y >= 0 && 2 * (p.x - 5) + 3 * p.y <= 6 + 1e-12));
    }
    const double share0 = n * 0.25, share1 = n * 0.75;
    CHECK(count[0] >= std::floor(share0));
    CHECK(count[0] <= std::floor(share0) + 1);
    CHECK(count[1] >= std::floor(share1));
    CHECK(count[1] <= std::floor(share1) + 1);
    CHECK(count[2] == 0);
  }
  // Uniform inside: the mean of many samples is the centroid.
  std::vector<Vec3> pts;
  Mesh one;
  one.positions = {{0, 0, 0}, {3, 0, 0}, {0, 3, 0}};
  one.triangles = {{0, 1, 2}};
  sample_surface(one, 200000, 9, pts);
  Vec3 mean;
  for (const Vec3& p : pts) mean += p;
  mean = mean / static_cast<double>(pts.size());
  CHECK(mean.x == doctest::Approx(1.0).epsilon(0.005));
  CHECK(mean.y == doctest::Approx(1.0).epsilon(0.005));
}

TEST_CASE("sampling is deterministic and seed-dependent; Morton order is a coherent permutation") {
  const Mesh m = icosphere(3, 1.0);
  std::vector<Vec3> a, b, c;
  sample_surface(m, 5000, 1, a);
  sample_surface(m, 5000, 1, b);
  sample_surface(m, 5000, 2, c);
  CHECK(a == b);
  CHECK(a != c);
  // Scatter the samples (face order is already fairly coherent), then sort.
  Rng rng(3);
  for (size_t i = a.size() - 1; i > 0; --i) std::swap(a[i], a[rng.next() % (i + 1)]);
  std::vector<Vec3> sorted = a;
  sort_morton(sorted);
  auto key = [](const Vec3& p, const Vec3& q) { return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z); };
  std::vector<Vec3> x = a, y = sorted;
  std::sort(x.begin(), x.end(), key);
  std::sort(y.begin(), y.end(), key);
  CHECK(x == y);
  auto path = [](const std::vector<Vec3>& p) {
    double s = 0;
    for (size_t i = 1; i < p.size(); ++i) s += norm(p[i] - p[i - 1]);
    return s;
  };
  CHECK(path(sorted) < 0.1 * path(a));  // consecutive samples are neighbours
}

TEST_CASE("a mesh against itself: all zero, PSNR infinite") {
  const Mesh m = transformed(icosphere(4, 1.0), 3.7, {100, -20, 5});  // away from the origin
  DistanceOptions opt;
  opt.samples = 100000;
  const DistanceReport r = mesh_distance(m, m, opt);
  CHECK(r.hausdorff == 0);
  CHECK(r.mean == 0);
  CHECK(r.rms == 0);
  CHECK(r.a_to_b.max == 0);
  CHECK(r.b_to_a.max == 0);
  CHECK(std::isinf(r.psnr));
  CHECK(r.psnr > 0);
  CHECK(r.a_to_b.samples > 99000);
  CHECK(r.a_to_b.samples < 101000);
  CHECK(r.a_to_b.vertices == m.positions.size());
  CHECK(r.diag == doctest::Approx(3.7 * 2 * std::sqrt(3.0)).epsilon(0.05));
}

TEST_CASE("a real mesh against itself is zero") {
  Mesh m;
  std::string error;
  const std::string path = std::string(NMSH_CORPUS_DIR) + "/fandisk.obj";
  REQUIRE_MESSAGE(std::ifstream(path).good(), path << " missing");
  REQUIRE_MESSAGE(read_mesh(path, m, error), error);
  DistanceOptions opt;
  opt.samples = 200000;
  const DistanceReport r = mesh_distance(m, m, opt);
  CHECK(r.hausdorff == 0);
  CHECK(std::isinf(r.psnr));
}

TEST_CASE("a cube translated along a face normal: Hausdorff is the translation, mean/RMS analytic") {
  // A = [0,1]^3, B = A + (d,0,0). Max distance d, reached on the whole face x = 0 (and
  // by symmetry on B's face x = 1+d). Per face of A (area 1 each, 6 in total):
  //   x = 0: d;  x = 1 (inside B): min(d, distance to the face's border), c = d < 1/2;
  //   four sides: d - x for x < d, else 0.
  // mean = (d + (1 - (1-2d)^3)/6 + 4 d^2/2) / 6
  // mean square = (d^2 + (d^2 - 8d^3/3 + 2d^4) + 4 d^3/3) / 6
  const double d = 0.3;
  const Mesh a = grid_cube(8);
  const Mesh b = transformed(a, 1.0, {d, 0, 0});
  DistanceOptions opt;
  opt.samples = 400000;
  const DistanceReport r = mesh_distance(a, b, opt);
  const double mean = (d + (1 - std::pow(1 - 2 * d, 3)) / 6 + 2 * d * d) / 6;
  const double rms = std::sqrt((d * d + (d * d - 8 * d * d * d / 3 + 2 * std::pow(d, 4)) + 4 * d * d * d / 3) / 6);
  for (const DirectedDistance* dd : {&r.a_to_b, &r.b_to_a}) {
    CHECK(dd->max_abs == doctest::Approx(d).epsilon(1e-12));
    CHECK(dd->mean_abs == doctest::Approx(mean).epsilon(0.01));
    CHECK(dd->rms_abs == doctest::Approx(rms).epsilon(0.01));
  }
  MESSAGE("cube: max " << r.hausdorff_abs << " mean " << r.a_to_b.mean_abs << " / " << r.b_to_a.mean_abs
                       << " (analytic " << mean << ") rms " << r.a_to_b.rms_abs << " / " << r.b_to_a.rms_abs
                       << " (analytic " << rms << ")");
  CHECK(r.diag == doctest::Approx(std::sqrt(3.0)).epsilon(1e-15));
  CHECK(r.hausdorff == doctest::Approx(d / std::sqrt(3.0)).epsilon(1e-12));
  CHECK(r.rms == doctest::Approx(std::max(r.a_to_b.rms, r.b_to_a.rms)).epsilon(1e-15));
  CHECK(r.psnr == doctest::Approx(20 * std::log10(std::sqrt(3.0) / r.rms_abs)).epsilon(1e-12));
}

TEST_CASE("concentric spheres of radius 1 and 1.01: every distance is 0.01") {
  // Level 6: chordal error (sagitta) about 4.5e-5, under 0.5 % of the 0.01 gap.
  const Mesh a = icosphere(6, 1.0);
  SUBCASE("same tessellation, scaled: distances in [0.01 (1 - sagitta), 0.01]") {
    const Mesh b = transformed(a, 1.01, {0, 0, 0});
    DistanceOptions opt;
    opt.samples = 200000;
    const DistanceReport r = mesh_distance(a, b, opt);
    for (const DirectedDistance* dd : {&r.a_to_b, &r.b_to_a}) {
      CHECK(dd->max_abs <= 0.01 * (1 + 1e-12));
      CHECK(dd->max_abs >= 0.01 * (1 - 1e-4));
      CHECK(dd->mean_abs >= 0.01 * (1 - 1e-4));
      CHECK(dd->mean_abs <= dd->rms_abs);
      CHECK(dd->rms_abs <= dd->max_abs);
    }
  }
  SUBCASE("rotated tessellation: within 1 % of 0.01") {
    Mesh b = transformed(a, 1.01, {0, 0, 0});
    for (Vec3& p : b.positions) p = rotate(p);
    DistanceOptions opt;
    opt.samples = 200000;
    const DistanceReport r = mesh_distance(a, b, opt);
    MESSAGE("spheres: a->b max " << r.a_to_b.max_abs << " mean " << r.a_to_b.mean_abs << " rms " << r.a_to_b.rms_abs
                                 << "; b->a max " << r.b_to_a.max_abs << " mean " << r.b_to_a.mean_abs << " rms "
                                 << r.b_to_a.rms_abs << "; psnr " << r.psnr);
    for (const DirectedDistance* dd : {&r.a_to_b, &r.b_to_a}) {
      CHECK(dd->max_abs == doctest::Approx(0.01).epsilon(0.01));
      CHECK(dd->mean_abs == doctest::Approx(0.01).epsilon(0.01));
      CHECK(dd->rms_abs == doctest::Approx(0.01).epsilon(0.01));
    }
    CHECK(r.psnr == doctest::Approx(20 * std::log10(r.diag / 0.01)).epsilon(0.002));
  }
}

TEST_CASE("repeatable: same inputs give identical numbers for any thread count") {
  const Mesh a = icosphere(4, 1.0);
  Mesh b = a;
  for (size_t i = 0; i < b.positions.size(); ++i) b.positions[i] = b.positions[i] * (1 + 0.01 * std::sin(double(i)));
  DistanceOptions opt;
  opt.samples = 100000;
  const DistanceReport r1 = mesh_distance(a, b, opt), r2 = mesh_distance(a, b, opt);
  opt.threads = 1;
  const DistanceReport r3 = mesh_distance(a, b, opt);
  opt.threads = 3;
  const DistanceReport r4 = mesh_distance(a, b, opt);
  for (const DistanceReport* r : {&r2, &r3, &r4}) {
    CHECK(same(r1.a_to_b, r->a_to_b));
    CHECK(same(r1.b_to_a, r->b_to_a));
    CHECK(r1.psnr == r->psnr);
  }
  opt.seed = 2;
  const DistanceReport r5 = mesh_distance(a, b, opt);
  CHECK(r5.a_to_b.mean != r1.a_to_b.mean);  // a different sample set...
  CHECK(r5.a_to_b.mean == doctest::Approx(r1.a_to_b.mean).epsilon(0.02));  // ...measuring the same thing
  CHECK(r1.hausdorff > 0);
  CHECK(r1.a_to_b.max >= r1.a_to_b.rms);
  CHECK(r1.a_to_b.rms >= r1.a_to_b.mean);
}

TEST_CASE("a prepared reference measures exactly like mesh_distance, for several meshes") {
  const Mesh a = icosphere(4, 1.0);
  DistanceOptions opt;
  opt.samples = 50000;
  const DistanceReference ref(a, opt);
  CHECK(ref.diagonal() == mesh_distance(a, a, opt).diag);
  for (double s : {1.001, 1.02}) {
    const Mesh b = transformed(a, s, {0.01, 0, 0});
    const DistanceReport x = ref.measure(b), y = mesh_distance(a, b, opt);
    CHECK(same(x.a_to_b, y.a_to_b));
    CHECK(same(x.b_to_a, y.b_to_a));
    CHECK(x.psnr == y.psnr);
    CHECK(x.rms > 0);
  }
}

TEST_CASE("a reference over a BVH built elsewhere measures the same; a BVH over another mesh is not used") {
  const Mesh a = icosphere(4, 1.0), other = icosphere(2, 1.0);
  DistanceOptions opt;
  opt.samples = 50000;
  const DistanceReference own(a, opt);
  const DistanceReference shared(a, std::make_shared<const TriangleBVH>(a), opt);
  const DistanceReference wrong(a, std::make_shared<const TriangleBVH>(other), opt);  // builds its own
  const DistanceReference none(a, nullptr, opt);
  const Mesh b = transformed(a, 1.02, {0.01, 0, 0});
  const DistanceReport x = own.measure(b);
  for (const DistanceReference* r : {&shared, &wrong, &none}) {
    const DistanceReport y = r->measure(b);
    CHECK(same(x.a_to_b, y.a_to_b));
    CHECK(same(x.b_to_a, y.b_to_a));
    CHECK(x.psnr == y.psnr);
  }
  CHECK(x.rms > 0);
}

TEST_CASE("without vertex_max: the same RMS, mean and PSNR, no vertex queries, the maximum a lower bound") {
  const Mesh a = icosphere(4, 1.0), b = transformed(icosphere(2, 1.0), 1.01, {0.01, 0, 0});
  DistanceOptions full, rms_only;
  full.samples = rms_only.samples = 50000;
  rms_only.vertex_max = false;
  const DistanceReference ref(a, rms_only);
  for (const DistanceReport& x : {mesh_distance(a, b, rms_only), ref.measure(b)}) {
    const DistanceReport y = mesh_distance(a, b, full);
    CHECK(x.psnr == y.psnr);
    CHECK(x.rms == y.rms);
    CHECK(x.mean == y.mean);
    CHECK(x.a_to_b.samples == y.a_to_b.samples);
    CHECK(x.a_to_b.vertices == 0);
    CHECK(x.b_to_a.vertices == 0);
    CHECK(y.b_to_a.vertices == b.positions.size());
    CHECK(x.hausdorff <= y.hausdorff);
    CHECK(x.hausdorff > 0);
  }
  // A zero-area surface has only its vertices: they are still measured.
  Mesh flat = a;
  for (Vec3& p : flat.positions) p = {p.x, 0, 0};
  const DistanceReport z = mesh_distance(a, flat, rms_only);
  CHECK(z.b_to_a.vertices > 0);
  CHECK(std::isfinite(z.rms));
}

TEST_CASE("psnr_upper_bound is the A-to-B direction alone: never below measure's PSNR, equal where that direction is the larger") {
  const Mesh a = icosphere(4, 1.0);
  DistanceOptions opt;
  opt.samples = 50000;
  opt.vertex_max = false;
  const DistanceReference ref(a, opt);
  // A coarse inscribed sphere (A -> B and B -> A differ) and a grown copy.
  for (const Mesh& b : {icosphere(1, 1.0), transformed(icosphere(2, 1.0), 1.01, {0.01, 0, 0}), transformed(a, 1.02, {})}) {
    const DistanceReport x = ref.measure(b);
    const double ub = ref.psnr_upper_bound(b);
    CAPTURE(x.psnr);
    CAPTURE(ub);
    CHECK(ub >= x.psnr);
    CHECK(ub == -20.0 * std::log10(x.a_to_b.rms));
    if (x.a_to_b.rms >= x.b_to_a.rms) CHECK(ub == x.psnr);
  }
}

TEST_CASE("psnr_upper_bound with a threshold: the full bound when it clears it, else stops early below it") {
  const Mesh a = icosphere(4, 1.0);
  DistanceOptions opt;
  opt.samples = 200000;  // 49 chunks: several steps of measure_until
  opt.vertex_max = false;
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    opt.threads = threads;
    const DistanceReference ref(a, opt);
    for (const Mesh& b : {icosphere(1, 1.0), icosphere(3, 1.0), transformed(a, 1.001, {})}) {
      const double full = ref.psnr_upper_bound(b);
      CAPTURE(full);
      for (double below : {full - 10, full - 1e-6, full, full + 1e-6, full + 0.5, full + 30}) {
        CAPTURE(below);
        bool early = true;
        const double v = ref.psnr_upper_bound(b, below, &early);
        if (full >= below) {
          CHECK(!early);
          CHECK(v == full);  // bit-identical to the one-argument bound
        } else {
          CHECK(v >= full);  // still a bound
          CHECK(v < below);  // and proves the answer
          // Far below the threshold, the first step of chunks decides.
          if (below > full + 20) CHECK(early);
        }
      }
    }
  }
}

TEST_CASE("degenerate triangles, zero-area and empty meshes give no NaN") {
  const Mesh a = grid_cube(4);
  Mesh b = a;
  // B adds a segment-like and a point-like triangle sticking out of the top face.
  const uint32_t base = static_cast<uint32_t>(b.positions.size());
  b.positions.push_back({0.5, 0.5, 1});
  b.positions.push_back({0.5, 0.5, 1});
  b.positions.push_back({0.5, 0.5, 2});
  b.triangles.push_back({base, base + 1, base + 2});
  b.triangles.push_back({base, base, base});
  DistanceOptions opt;
  opt.samples = 20000;
  DistanceReport r = mesh_distance(a, b, opt);
  check_no_nan(r);
  CHECK(r.b_to_a.max_abs == doctest::Approx(1.0).epsilon(1e-9));  // B's vertex (0.5,0.5,2) is 1 from the cube
  CHECK(r.a_to_b.max_abs == 0);

  // A zero-area source is measured by its vertices only.
  Mesh flat;
  flat.positions = {{0.5, 0.5, 3}, {0.5, 0.5, 4}, {0.5, 0.5, 5}};
  flat.triangles = {{0, 1, 2}};
  r = mesh_distance(flat, a, opt);
  check_no_nan(r);
  CHECK(r.a_to_b.samples == 0);
  CHECK(r.a_to_b.vertices == 3);
  CHECK(r.a_to_b.max_abs == doctest::Approx(4.0).epsilon(1e-12));
  CHECK(r.a_to_b.mean_abs == doctest::Approx(3.0).epsilon(1e-12));

  // An empty target: distances are infinite, not NaN.
  Mesh empty;
  r = mesh_distance(a, empty, opt);
  check_no_nan(r);
  CHECK(std::isinf(r.a_to_b.max));
  CHECK(r.b_to_a.samples == 0);
}
