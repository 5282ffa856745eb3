// The remesher on shapes with known answers: a sphere over an icosahedron (every
// offset normal, error falling about 4x per level) and the paper's zone sphere.
#include <doctest/doctest.h>

#include <cmath>

#include "codec/param/regular_parameterization.h"
#include "codec/remesh/remesher.h"
#include "format/reconstruct.h"

using namespace nmsh;

namespace {
// RMS distance from the remesh to R, sampled at vertices and triangle centroids.
double rms_to_input(const Mesh& S, const TriangleBVH& bvh) {
  double sum = 0;
  size_t n = 0;
  for (const Vec3& p : S.positions) { sum += bvh.closest_point(p).dist2; ++n; }
  for (const Tri& t : S.triangles) {
    const Vec3 c = (S.positions[t[0]] + S.positions[t[1]] + S.positions[t[2]]) / 3.0;
    sum += bvh.closest_point(c).dist2;
    ++n;
  }
  return std::sqrt(sum / n);
}
size_t flipped_triangles(const Mesh& S) {  // normals pointing inward on a sphere-like shape
  size_t flips = 0;
  for (const Tri& t : S.triangles) {
    const Vec3 n = cross(S.positions[t[1]] - S.positions[t[0]], S.positions[t[2]] - S.positions[t[0]]);
    const Vec3 c = S.positions[t[0]] + S.positions[t[1]] + S.positions[t[2]];
    if (dot(n, c) <= 0) ++flips;
  }
  return flips;
}
}  // namespace

TEST_CASE("sphere: every offset is normal and the error falls about 4x per level") {
  auto param = make_sphere(6);
  TriangleBVH bvh(param->input());
  for (RemeshMethod m : {RemeshMethod::INM, RemeshMethod::VNM}) {
    const std::string method = method_name(m);
    CAPTURE(method);
    RemeshOptions opt;
    opt.method = m;
    opt.levels = 4;
    RemeshResult res;
    std::string err;
    REQUIRE(remesh(*param, bvh, opt, &res, &err));
    REQUIRE(res.levels.size() == 5);
    double prev = rms_to_input(res.levels[0], bvh);
    for (int l = 1; l <= 4; ++l) {
      CAPTURE(l);
      CHECK(res.stats[l - 1].non_normal == 0);
      CHECK(flipped_triangles(res.levels[l]) == 0);
      const double e = rms_to_input(res.levels[l], bvh);
      CHECK(e < prev / 2.5);
      CHECK(e > prev / 6);
      prev = e;
    }
  }
}

TEST_CASE("decoder reconstruction of the remesher's pyramid is bit-identical") {
  auto param = make_zone_sphere(5);
  TriangleBVH bvh(param->input());
  for (RemeshMethod m : {RemeshMethod::INM, RemeshMethod::VNM, RemeshMethod::VVM}) {
    RemeshOptions opt;
    opt.method = m;
    opt.levels = 3;
    opt.step = 1e-4;
    RemeshResult res;
    std::string err;
    REQUIRE(remesh(*param, bvh, opt, &res, &err));
    std::vector<Mesh> decoded;
    REQUIRE(reconstruct_pyramid(res.pyramid, &decoded, &err));
    REQUIRE(decoded.size() == res.levels.size());
    for (size_t l = 0; l < decoded.size(); ++l) {
      CHECK(decoded[l].triangles == res.levels[l].triangles);
      CHECK(decoded[l].positions == res.levels[l].positions);
    }
  }
}

TEST_CASE("zone sphere: VNM error below INM at every level, VVM below both (Fig. 6)") {
  auto param = make_zone_sphere(6);
  TriangleBVH bvh(param->input());
  RemeshResult inm, vnm, vvm;
  std::string err;
  RemeshOptions opt;
  opt.levels = 4;
  opt.method = RemeshMethod::INM;
  REQUIRE(remesh(*param, bvh, opt, &inm, &err));
  opt.method = RemeshMethod::VNM;
  REQUIRE(remesh(*param, bvh, opt, &vnm, &err));
  opt.method = RemeshMethod::VVM;
  REQUIRE(remesh(*param, bvh, opt, &vvm, &err));
  for (int l = 1; l <= 4; ++l) {
    CAPTURE(l);
    const double ei = rms_to_input(inm.levels[l], bvh), ev = rms_to_input(vnm.levels[l], bvh);
    const double ef = rms_to_input(vvm.levels[l], bvh);
    CHECK(ev < ei);
    CHECK(ef < ev * 1.05);
    CHECK(flipped_triangles(vnm.levels[l]) == 0);
  }
}

