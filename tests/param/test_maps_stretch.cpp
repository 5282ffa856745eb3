// Stretch and area distortion (param_stretch.h) on known answers, and what the stretch
// relaxation and the base-area guard do to them on a real mesh.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "codec/param/base_charts.h"
#include "codec/param/param_stretch.h"
#include "codec/param/parameterization.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

// A square base of side `side` (faces (0,1,2) and (0,2,3), diagonal from (0,0) to the far
// corner) and an n x n grid over the unit square split along the same diagonal direction,
// each grid vertex (x, y) parameterized at (f(x), f(y)) of the base square.
struct SquareCase {
  Mesh base, input;
  std::vector<ParamPoint> params;
};

SquareCase square_case(int n, double side, const std::function<double(double)>& f) {
  SquareCase c;
  c.base.positions = {{0, 0, 0}, {side, 0, 0}, {side, side, 0}, {0, side, 0}};
  c.base.triangles = {{0, 1, 2}, {0, 2, 3}};
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n, y = double(j) / n;
      c.input.positions.push_back({x, y, 0});
      const double u = f(x), v = f(y);  // in the unit square of the base
      ParamPoint p;
      if (v <= u) {  // face 0: (0,0), (1,0), (1,1)
        p.face = 0;
        p.b = {1 - u, u - v, v};
      } else {  // face 1: (0,0), (1,1), (0,1)
        p.face = 1;
        p.b = {1 - v, u, v - u};
      }
      c.params.push_back(p);
    }
  auto id = [n](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      c.input.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      c.input.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return c;
}

}  // namespace

TEST_CASE("sander singular values of a known linear map") {
  // Parameter triangle scaled by 1/2 in x and 1/4 in y: surface is 2x and 4x longer.
  const std::array<Vec2, 3> q = {Vec2{0, 0}, Vec2{0.5, 0}, Vec2{0, 0.25}};
  double G, g;
  REQUIRE(sander_singular_values({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, q, &G, &g));
  CHECK(G == doctest::Approx(4));
  CHECK(g == doctest::Approx(2));
  // A folded parameter triangle is rejected.
  const std::array<Vec2, 3> folded = {Vec2{0, 0}, Vec2{0, 0.25}, Vec2{0.5, 0}};
  CHECK(!sander_singular_values({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, folded, &G, &g));
}

TEST_CASE("a uniform grid over a square base has no stretch and no area distortion") {
  for (double side : {1.0, 3.0}) {  // face units: the base's own size does not matter
    INFO("side " << side);
    const SquareCase c = square_case(12, side, [](double t) { return t; });
    const BaseCharts charts(c.base);
    const StretchStats s = measure_stretch(c.input, charts, c.params);
    CHECK(s.measured == c.input.triangles.size());
    CHECK(s.skipped == 0);
    CHECK(s.l2 == doctest::Approx(1).epsilon(1e-9));
    CHECK(s.linf_median == doctest::Approx(1).epsilon(1e-9));
    CHECK(s.linf_max == doctest::Approx(1).epsilon(1e-9));
    CHECK(s.area_median == doctest::Approx(1).epsilon(1e-9));
    CHECK(s.area_p99 == doctest::Approx(1).epsilon(1e-9));
    CHECK(s.area_max == doctest::Approx(1).epsilon(1e-9));
    CHECK(s.area_over4_fraction == 0);
  }
}

TEST_CASE("a stretched parameterization measures above 1") {
  // (x, y) -> (x^2, y^2): the corner at the origin gets a tiny share of the base.
  const SquareCase c = square_case(12, 1.0, [](double t) { return t * t; });
  const BaseCharts charts(c.base);
  const StretchStats s = measure_stretch(c.input, charts, c.params);
  CHECK(s.skipped == 0);
  CHECK(s.l2 > 1.2);
  // The map is exactly linear on each grid cell: cell i along an axis is scaled by
  // (2i + 1) / 12. The cell at the origin is shrunk 12x along both axes (Gamma = 12,
  // rho = 144); the last one grows 23/12x (1/rho = (23/12)^2 < 144).
  CHECK(s.linf_max == doctest::Approx(12).epsilon(1e-9));
  CHECK(s.area_max == doctest::Approx(144).epsilon(1e-9));
  // rho = 144 / ((2i + 1)(2j + 1)) on cell (i, j): above 4 on 35 of the 144 cells.
  CHECK(s.area_over4_fraction == doctest::Approx(35.0 / 144).epsilon(1e-9));
}

TEST_CASE("stretch relaxation lowers the L2 stretch; the area guard evens the base faces") {
  Mesh m;
  std::string err;
  const std::string path = std::string(NMSH_CORPUS_DIR) + "/spot.obj";
  if (!read_mesh(path, m, err)) {
    MESSAGE("skipping: " << err);
    return;
  }
  auto run = [&](int rounds, double ratio) {
    ParamOptions opt;
    opt.stretch_rounds = rounds;
    opt.max_base_area_ratio = ratio;
    auto p = build_maps_parameterization(m, opt, err);
    INFO(err);
    REQUIRE(p);
    return p;
  };
  auto max_over_mean_area = [](const Mesh& base) {
    double sum = 0, mx = 0;
    for (const Tri& t : base.triangles) {
      const double a = 0.5 * norm(cross(base.positions[t[1]] - base.positions[t[0]],
                                        base.positions[t[2]] - base.positions[t[0]]));
      sum += a, mx = std::max(mx, a);
    }
    return mx * double(base.triangles.size()) / sum;
  };
  const auto plain = run(0, 0), relaxed = run(4, 0), guarded = run(4, 3);
  for (const auto* p : {plain.get(), relaxed.get(), guarded.get()}) {
    CHECK(p->stats().folds == 0);
    CHECK(p->stats().unmapped_vertices == 0);
    CHECK(p->stats().stretch_l2 >= 0.999);  // Sander's L2 in face units is >= 1
  }
  // Same base (the relaxation runs after the simplification), lower stretch energy.
  CHECK(relaxed->base().positions.size() == plain->base().positions.size());
  CHECK(relaxed->stats().stretch_l2 < plain->stats().stretch_l2);
  MESSAGE("spot L2 stretch " << plain->stats().stretch_l2 << " -> " << relaxed->stats().stretch_l2 << " (relaxed) -> "
                             << guarded->stats().stretch_l2 << " (area guard); area > 4 on "
                             << 100 * plain->stats().area_over4 << "% -> " << 100 * guarded->stats().area_over4
                             << "%; largest base face / mean " << max_over_mean_area(plain->base()) << " -> "
                             << max_over_mean_area(guarded->base()));
  // The guard keeps every base face within 3x the mean at its creation (the mean only
  // grows as the base gets coarser, up to the flattening of the surface).
  CHECK(max_over_mean_area(guarded->base()) <= 3.3);
  CHECK(max_over_mean_area(plain->base()) > max_over_mean_area(guarded->base()));
  CHECK(guarded->stats().area_over4 < plain->stats().area_over4);
  CHECK(guarded->stats().stretch_l2 < plain->stats().stretch_l2);
}
