// The variational fit's bound (codec/remesh/fit_bound.h): each move along a normal line is
// clamped to how far the input stands off the interpolating level around the vertex
// (checked against a brute-force reach on a plate with a boss), and on a remeshed sphere
// with spikes no vertex of the VNM level lies farther from the input than the input's
// farthest vertex from the interpolating level, plus the quantization; a vertex started on
// a line that misses its interpolating point leaves that line when it stays off the input.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "codec/geometry/bvh.h"
#include "codec/mesh/generators.h"
#include "codec/param/parameterization.h"
#include "codec/remesh/fit_bound.h"
#include "codec/remesh/remesher.h"

using namespace nmsh;

TEST_CASE("each fit move is clamped to the input's reach around its vertex") {
  // The interpolating level: a flat 5 x 5 vertex plate z = 0 (lines along +z, at 0). The
  // input: a finer plate with one boss 0.3 high at (0.5, 0.5).
  const Mesh level = grid(4, 4);
  LevelTopology topo;
  std::string err;
  REQUIRE(build_base_topology(level.triangles, uint32_t(level.positions.size()), &topo, &err));
  Mesh input = grid(16, 16);
  for (Vec3& p : input.positions)
    if (std::fabs(p.x - 0.5) < 0.01 && std::fabs(p.y - 0.5) < 0.01) p.z = 0.3;
  const size_t V = level.positions.size();
  const std::vector<Vec3> dir(V, Vec3{0, 0, 1});
  const std::vector<double> c0(V, 0.0);
  // Brute force: per level vertex, the largest distance of the input vertices whose
  // closest level triangle (first of the equally close) has it as a corner.
  std::vector<double> reach(V, 0.0);
  for (const Vec3& y : input.positions) {
    double best = 1e300;
    size_t face = 0;
    for (size_t t = 0; t < level.triangles.size(); ++t) {
      const Tri& f = level.triangles[t];
      const double d2 =
          closest_point_on_triangle(y, level.positions[f[0]], level.positions[f[1]], level.positions[f[2]]).dist2;
      if (d2 < best) best = d2, face = t;
    }
    for (uint32_t v : level.triangles[face]) reach[v] = std::max(reach[v], std::sqrt(best));
  }
  REQUIRE(*std::max_element(reach.begin(), reach.end()) == doctest::Approx(0.3));
  // Moves of +-1 (beyond every reach), and of a quarter of each reach (within it).
  std::vector<double> c(V);
  for (size_t i = 0; i < V; ++i) c[i] = i % 2 ? 1.0 : -1.0;
  const TriangleBVH input_bvh(input);
  const std::vector<uint8_t> on_lines(V, 0);
  std::vector<uint8_t> leave;
  const FitLines lines{level.positions, dir, c0, level.positions, on_lines};
  CHECK(bound_fit_moves(input, input_bvh, topo, lines, 0.0, 1, &c, &leave) == 0);
  size_t clamped_to_boss = 0;
  for (size_t i = 0; i < V; ++i) {
    CAPTURE(i);
    CHECK(c[i] == doctest::Approx((i % 2 ? 1.0 : -1.0) * reach[i]).epsilon(1e-12));
    clamped_to_boss += reach[i] > 0.1;
  }
  CHECK(clamped_to_boss > 0);  // the vertices around the boss may move, the others not
  CHECK(clamped_to_boss < V / 2);
  for (size_t i = 0; i < V; ++i) c[i] = 0.25 * reach[i];
  const std::vector<double> within = c;
  CHECK(bound_fit_moves(input, input_bvh, topo, lines, 0.0, 2, &c, &leave) == 0);
  CHECK(c == within);
  CHECK(std::count(leave.begin(), leave.end(), 1) == 0);
}

TEST_CASE("a vertex started off its interpolating point leaves its line when the line stays off the input") {
  // The interpolating level and the input: the same flat plate z = 0 (every reach 0).
  // Vertex a's line is shifted across the plate (its points on the plate: within reach),
  // vertex b's lifted 0.2 above it and vertex d's 0.6 * slack above it (within the slack),
  // all three off their interpolating point.
  const Mesh level = grid(4, 4);
  LevelTopology topo;
  std::string err;
  REQUIRE(build_base_topology(level.triangles, uint32_t(level.positions.size()), &topo, &err));
  const Mesh input = grid(8, 8);
  const TriangleBVH input_bvh(input);
  const size_t V = level.positions.size(), a = 6, b = 12, d = 18;
  const double slack = 0.01;
  std::vector<Vec3> origin = level.positions;
  origin[a] = origin[a] + Vec3{0.05, 0.02, 0};
  origin[b] = origin[b] + Vec3{0, 0, 0.2};
  origin[d] = origin[d] + Vec3{0, 0, 0.6 * slack};
  std::vector<uint8_t> off(V, 0);
  off[a] = off[b] = off[d] = 1;
  const std::vector<Vec3> dir(V, Vec3{0, 0, 1});
  const std::vector<double> c0(V, 0.0);
  std::vector<double> c(V, 0.0);
  std::vector<uint8_t> leave;
  CHECK(bound_fit_moves(input, input_bvh, topo, FitLines{origin, dir, c0, level.positions, off}, slack, 2, &c,
                        &leave) == 1);
  REQUIRE(leave.size() == V);
  for (size_t i = 0; i < V; ++i) {
    CAPTURE(i);
    CHECK(leave[i] == (i == b ? 1 : 0));
  }
  // A lifted vertex that is not off its line (its interpolating point is its start) stays:
  // only the clamp applies to it.
  off[b] = 0;
  CHECK(bound_fit_moves(input, input_bvh, topo, FitLines{origin, dir, c0, level.positions, off}, slack, 1, &c,
                        &leave) == 0);
}

TEST_CASE("the variational fit leaves the surface no farther than the interpolating level missed it") {
  Mesh input = icosphere(4);
  for (uint32_t v = 0; v < input.positions.size(); v += 97) input.positions[v] = input.positions[v] * 1.25;
  std::string err;
  ParamOptions po;
  const std::unique_ptr<Parameterization> param = build_maps_parameterization(input, po, err);
  REQUIRE_MESSAGE(param, err);
  const TriangleBVH bvh(param->input());
  auto finest = [&](RemeshMethod method) {
    RemeshOptions opt;
    opt.method = method;
    opt.levels = 2;
    opt.step = 1e-5;
    RemeshResult res;
    std::string e;
    REQUIRE_MESSAGE(remesh(*param, bvh, opt, &res, &e), e);
    return res.levels.back();
  };
  const Mesh inm = finest(RemeshMethod::INM), vnm = finest(RemeshMethod::VNM);
  const TriangleBVH inm_bvh(inm);
  double missed = 0, farthest = 0;
  for (const Vec3& y : param->input().positions) missed = std::max(missed, std::sqrt(inm_bvh.closest_point(y).dist2));
  for (const Vec3& p : vnm.positions) farthest = std::max(farthest, std::sqrt(bvh.closest_point(p).dist2));
  CAPTURE(missed);
  CAPTURE(farthest);
  REQUIRE(missed > 0.005);  // the spikes stand out of the interpolating level
  CHECK(farthest > 1e-4);   // the fit moved vertices off the surface
  CHECK(farthest <= missed + 2e-5);  // by no more than that, and the quantization (step 1e-5)
}
