// aligned_grid_step (codec/remesh/grid_alignment.h): on a mesh whose flat faces lie on
// planes 1/8 apart, a step 2 % off that spacing moves to it (the grid then holds every
// vertex); on a smooth, irregular surface no step is clearly better and the step stays.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "codec/mesh/generators.h"
#include "codec/remesh/grid_alignment.h"

using namespace nmsh;

namespace {

// Area-weighted mean of the rounding displacement across each face, in steps^2.
double plane_error(const Mesh& m, const Vec3& origin, double step) {
  double sum = 0, area = 0;
  for (const Tri& t : m.triangles) {
    const Vec3 n = cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
    const double a = norm(n);
    for (uint32_t v : t) {
      const Vec3 d = (m.positions[v] - origin) / step;
      const Vec3 r{std::round(d.x) - d.x, std::round(d.y) - d.y, std::round(d.z) - d.z};
      sum += a * dot(r, n / a) * dot(r, n / a) / 3;
    }
    area += a;
  }
  return sum / area;
}

}  // namespace

TEST_CASE("a box of planes 1/8 apart: a step 2 % off the spacing moves onto it") {
  const Mesh box = cube(1.0, 8);  // vertices at -0.5 + k / 8
  const Vec3 origin{-0.5, -0.5, -0.5};
  const double off = 0.125 * 1.02;
  const double s = aligned_grid_step(box, origin, off);
  CHECK(s <= off);
  CHECK(s >= off * 0.97);
  CHECK(std::fabs(s - 0.125) < 2e-4);
  CHECK(plane_error(box, origin, s) < 0.01 * plane_error(box, origin, off));
}

TEST_CASE("a smooth irregular surface keeps its step") {
  Mesh m = icosphere(4);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (Vec3& p : m.positions) p = p * (1 + 0.1 * std::sin(4 * p.x) * std::cos(3 * p.z)) + Vec3{jitter(rng), jitter(rng), jitter(rng)};
  for (double step : {0.003, 0.0071, 0.02}) {
    CAPTURE(step);
    CHECK(aligned_grid_step(m, Vec3{-1.2, -1.2, -1.2}, step) == step);
  }
}

TEST_CASE("degenerate input: no faces or a zero step give the step back") {
  Mesh empty;
  CHECK(aligned_grid_step(empty, Vec3{0, 0, 0}, 0.5) == 0.5);
  CHECK(aligned_grid_step(cube(1.0, 2), Vec3{0, 0, 0}, 0.0) == 0.0);
}
