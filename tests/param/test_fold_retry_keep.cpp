// The fold retry's kept vertices (maps_parameterization.h keep_around): the corners of the
// folded triangles and rings around them, and nothing around the vertices earlier retries
// kept. Growing those too made the kept set double with every retry on real CAD parts, until
// the base was nearly the whole input.
#include <doctest/doctest.h>

#include <cstdint>
#include <vector>

#include "codec/mesh/generators.h"
#include "codec/param/maps_parameterization.h"

using namespace nmsh;

namespace {

size_t count(const std::vector<uint8_t>& keep) {
  size_t n = 0;
  for (uint8_t k : keep) n += k;
  return n;
}

// The triangle of `m` nearest the point (x, y) of the unit square (by its centroid).
uint32_t triangle_at(const Mesh& m, double x, double y) {
  uint32_t best = 0;
  double bd = 1e300;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 c = (m.positions[m.triangles[t][0]] + m.positions[m.triangles[t][1]] + m.positions[m.triangles[t][2]]) / 3.0;
    const double d = (c.x - x) * (c.x - x) + (c.y - y) * (c.y - y);
    if (d < bd) bd = d, best = t;
  }
  return best;
}

}  // namespace

TEST_CASE("a retry keeps rings around its own folds, not around earlier retries' vertices") {
  const Mesh m = grid(40, 40);
  std::vector<uint8_t> keep(m.positions.size(), 0);
  // First retry: a fold near one corner of the square.
  const size_t first = keep_around(m, {triangle_at(m, 0.2, 0.2)}, 1, keep);
  CHECK(first > 3);
  CHECK(first < 20);  // a triangle's corners and one ring: about a dozen vertices
  const std::vector<uint8_t> after_first = keep;
  // Second retry: a fold far from it. The first region must stay as it was.
  const size_t second = keep_around(m, {triangle_at(m, 0.8, 0.8)}, 1, keep);
  CHECK(second - first < 20);
  size_t grown_near_first = 0;
  for (size_t v = 0; v < m.positions.size(); ++v)
    if (keep[v] && !after_first[v] && m.positions[v].x < 0.5 && m.positions[v].y < 0.5) ++grown_near_first;
  CHECK(grown_near_first == 0);
}

TEST_CASE("a retry whose folds lie in kept vertices keeps one more ring, and ends with all") {
  const Mesh m = grid(10, 10);
  std::vector<uint8_t> keep(m.positions.size(), 0);
  const uint32_t t = triangle_at(m, 0.5, 0.5);
  const size_t a = keep_around(m, {t}, 1, keep);
  const size_t b = keep_around(m, {t}, 1, keep);  // the same fold again: its ring is kept
  CHECK(b > a);
  size_t last = b;
  for (int i = 0; i < 40 && last < m.positions.size(); ++i) {
    const size_t now = keep_around(m, {t}, 1, keep);
    REQUIRE(now > last);  // every call adds something until all are kept
    last = now;
  }
  CHECK(count(keep) == m.positions.size());
}
