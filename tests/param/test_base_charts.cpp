// Base charts must be injective: a point located in a chart comes back in the face it
// was placed from. Fans whose faces turn more than a full turn around their centre (a
// boundary vertex on a helical ramp, a saddle) are the hard case.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "codec/param/base_charts.h"

using namespace nmsh;

namespace {

// Fan of `k` faces around vertex 0 with ring vertices 1..k (+1 when open), ring vertex j
// at polar angle j * step and height z(j).
template <class Height>
Mesh fan_mesh(int k, bool open, double step, Height z) {
  Mesh m;
  m.positions.push_back({0, 0, 0});
  const int ring = open ? k + 1 : k;
  for (int j = 0; j < ring; ++j) m.positions.push_back({std::cos(j * step), std::sin(j * step), z(j * step)});
  for (int j = 0; j < k; ++j) m.triangles.push_back({0, uint32_t(1 + j), uint32_t(1 + (j + 1) % ring)});
  return m;
}

double angle_sum(const Mesh& m) {
  double s = 0;
  for (const Tri& t : m.triangles) {
    const Vec3 a = m.positions[t[1]] - m.positions[t[0]], b = m.positions[t[2]] - m.positions[t[0]];
    s += std::atan2(norm(cross(a, b)), dot(a, b));
  }
  return s;
}

bool strictly_inside(const std::array<Vec2, 3>& c, const Vec2& q) {
  const auto b = planar_barycentrics(c, q);
  return b[0] > 1e-9 && b[1] > 1e-9 && b[2] > 1e-9;
}

// Every face of the chart keeps its orientation, interior points of one face lie in no
// other face, and each point placed in the chart is located back in its own face.
void check_injective(const Chart& chart) {
  for (size_t i = 0; i < chart.faces.size(); ++i)
    CHECK(orient2(chart.uv[i][0], chart.uv[i][1], chart.uv[i][2]) > 0);
  for (size_t i = 0; i < chart.faces.size(); ++i) {
    for (double u : {0.1, 0.33, 0.6})
      for (double v : {0.1, 0.33}) {
        if (u + v >= 0.95) continue;
        const std::array<double, 3> b{1 - u - v, u, v};
        const Vec2 q = planar_combine(chart.uv[i], b);
        for (size_t j = 0; j < chart.faces.size(); ++j)
          if (j != i) CHECK_MESSAGE(!strictly_inside(chart.uv[j], q), "faces ", i, " and ", j, " overlap");
        ParamPoint p;
        REQUIRE(chart_locate(chart, q, &p));
        CHECK(p.face == chart.faces[i]);
      }
  }
}

}  // namespace

TEST_CASE("a boundary fan turning more than a full turn gets an injective chart") {
  // Helical ramp: 6 faces of about 70 degrees each, so the last face would lie on the first.
  const Mesh m = fan_mesh(6, true, 72 * std::numbers::pi / 180, [](double a) { return 0.1 * a; });
  REQUIRE(angle_sum(m) > 2 * std::numbers::pi);
  BaseCharts charts(m);
  const ParamPoint pts[2] = {{0, {0.2, 0.4, 0.4}}, {5, {0.2, 0.4, 0.4}}};
  Chart chart;
  REQUIRE(charts.fan_chart(0, pts, 2, &chart));
  CHECK(chart.faces.size() == 6);
  check_injective(chart);
  // Both points are located back where they came from.
  for (const ParamPoint& p : pts) {
    Vec2 q;
    REQUIRE(chart_position(charts, chart, p, &q));
    ParamPoint back;
    REQUIRE(chart_locate(chart, q, &back));
    CHECK(back.face == p.face);
    for (int c = 0; c < 3; ++c) CHECK(back.b[c] == doctest::Approx(p.b[c]).epsilon(1e-9));
  }
}

TEST_CASE("a saddle fan whose points span more than a full turn gets an injective chart") {
  // 10 faces around an interior saddle vertex (three up, three down), 450+ degrees.
  const Mesh m = fan_mesh(10, false, 36 * std::numbers::pi / 180, [](double a) { return 0.9 * std::sin(3 * a); });
  REQUIRE(angle_sum(m) > 2.2 * std::numbers::pi);
  BaseCharts charts(m);
  ParamPoint pts[5];
  for (int i = 0; i < 5; ++i) pts[i] = {uint32_t(2 * i), {0.34, 0.33, 0.33}};
  Chart chart;
  REQUIRE(charts.fan_chart(0, pts, 5, &chart));
  CHECK(chart.faces.size() >= 9);
  check_injective(chart);
}

