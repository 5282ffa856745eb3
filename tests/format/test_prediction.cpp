// The decoder's fast prediction path against the full one and a brute-force stencil: the
// decoder predicts only normals and offsets (predict_odd with frames = false) and
// apply_level forms midpoints and tangents itself; the encoder uses the stored frames.
// Both must give the same bits, including the tangent's even_tangent fallback, and the
// butterfly's wing lookup (per-edge opposite corners) must match a search of the triangle
// list on a mesh with boundary.
#include <doctest/doctest.h>

#include <cstring>

#include "format/reconstruct.h"
#include "format/refine.h"

using namespace nmsh;

namespace {
// A 4 x 4 vertex grid (open, 18 triangles) refined once, with bumped heights: boundary
// edges, edges with a missing wing, and interior edges.
struct Grid {
  LevelTopology topo;
  std::vector<Vec3> P;
};

Grid bumped_grid() {
  std::vector<Tri> T;
  for (uint32_t y = 0; y < 3; ++y)
    for (uint32_t x = 0; x < 3; ++x) {
      const uint32_t v = 4 * y + x;
      T.push_back({v, v + 1, v + 5});
      T.push_back({v, v + 5, v + 4});
    }
  LevelTopology base;
  std::string err;
  REQUIRE(build_base_topology(T, 16, &base, &err));
  Grid g;
  refine_topology(base, &g.topo);
  uint32_t s = 12345;
  auto noise = [&] { return (s = s * 1103515245u + 12345u) / 4294967296.0 - 0.5; };
  g.P.resize(g.topo.vertex_count);
  for (uint32_t i = 0; i < 16; ++i) g.P[i] = {double(i % 4), double(i / 4), 0.3 * noise()};
  for (uint32_t e = 0; e < base.edge_count(); ++e) {
    const Vec3 m = (g.P[base.edge_vertices[e][0]] + g.P[base.edge_vertices[e][1]]) * 0.5;
    g.P[16 + e] = m + Vec3{0.05 * noise(), 0.05 * noise(), 0.2 * noise()};
  }
  return g;
}

// A level's coefficients: every third odd vertex a vector, the rest scalars, even vectors.
QuantizedLevel mixed_coefficients(const LevelTopology& topo) {
  QuantizedLevel q;
  q.params.step = 0.01;
  q.params.tangent_step = 0.02;
  q.params.even = EvenUpdate::Vector;
  q.params.predictor = OddPredictor::Butterfly;
  const uint32_t E = topo.edge_count(), V = topo.vertex_count;
  q.non_normal.assign(E, 0);
  q.odd_scalar.assign(E, 0);
  q.odd_vector.assign(E, IVec3{0, 0, 0});
  for (uint32_t e = 0; e < E; ++e) {
    if (e % 3 == 0) {
      q.non_normal[e] = 1;
      q.odd_vector[e] = {int32_t(e % 7) - 3, int32_t(e % 5) - 2, int32_t(e % 11) - 5};
    } else {
      q.odd_scalar[e] = int32_t(e % 9) - 4;
    }
  }
  q.even_vector.resize(V);
  for (uint32_t i = 0; i < V; ++i) q.even_vector[i] = {int32_t(i % 3) - 1, int32_t(i % 4) - 2, 1};
  return q;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

LevelGeometry with_normals(const std::vector<Vec3>& P) {
  LevelGeometry g;
  g.positions = P;
  for (size_t i = 0; i < P.size(); ++i) g.normals.push_back(normalized_or(Vec3{0.1 * double(i % 5), 0.2, 1}, {0, 0, 1}));
  return g;
}
}  // namespace

TEST_CASE("apply_level gives the same bits from the decoder's lazy frames as from stored ones") {
  const Grid g = bumped_grid();
  const QuantizedLevel q = mixed_coefficients(g.topo);
  const LevelGeometry coarse = with_normals(g.P);
  OddPrediction full, lazy;
  predict_odd(g.topo, g.P, OddPredictor::Butterfly, &full);
  predict_odd(g.topo, g.P, OddPredictor::Butterfly, &lazy, /*frames=*/false);
  CHECK(full.frames);
  CHECK_FALSE(lazy.frames);
  CHECK(lazy.point.empty());
  CHECK(same_bits(full.normal, lazy.normal));
  REQUIRE(full.offset.size() == lazy.offset.size());
  CHECK(std::memcmp(full.offset.data(), lazy.offset.data(), full.offset.size() * sizeof(double)) == 0);
  LevelGeometry a, b, c;
  apply_level(g.topo, coarse, full, q, &a);
  apply_level(g.topo, coarse, lazy, q, &b);
  apply_level(g.topo, coarse, lazy, q, &c, /*fine_normals=*/false);
  CHECK(same_bits(a.positions, b.positions));
  CHECK(same_bits(a.normals, b.normals));
  CHECK(same_bits(a.positions, c.positions));
  CHECK(c.normals.empty());
  // The stored frames are what the lazy path recomputes: midpoint and unit tangent
  // orthogonal to the normal.
  for (uint32_t e = 0; e < g.topo.edge_count(); ++e) {
    const Vec3 m = (g.P[g.topo.edge_vertices[e][0]] + g.P[g.topo.edge_vertices[e][1]]) * 0.5;
    CHECK(full.point[e] == m);
    CHECK(std::fabs(dot(full.tangent[e], full.normal[e])) < 1e-12);
  }
}

TEST_CASE("an edge along its own normal takes even_tangent(n) as its tangent on both paths") {
  // Two degenerate triangles on the z axis: zero face normals, so the edge normal falls
  // back to +z, which is also the edge's direction.
  const std::vector<Vec3> P = {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {0, 0, -1}};
  LevelTopology topo;
  std::string err;
  REQUIRE(build_base_topology({{0, 1, 2}, {1, 0, 3}}, 4, &topo, &err));
  OddPrediction full, lazy;
  predict_odd(topo, P, OddPredictor::Midpoint, &full);
  predict_odd(topo, P, OddPredictor::Midpoint, &lazy, false);
  uint32_t along = kNoFace;
  for (uint32_t e = 0; e < topo.edge_count(); ++e)
    if (topo.edge_faces[e][1] != kNoFace) along = e;
  REQUIRE(along != kNoFace);
  CHECK(full.normal[along] == Vec3{0, 0, 1});
  CHECK(full.tangent[along] == even_tangent(Vec3{0, 0, 1}));
  QuantizedLevel q;
  q.params.step = q.params.tangent_step = 0.5;
  q.non_normal.assign(topo.edge_count(), 1);
  q.odd_scalar.assign(topo.edge_count(), 0);
  q.odd_vector.assign(topo.edge_count(), IVec3{1, 2, 3});
  const LevelGeometry coarse = with_normals(P);
  LevelGeometry a, b;
  apply_level(topo, coarse, full, q, &a);
  apply_level(topo, coarse, lazy, q, &b);
  CHECK(same_bits(a.positions, b.positions));
}

TEST_CASE("butterfly offsets: the stencil where both triangles and all four wings exist, else 0") {
  const Grid g = bumped_grid();
  const std::vector<Tri>& T = g.topo.triangles;
  OddPrediction bf;
  predict_odd(g.topo, g.P, OddPredictor::Butterfly, &bf, false);
  // The corners opposite edge (x, y), found by scanning the triangle list.
  auto opposite = [&](uint32_t x, uint32_t y) {
    std::vector<uint32_t> out;
    for (const Tri& t : T) {
      int hx = -1, hy = -1;
      for (int k = 0; k < 3; ++k) {
        if (t[k] == x) hx = k;
        if (t[k] == y) hy = k;
      }
      if (hx >= 0 && hy >= 0) out.push_back(t[3 - hx - hy]);
    }
    return out;
  };
  int full_stencils = 0, zeros = 0;
  for (uint32_t e = 0; e < g.topo.edge_count(); ++e) {
    CAPTURE(e);
    const uint32_t a = g.topo.edge_vertices[e][0], b = g.topo.edge_vertices[e][1];
    const std::vector<uint32_t> cd = opposite(a, b);
    bool complete = cd.size() == 2;
    uint32_t w[4] = {0, 0, 0, 0};
    if (complete) {
      // Wings in the format's order: per triangle of e (first, then second), its other
      // edges in corner order; each the corner across that edge.
      for (int s = 0; s < 2; ++s) {
        const Tri& t = T[g.topo.edge_faces[e][s]];
        int j = 0;
        for (int k = 0; k < 3; ++k) {
          const uint32_t x = t[k], y = t[(k + 1) % 3];
          if ((x == a && y == b) || (x == b && y == a)) continue;
          const std::vector<uint32_t> across = opposite(x, y);
          if (across.size() < 2) {
            complete = false;
            break;
          }
          const uint32_t own = t[(k + 2) % 3];
          w[2 * s + j++] = across[0] == own ? across[1] : across[0];
        }
        if (!complete) break;
      }
    }
    if (!complete) {
      CHECK(bf.offset[e] == 0.0);
      ++zeros;
      continue;
    }
    const Vec3 c = (g.P[cd[0]] + g.P[cd[1]]) * 0.125 - (g.P[w[0]] + g.P[w[1]] + g.P[w[2]] + g.P[w[3]]) * 0.0625;
    CHECK(bf.offset[e] == doctest::Approx(dot(c, bf.normal[e])).epsilon(1e-12));
    ++full_stencils;
  }
  CHECK(full_stencils > 50);
  CHECK(zeros > 20);
}
