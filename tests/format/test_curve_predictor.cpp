// Format version 7's curve predictor (LevelParams::curve, spec section 10.2): the chains
// of non-normal edges and the stencil that predicts their odd vertices. On the rim of a
// regular polygon (a curve sampled evenly) the 4-point rule lands far nearer the circle
// than the midpoint; every predicted vertex stays in the plane normal to its edge; chain
// ends take the quadratic, vertices where three non-normal edges meet end chains.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>

#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "format/reconstruct.h"
#include "format/refine.h"

using namespace nmsh;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A flat disc: centre 0 and n rim vertices 1..n on the unit circle, n triangles.
struct Disc {
  LevelTopology topo;
  LevelGeometry geom;
};

Disc disc(uint32_t n) {
  std::vector<Tri> T;
  for (uint32_t i = 0; i < n; ++i) T.push_back({0, 1 + i, 1 + (i + 1) % n});
  Disc d;
  std::string err;
  REQUIRE(build_base_topology(T, n + 1, &d.topo, &err));
  d.geom.positions.push_back({0, 0, 0});
  for (uint32_t i = 0; i < n; ++i)
    d.geom.positions.push_back({std::cos(2 * kPi * i / n), std::sin(2 * kPi * i / n), 0});
  d.geom.normals.assign(n + 1, Vec3{0, 0, 1});
  return d;
}

bool is_rim(const LevelTopology& t, uint32_t e) { return t.edge_faces[e][1] == kNoFace; }

// Zero coefficients; the edges `non_normal` selects are vectors.
QuantizedLevel zero_level(const LevelTopology& t, bool curve, const std::function<bool(uint32_t)>& non_normal) {
  QuantizedLevel q;
  q.params.step = 1.0 / 1024;
  q.params.tangent_step = 1.0 / 1024;
  q.params.curve = curve;
  const uint32_t E = t.edge_count();
  q.non_normal.assign(E, 0);
  q.odd_scalar.assign(E, 0);
  q.odd_vector.assign(E, IVec3{0, 0, 0});
  for (uint32_t e = 0; e < E; ++e) q.non_normal[e] = non_normal(e) ? 1 : 0;
  return q;
}

std::vector<Vec3> apply(const Disc& d, const QuantizedLevel& q) {
  OddPrediction pred;
  predict_odd(d.topo, d.geom.positions, q.params.predictor, &pred);
  LevelGeometry fine;
  apply_level(d.topo, d.geom, pred, q, &fine);
  return fine.positions;
}

}  // namespace

TEST_CASE("curveChainsCountTheNonNormalEdgesAtEachVertex") {
  const Disc d = disc(8);
  const QuantizedLevel q = zero_level(d.topo, true, [&](uint32_t e) { return is_rim(d.topo, e); });
  std::vector<uint8_t> count(d.topo.vertex_count);
  std::vector<uint32_t> other(2 * count.size());
  curve_chains(view_of(d.topo), q.non_normal.data(), count.data(), other.data());
  CHECK(count[0] == 0);  // the centre: spokes only
  for (uint32_t v = 1; v <= 8; ++v) {
    CAPTURE(v);
    REQUIRE(count[v] == 2);
    // Its two rim neighbours, in some order.
    const uint32_t a = 1 + (v - 1 + 1) % 8, b = 1 + (v - 1 + 7) % 8;
    CHECK(((other[2 * v] == a && other[2 * v + 1] == b) || (other[2 * v] == b && other[2 * v + 1] == a)));
  }
  // Every spoke too: the centre counts 3 (three and more) and ends every chain there.
  const QuantizedLevel all = zero_level(d.topo, true, [](uint32_t) { return true; });
  curve_chains(view_of(d.topo), all.non_normal.data(), count.data(), other.data());
  CHECK(count[0] == 3);
  for (uint32_t v = 1; v <= 8; ++v) CHECK(count[v] == 3);
}

TEST_CASE("theFourPointRuleBringsARimOfTwelveNearItsCircle") {
  const Disc d = disc(12);
  const auto rim = [&](uint32_t e) { return is_rim(d.topo, e); };
  const std::vector<Vec3> mid = apply(d, zero_level(d.topo, false, rim));
  const std::vector<Vec3> cur = apply(d, zero_level(d.topo, true, rim));
  const uint32_t V = d.topo.vertex_count;
  double worst_mid = 0, worst_curve = 0;
  for (uint32_t e = 0; e < d.topo.edge_count(); ++e) {
    if (!rim(e)) {
      CHECK(cur[V + e] == mid[V + e]);  // normal vertices: the curve bit changes nothing
      continue;
    }
    worst_mid = std::max(worst_mid, std::fabs(norm(mid[V + e]) - 1));
    worst_curve = std::max(worst_curve, std::fabs(norm(cur[V + e]) - 1));
    // In the plane through the midpoint normal to the edge.
    const Vec3 a = d.geom.positions[d.topo.edge_vertices[e][0]], b = d.geom.positions[d.topo.edge_vertices[e][1]];
    CHECK(std::fabs(dot(cur[V + e] - (a + b) * 0.5, b - a)) < 1e-12);
  }
  // Midpoint: 1 - cos(15 deg) = 0.034; the 4-point rule: 1 - (9 cos 15 - cos 45) / 8 = 0.0017.
  CHECK(worst_mid == doctest::Approx(1 - std::cos(kPi / 12)).epsilon(1e-9));
  CHECK(worst_curve == doctest::Approx(1 - (9 * std::cos(kPi / 12) - std::cos(kPi / 4)) / 8).epsilon(1e-9));
}

