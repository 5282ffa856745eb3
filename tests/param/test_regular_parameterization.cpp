// The analytic parameterization of generated spheres: exact inverse pairs and charts.
#include <doctest/doctest.h>

#include <random>

#include "codec/param/regular_parameterization.h"

using namespace nmsh;

TEST_CASE("regular sphere parameterization: evaluate inverts invert") {
  auto param = make_zone_sphere(4);
  const Mesh& R = param->input();
  CHECK(R.positions.size() == 2562);
  CHECK(param->base().positions.size() == 12);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 2000; ++i) {
    SurfacePoint s{static_cast<uint32_t>(rng() % R.triangles.size()), {0, 0, 0}};
    double a = U(rng), b = U(rng);
    if (a + b > 1) { a = 1 - a; b = 1 - b; }
    s.b = {1 - a - b, a, b};
    ParamPoint p;
    REQUIRE(param->invert(s, &p));
    SurfacePoint s2;
    Vec3 pos;
    REQUIRE(param->evaluate(p, &s2, &pos));
    const Tri& f = R.triangles[s.face];
    const Vec3 expect = R.positions[f[0]] * s.b[0] + R.positions[f[1]] * s.b[1] + R.positions[f[2]] * s.b[2];
    CHECK(norm(pos - expect) < 1e-12);
  }
}

TEST_CASE("charts: round trip and neighbours placed consistently") {
  auto param = make_sphere(2);
  const auto& vp = param->vertex_params();
  Chart chart;
  for (uint32_t f = 0; f < param->base().triangles.size(); ++f) {
    ParamPoint p{f, {0.2, 0.3, 0.5}};
    REQUIRE(param->chart_for(&p, 1, &chart));
    Vec2 q;
    REQUIRE(param->to_plane(chart, p, &q));
    ParamPoint back;
    REQUIRE(param->from_plane(chart, q, &back));
    CHECK(back.face == f);
    for (int k = 0; k < 3; ++k) CHECK(back.b[k] == doctest::Approx(p.b[k]).epsilon(1e-12));
  }
  // Every input edge has a common chart for its endpoints, and the distance in the
  // chart is close to the 3D chord on this nearly isometric map.
  const Mesh& R = param->input();
  for (const Tri& t : R.triangles)
    for (int k = 0; k < 3; ++k) {
      const ParamPoint pts[2] = {vp[t[k]], vp[t[(k + 1) % 3]]};
      REQUIRE(param->chart_for(pts, 2, &chart));
      Vec2 a, b;
      REQUIRE(param->to_plane(chart, pts[0], &a));
      REQUIRE(param->to_plane(chart, pts[1], &b));
      const double d2 = std::hypot(a.x - b.x, a.y - b.y);
      const double d3 = norm(R.positions[t[k]] - R.positions[t[(k + 1) % 3]]);
      CHECK(d2 == doctest::Approx(d3).epsilon(0.25));
    }
}