TEST_CASE("a fan within a full turn stays an isometric unfolding") {
  // A mildly curved closed fan (angle sum below 360 degrees): every face keeps its shape.
  const Mesh m = fan_mesh(7, false, 2 * std::numbers::pi / 7, [](double a) { return 0.3 + 0.05 * std::cos(2 * a); });
  REQUIRE(angle_sum(m) < 2 * std::numbers::pi);
  BaseCharts charts(m);
  const ParamPoint pts[3] = {{0, {0.3, 0.3, 0.4}}, {2, {0.3, 0.3, 0.4}}, {4, {0.3, 0.3, 0.4}}};
  Chart chart;
  REQUIRE(charts.fan_chart(0, pts, 3, &chart));
  check_injective(chart);
  for (size_t i = 0; i < chart.faces.size(); ++i) {
    const Tri& t = m.triangles[chart.faces[i]];
    for (int e = 0; e < 3; ++e) {
      const Vec2 d{chart.uv[i][(e + 1) % 3].x - chart.uv[i][e].x, chart.uv[i][(e + 1) % 3].y - chart.uv[i][e].y};
      CHECK(std::hypot(d.x, d.y) == doctest::Approx(norm(m.positions[t[(e + 1) % 3]] - m.positions[t[e]])));
    }
  }
}

TEST_CASE("a hinge chart whose faces turn more than a full turn at a corner is not used") {
  // Three faces around a boundary vertex on a helical ramp, 115 + 155 + 115 degrees: the
  // middle face's hinge chart would lay its two neighbours over each other.
  Mesh m;
  m.positions.push_back({0, 0, 0});
  const double deg = std::numbers::pi / 180;
  for (double a : {0.0, 115 * deg, 270 * deg, 385 * deg}) m.positions.push_back({std::cos(a), std::sin(a), 0.05 * a});
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  REQUIRE(angle_sum(m) > 2 * std::numbers::pi);
  BaseCharts charts(m);
  const ParamPoint pts[2] = {{0, {0.2, 0.4, 0.4}}, {2, {0.2, 0.4, 0.4}}};
  CHECK(charts.covering_center(pts, 2, false) == BaseCharts::kNone);
  Chart chart;
  REQUIRE(charts.chart_covering(pts, 2, &chart, false));
  check_injective(chart);
}

TEST_CASE("two points across an edge at a sharp vertex: the chart holds them across that edge") {
  // A tall, thin tetrahedron: its apex is a cone of small total angle (a horn's tip). Face 0
  // touches both faces at the apex, so its hinge chart holds two points near their common
  // edge too, laid out on either side of face 0: the straight segment there runs the long
  // way round the apex, and a midpoint on it lands on the far side of the horn.
  Mesh m;
  m.positions = {{0, 0, 4}, {1, 0, 0}, {-0.5, 0.866, 0}, {-0.5, -0.866, 0}};
  m.triangles = {{0, 2, 3}, {0, 1, 2}, {0, 3, 1}, {1, 3, 2}};  // face 0 = (apex, 2, 3)
  BaseCharts charts(m);
  // Near the edge (0, 1) that faces 1 and 2 share, halfway up.
  const ParamPoint pts[2] = {{1, {0.5, 0.45, 0.05}}, {2, {0.5, 0.05, 0.45}}};
  Chart chart;
  REQUIRE(charts.chart_covering(pts, 2, &chart, true));
  Vec2 q[2];
  REQUIRE(chart_position(charts, chart, pts[0], &q[0]));
  REQUIRE(chart_position(charts, chart, pts[1], &q[1]));
  // Their distance on the surface: across the shared edge, in the hinge chart of face 1.
  Chart across = charts.hinge_chart(1);
  Vec2 r[2];
  REQUIRE(chart_position(charts, across, pts[0], &r[0]));
  REQUIRE(chart_position(charts, across, pts[1], &r[1]));
  const double shortest = std::hypot(r[0].x - r[1].x, r[0].y - r[1].y);
  CHECK(std::hypot(q[0].x - q[1].x, q[0].y - q[1].y) == doctest::Approx(shortest).epsilon(1e-9));
  // The midpoint is in one of the two faces, not in face 0 on the far side.
  ParamPoint mid;
  REQUIRE(chart_locate(chart, Vec2{(q[0].x + q[1].x) / 2, (q[0].y + q[1].y) / 2}, &mid));
  CHECK(mid.face != 0);
  // The long way round exists: face 0's chart holds both points, farther apart.
  Chart round = charts.hinge_chart(0);
  Vec2 s[2];
  REQUIRE(chart_position(charts, round, pts[0], &s[0]));
  REQUIRE(chart_position(charts, round, pts[1], &s[1]));
  CHECK(std::hypot(s[0].x - s[1].x, s[0].y - s[1].y) > 2 * shortest);
}