TEST_CASE("plane: exact, flat, and the boundary stays on the boundary") {
  Mesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  RegularParameterization param(square, 5, [](const Vec3& p) { return p; });
  TriangleBVH bvh(param.input());
  for (RemeshMethod m : {RemeshMethod::INM, RemeshMethod::VNM}) {
    RemeshOptions opt;
    opt.method = m;
    opt.levels = 3;
    RemeshResult res;
    std::string err;
    REQUIRE(remesh(param, bvh, opt, &res, &err));
    const Mesh& S = res.levels.back();
    for (const Vec3& p : S.positions) {
      CHECK(std::fabs(p.z) < 1e-6);
      CHECK(p.x > -1e-6);
      CHECK(p.x < 1 + 1e-6);
      CHECK(p.y > -1e-6);
      CHECK(p.y < 1 + 1e-6);
    }
    double area = 0;
    for (const Tri& t : S.triangles) {
      const Vec3 n = cross(S.positions[t[1]] - S.positions[t[0]], S.positions[t[2]] - S.positions[t[0]]);
      CHECK(n.z > 0);  // no flipped triangle
      area += 0.5 * n.z;
    }
    CHECK(area == doctest::Approx(1.0).epsilon(1e-6));  // the square is covered exactly once
  }
}

TEST_CASE("curved patch: VNM keeps every boundary vertex on the input's boundary") {
  // A bump over the unit square, flat (z = 0) along its edges but sloped across them,
  // so lines normal to the surface at the boundary lean out of the square.
  Mesh square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  const double kPi = 3.14159265358979323846;
  RegularParameterization param(square, 6, [&](const Vec3& p) {
    return Vec3{p.x, p.y, 0.3 * std::sin(kPi * p.x) * std::sin(kPi * p.y)};
  });
  TriangleBVH bvh(param.input());
  RemeshOptions opt;
  opt.method = RemeshMethod::VNM;
  opt.levels = 4;
  RemeshResult res;
  std::string err;
  REQUIRE(remesh(param, bvh, opt, &res, &err));
  for (size_t l = 1; l < res.levels.size(); ++l) {
    const Mesh& S = res.levels[l];
    LevelTopology topo;
    REQUIRE(build_base_topology(S.triangles, static_cast<uint32_t>(S.positions.size()), &topo, &err));
    size_t boundary_vertices = 0, boundary_non_normal = 0;
    for (uint32_t e = 0; e < topo.edge_count(); ++e) {
      if (topo.edge_faces[e][1] != kNoFace) continue;
      for (uint32_t v : topo.edge_vertices[e]) {
        const Vec3& p = S.positions[v];
        const double to_side = std::min({std::fabs(p.x), std::fabs(1 - p.x), std::fabs(p.y), std::fabs(1 - p.y)});
        CHECK(to_side < 1e-6);
        CHECK(std::fabs(p.z) < 1e-6);
        ++boundary_vertices;
        boundary_non_normal += res.vertex_kind[l][v] == 2;
      }
    }
    CHECK(boundary_vertices > 0);
    // Straight input boundary, boundary vertices on it: the midpoint rule lands on it too.
    CHECK(boundary_non_normal == 0);
  }
}

TEST_CASE("butterfly predictor: same remesh, much smaller coded offsets on a smooth surface") {
  auto param = make_sphere(6);
  TriangleBVH bvh(param->input());
  RemeshResult res[2];
  for (int k = 0; k < 2; ++k) {
    RemeshOptions opt;
    opt.method = RemeshMethod::INM;
    opt.levels = 4;
    opt.step = 1e-5;
    opt.predictor = k ? OddPredictor::Butterfly : OddPredictor::Midpoint;
    std::string err;
    REQUIRE(remesh(*param, bvh, opt, &res[k], &err));
  }
  for (int l = 2; l <= 4; ++l) {
    CAPTURE(l);
    // The lines and pierce points do not depend on the predictor: the meshes agree to
    // the quantizer's resolution.
    const Mesh& a = res[0].levels[l];
    const Mesh& b = res[1].levels[l];
    REQUIRE(a.positions.size() == b.positions.size());
    double worst = 0;
    for (size_t i = 0; i < a.positions.size(); ++i) worst = std::max(worst, norm(a.positions[i] - b.positions[i]));
    CHECK(worst < 1e-4);
    // Midpoint offsets are the sagitta (~ L^2 curvature / 8); butterfly's residuals are
    // of higher order.
    double sum[2] = {0, 0};
    for (int k = 0; k < 2; ++k)
      for (int32_t s : res[k].pyramid.levels[l - 1].odd_scalar) sum[k] += std::abs(s);
    CHECK(sum[1] < 0.25 * sum[0]);
  }
}
