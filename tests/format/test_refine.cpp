// Canonical connectivity of the pyramid: derived from base triangles alone, manifold,
// oriented, and numbered exactly as spec/nmsh-format.md says.
#include <doctest/doctest.h>

#include <map>
#include <set>

#include "format/reconstruct.h"
#include "format/refine.h"

using namespace nmsh;

namespace {
std::vector<Tri> octahedron() {
  return {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
}
// Independent check of a level: every triangle's edges are where face_edges says, each
// edge lists exactly the triangles that use it, orientation is consistent.
void check_consistent(const LevelTopology& L) {
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> uses;
  for (uint32_t t = 0; t < L.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = L.triangles[t][k], b = L.triangles[t][(k + 1) % 3];
      REQUIRE(a < L.vertex_count);
      const uint32_t e = L.face_edges[t][k];
      REQUIRE(e < L.edge_count());
      const auto ev = L.edge_vertices[e];
      CHECK(((ev[0] == a && ev[1] == b) || (ev[0] == b && ev[1] == a)));
      uses[{std::min(a, b), std::max(a, b)}].push_back(t);
      const auto ef = L.edge_faces[e];
      CHECK((ef[0] == t || ef[1] == t));
    }
  CHECK(uses.size() == L.edge_count());
  for (auto& [key, faces] : uses) CHECK(faces.size() <= 2);
  std::set<std::pair<uint32_t, uint32_t>> directed;
  for (const Tri& t : L.triangles)
    for (int k = 0; k < 3; ++k) CHECK(directed.insert({t[k], t[(k + 1) % 3]}).second);
}
}  // namespace

TEST_CASE("base topology numbers edges by first use") {
  LevelTopology L;
  std::string err;
  REQUIRE(build_base_topology(octahedron(), 6, &L, &err));
  CHECK(L.edge_count() == 12);
  CHECK(L.edge_vertices[0] == std::array<uint32_t, 2>{0, 2});
  CHECK(L.edge_vertices[1] == std::array<uint32_t, 2>{2, 4});
  CHECK(L.edge_vertices[2] == std::array<uint32_t, 2>{4, 0});
  CHECK(L.edge_vertices[3] == std::array<uint32_t, 2>{2, 1});  // face 1 edge 2-1; edge 1-... next
  CHECK(L.edge_faces[0] == std::array<uint32_t, 2>{0, 4});
  check_consistent(L);
}

TEST_CASE("refinement keeps the surface closed and oriented with V-E+F = 2") {
  LevelTopology L;
  std::string err;
  REQUIRE(build_base_topology(octahedron(), 6, &L, &err));
  for (int level = 1; level <= 4; ++level) {
    LevelTopology F;
    refine_topology(L, &F);
    CHECK(F.vertex_count == L.vertex_count + L.edge_count());
    CHECK(F.triangles.size() == 4 * L.triangles.size());
    check_consistent(F);
    for (auto ef : F.edge_faces) CHECK(ef[1] != kNoFace);  // closed: every edge has two faces
    CHECK(int64_t(F.vertex_count) - int64_t(F.edge_count()) + int64_t(F.triangles.size()) == 2);
    const LevelCounts c = level_counts(6, 12, 8, level);
    CHECK(c.vertices == F.vertex_count);
    CHECK(c.edges == F.edge_count());
    CHECK(c.triangles == F.triangles.size());
    L = std::move(F);
  }
}

TEST_CASE("refinement of an open mesh keeps its boundary") {
  // Two triangles forming a square: 4 boundary edges, one interior.
  LevelTopology L, F;
  std::string err;
  REQUIRE(build_base_topology({{0, 1, 2}, {0, 2, 3}}, 4, &L, &err));
  refine_topology(L, &F);
  check_consistent(F);
  int boundary = 0;
  for (auto ef : F.edge_faces) boundary += ef[1] == kNoFace;
  CHECK(boundary == 8);
  // Odd vertex of coarse edge e is V + e, and it is the midpoint vertex of both halves.
  for (uint32_t e = 0; e < L.edge_count(); ++e) {
    CHECK(F.edge_vertices[2 * e][1] == L.vertex_count + e);
    CHECK(F.edge_vertices[2 * e + 1][0] == L.vertex_count + e);
  }
}

TEST_CASE("base topology rejects malformed triangles") {
  LevelTopology L;
  std::string err;
  CHECK_FALSE(build_base_topology({{0, 1, 7}}, 3, &L, &err));
  CHECK(err.find("out of range") != std::string::npos);
  CHECK_FALSE(build_base_topology({{0, 1, 1}}, 3, &L, &err));
  CHECK(err.find("repeats") != std::string::npos);
  CHECK_FALSE(build_base_topology({{0, 1, 2}, {0, 1, 3}}, 4, &L, &err));
  CHECK(err.find("same direction") != std::string::npos);
  CHECK_FALSE(build_base_topology({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}, 5, &L, &err));
  CHECK(err.find("more than two") != std::string::npos);
}

TEST_CASE("level counts saturate instead of overflowing") {
  const LevelCounts c = level_counts(1u << 30, 3u << 30, 2u << 30, 40);
  CHECK(c.vertices == UINT64_MAX);
}

TEST_CASE("butterfly prediction: midpoint + n * (n . ((c+d)/8 - (w0+w1+w2+w3)/16)) by a geometric search") {
  // An irregular closed mesh: a octahedron with one vertex pulled out, refined once.
  std::vector<Vec3> P = {{1, 0, 0}, {-1, 0, 0}, {0, 1.3, 0}, {0, -1, 0.2}, {0, 0, 1}, {0.1, 0, -0.8}};
  const std::vector<Tri> T = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  LevelTopology topo;
  std::string err;
  REQUIRE(build_base_topology(T, 6, &topo, &err));
  OddPrediction mid, bf;
  predict_odd(topo, P, OddPredictor::Midpoint, &mid);
  predict_odd(topo, P, OddPredictor::Butterfly, &bf);
  // Triangles holding both a and b, and the third corner of the triangle across (x, y)
  // from the one holding z, found by scanning the triangle list.
  auto third = [&](uint32_t x, uint32_t y, uint32_t not_z) -> uint32_t {
    for (const Tri& t : T) {
      int hx = -1, hy = -1;
      for (int k = 0; k < 3; ++k) {
        if (t[k] == x) hx = k;
        if (t[k] == y) hy = k;
      }
      if (hx < 0 || hy < 0) continue;
      const uint32_t z = t[3 - hx - hy];
      if (z != not_z) return z;
    }
    return 0xFFFFFFFFu;
  };
  for (uint32_t e = 0; e < topo.edge_count(); ++e) {
    CAPTURE(e);
    CHECK(mid.offset[e] == 0.0);
    const uint32_t a = topo.edge_vertices[e][0], b = topo.edge_vertices[e][1];
    uint32_t cd[2], n = 0;
    for (const Tri& t : T) {
      int ha = -1, hb = -1;
      for (int k = 0; k < 3; ++k) {
        if (t[k] == a) ha = k;
        if (t[k] == b) hb = k;
      }
      if (ha >= 0 && hb >= 0) cd[n++] = t[3 - ha - hb];
    }
    REQUIRE(n == 2);
    const uint32_t w[4] = {third(a, cd[0], b), third(b, cd[0], a), third(a, cd[1], b), third(b, cd[1], a)};
    Vec3 c = (P[cd[0]] + P[cd[1]]) * 0.125;
    for (uint32_t v : w) c -= P[v] * 0.0625;
    CHECK(bf.offset[e] == doctest::Approx(dot(c, bf.normal[e])).epsilon(1e-12));
    CHECK(bf.offset[e] != 0.0);
    CHECK(norm(bf.point[e] - mid.point[e]) == 0.0);
  }
}