TEST_CASE("chainEndsTakeTheQuadraticAndAVertexOfThreeEndsAChain") {
  const Disc d = disc(10);
  const uint32_t V = d.topo.vertex_count;
  // Three consecutive rim edges: (1,2), (2,3), (3,4).
  auto edge_of = [&](uint32_t a, uint32_t b) {
    for (uint32_t e = 0; e < d.topo.edge_count(); ++e) {
      const auto& ev = d.topo.edge_vertices[e];
      if ((ev[0] == a && ev[1] == b) || (ev[0] == b && ev[1] == a)) return e;
    }
    FAIL("no edge");
    return 0u;
  };
  const uint32_t e12 = edge_of(1, 2), e23 = edge_of(2, 3), e34 = edge_of(3, 4);
  const auto three = [&](uint32_t e) { return e == e12 || e == e23 || e == e34; };
  const std::vector<Vec3> cur = apply(d, zero_level(d.topo, true, three));
  const std::vector<Vec3>& P = d.geom.positions;
  auto in_plane = [](const Vec3& k, const Vec3& a, const Vec3& b) {
    const Vec3 t = (b - a) / norm(b - a);
    return k - t * dot(k, t);
  };
  // The middle edge: both ends go on.
  const Vec3 m23 = (P[2] + P[3]) * 0.5 + in_plane(((P[2] + P[3]) - (P[1] + P[4])) * 0.0625, P[2], P[3]);
  CHECK(norm(cur[V + e23] - m23) < 1e-15);
  // An end edge: the chain goes on through vertex 2 only (vertex 1 has one non-normal edge).
  const Vec3 m12 = (P[1] + P[2]) * 0.5 + in_plane(((P[2] + P[2]) - (P[3] + P[1])) * 0.125, P[1], P[2]);
  CHECK(norm(cur[V + e12] - m12) < 1e-15);
  // A spoke at vertex 3 makes it a vertex of three: (2,3) and (3,4) lose their neighbour
  // through 3, and (3,4), with no neighbour left, is predicted like a normal vertex.
  const uint32_t spoke = edge_of(0, 3);
  const auto with_spoke = [&](uint32_t e) { return three(e) || e == spoke; };
  const std::vector<Vec3> cut = apply(d, zero_level(d.topo, true, with_spoke));
  const std::vector<Vec3> plain = apply(d, zero_level(d.topo, false, with_spoke));
  CHECK(cut[V + e34] == plain[V + e34]);
  const Vec3 m23b = (P[2] + P[3]) * 0.5 + in_plane(((P[2] + P[2]) - (P[1] + P[3])) * 0.125, P[2], P[3]);
  CHECK(norm(cut[V + e23] - m23b) < 1e-15);
}

TEST_CASE("theCurveBitIsVersionSevensAndNeedsFlaggedCoding") {
  NmshInfo info;
  info.version = 7;
  info.level_count = 1;
  info.levels.resize(2);
  info.levels[0].vertices = 4;
  info.levels[0].triangles = 4;
  info.levels[0].edges = 6;
  info.source_vertices = 4;
  info.source_triangles = 4;
  info.levels[1].params.step = 0.5;
  info.levels[1].params.tangent_step = 0.5;
  info.levels[1].params.curve = true;
  std::vector<uint8_t> payload;
  wire::write_header_payload(info, &payload);
  const NmshLimits limits;
  NmshInfo back;
  back.version = 7;
  std::string detail;
  REQUIRE(wire::parse_header_payload(payload.data(), payload.size(), limits, &back, &detail) == NmshError::None);
  CHECK(back.levels[1].params.curve);
  back = {};
  back.version = 6;  // reserved there
  CHECK(wire::parse_header_payload(payload.data(), payload.size(), limits, &back, &detail) == NmshError::MalformedField);
  info.levels[1].params.odd = OddCoding::AllVector;
  payload.clear();
  wire::write_header_payload(info, &payload);
  back = {};
  back.version = 7;
  CHECK(wire::parse_header_payload(payload.data(), payload.size(), limits, &back, &detail) == NmshError::MalformedField);
  CHECK(detail.find("curve") != std::string::npos);
}