TEST_CASE("points in the hinge chart of the first one's face: the shortcut is covering_center's chart and to_hinge's positions") {
  // triangle_chart_image and the smoothing skip the chart search for such points
  // (first_hinge_holds); the search must give the same chart and the same positions. The
  // helical ramp's middle face has a hinge chart that is never used: no shortcut from it.
  Mesh ramp;
  ramp.positions.push_back({0, 0, 0});
  const double deg = std::numbers::pi / 180;
  for (double a : {0.0, 115 * deg, 270 * deg, 385 * deg}) ramp.positions.push_back({std::cos(a), std::sin(a), 0.05 * a});
  ramp.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  Mesh tet;
  tet.positions = {{0, 0, 4}, {1, 0, 0}, {-0.5, 0.866, 0}, {-0.5, -0.866, 0}};
  tet.triangles = {{0, 2, 3}, {0, 1, 2}, {0, 3, 1}, {1, 3, 2}};
  // A strip of four faces: face 0's hinge holds faces 0 and 1, not 2 or 3.
  Mesh strip;
  for (int i = 0; i < 6; ++i) strip.positions.push_back({0.5 * i, double(i % 2), 0.1 * i * i});
  strip.triangles = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {4, 3, 5}};
  int shortcuts = 0, across = 0, searches = 0;
  for (const Mesh* m : {&ramp, &tet, &strip}) {
    BaseCharts charts(*m);
    // Inside, and on an edge (one zero); the last triple is at a corner (two zeros).
    const std::array<double, 3> bs[] = {{0.2, 0.3, 0.5}, {0.6, 0.3, 0.1}, {0.0, 0.4, 0.6},
                                        {0.5, 0.0, 0.5}, {0.7, 0.3, 0.0}, {1.0, 0.0, 0.0}};
    const uint32_t nf = uint32_t(charts.num_faces());
    for (uint32_t f = 0; f < nf; ++f)
      for (uint32_t g = 0; g < nf; ++g)
        for (int a = 0; a < 6; ++a)
          for (int b = 0; b < 6; ++b) {
            const ParamPoint pts[3] = {{f, bs[a]}, {g, bs[b]}, {f, bs[(a + b) % 5]}};
            Vec2 q[3];
            const bool shortcut = charts.first_hinge_holds(pts, 3, q);
            if (a == 5 || b == 5 || !charts.hinge_injective(f)) CHECK(!shortcut);
            if (!shortcut) {
              ++searches;
              continue;
            }
            ++shortcuts;
            across += g != f;
            uint32_t hint;
            bool clean = false;
            REQUIRE(charts.covering_center(pts, 3, false, &hint, &clean) == f);
            CHECK(clean);
            for (int i = 0; i < 3; ++i) {
              Vec2 r;
              bool amb = false;
              REQUIRE(charts.to_hinge(f, pts[i], &r, hint, &amb));
              CHECK(!amb);
              CHECK((q[i].x == r.x && q[i].y == r.y));
            }
            uint32_t center;
            std::array<Vec2, 3> x;
            REQUIRE(triangle_chart_image(charts, pts, &center, &x));
            CHECK(center == f);
            for (int i = 0; i < 3; ++i) CHECK((x[i].x == q[i].x && x[i].y == q[i].y));
          }
  }
  CHECK(shortcuts > 0);
  CHECK(across > 0);
  CHECK(searches > 0);
}
