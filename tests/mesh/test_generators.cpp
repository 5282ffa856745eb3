// Generated meshes: exact counts and topology, outward orientation, exact geometry where
// it is known, and lossless round trips through every writer/reader pair.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <unistd.h>

#include "codec/mesh/generators.h"
#include "codec/mesh/topology.h"
#include "codec/mesh/validate.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

ValidationReport check_valid(const Mesh& in) {
  Mesh m = in;
  ValidationReport rep;
  std::string err;
  ValidationOptions strict;
  strict.repair = false;
  CHECK_MESSAGE(validate_mesh("gen", m, strict, rep, err), err);
  // Nothing to repair either.
  Mesh r = in;
  ValidationReport rep2;
  CHECK_MESSAGE(validate_mesh("gen", r, ValidationOptions{}, rep2, err), err);
  CHECK(rep2.repairs.empty());
  return rep;
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (const Tri& t : m.triangles) v += dot(m.positions[t[0]], cross(m.positions[t[1]], m.positions[t[2]]));
  return v / 6;
}

double area(const Mesh& m) {
  double a = 0;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) a += norm(triangle_area_vector(m, t)) / 2;
  return a;
}

// Every directed edge used once and matched by its reverse (closed, oriented).
bool closed_and_oriented(const Mesh& m) {
  EdgeTable table;
  build_edge_table(m, table);
  for (size_t e = 0; e < table.num_edges(); ++e) {
    if (table.faces_of(e) != 2) return false;
    const uint32_t h1 = table.half_edges[table.edge_begin[e]], h2 = table.half_edges[table.edge_begin[e] + 1];
    if (half_edge_from(m, h1) != half_edge_to(m, h2)) return false;
  }
  return true;
}

std::string temp_path(const std::string& file) {
  auto dir = std::filesystem::temp_directory_path() / ("nmsh_test_generators_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / file).string();
}

}  // namespace

TEST_CASE("icosphere: counts, genus 0, closed, outward, on the sphere") {
  for (int s = 0; s <= 4; ++s) {
    CAPTURE(s);
    const double radius = 2.5;
    const Mesh m = icosphere(s, radius);
    const size_t f = 20u << (2 * s);
    CHECK(m.triangles.size() == f);
    CHECK(m.positions.size() == f / 2 + 2);
    const ValidationReport rep = check_valid(m);
    CHECK(rep.euler_characteristic == 2);
    CHECK(rep.genus == 0);
    CHECK(rep.boundary_loops == 0);
    CHECK(rep.components == 1);
    CHECK(closed_and_oriented(m));
    for (const Vec3& p : m.positions) CHECK(norm(p) == doctest::Approx(radius).epsilon(1e-14));
    // Convex and centred: every face normal points away from the origin.
    for (uint32_t t = 0; t < m.triangles.size(); ++t)
      CHECK(dot(triangle_area_vector(m, t), m.positions[m.triangles[t][0]]) > 0);
    const double sphere = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
    CHECK(signed_volume(m) > 0);
    CHECK(signed_volume(m) < sphere);
    if (s == 4) CHECK(signed_volume(m) == doctest::Approx(sphere).epsilon(0.01));
  }
}

TEST_CASE("torus: counts, genus 1, closed, outward volume") {
  const double R = 3, r = 1;
  const Mesh m = torus(R, r, 48, 24);
  CHECK(m.positions.size() == 48 * 24);
  CHECK(m.triangles.size() == 2 * 48 * 24);
  const ValidationReport rep = check_valid(m);
  CHECK(rep.euler_characteristic == 0);
  CHECK(rep.genus == 1);
  CHECK(rep.boundary_loops == 0);
  CHECK(closed_and_oriented(m));
  const double exact = 2 * std::numbers::pi * std::numbers::pi * R * r * r;
  CHECK(signed_volume(m) > 0);
  CHECK(signed_volume(m) == doctest::Approx(exact).epsilon(0.02));
  // Each vertex is at distance r from the tube's centre circle.
  for (const Vec3& p : m.positions) CHECK(std::hypot(std::hypot(p.x, p.y) - R, p.z) == doctest::Approx(r));
}

TEST_CASE("uv_sphere: counts, genus 0, closed, outward, poles of valence `segments`") {
  const int S = 200, R = 16;
  const Mesh m = uv_sphere(S, R, 2.0);
  CHECK(m.positions.size() == size_t(S) * (R - 1) + 2);
  CHECK(m.triangles.size() == 2 * size_t(S) * (R - 1));
  const ValidationReport rep = check_valid(m);
  CHECK(rep.genus == 0);
  CHECK(rep.boundary_loops == 0);
  CHECK(closed_and_oriented(m));
  CHECK(signed_volume(m) > 0);
  CHECK(signed_volume(m) == doctest::Approx(4.0 / 3.0 * std::numbers::pi * 8).epsilon(0.05));
  size_t at_pole = 0;
  for (const Tri& t : m.triangles) at_pole += t[0] == 0 || t[1] == 0 || t[2] == 0;
  CHECK(at_pole == size_t(S));
  for (const Vec3& p : m.positions) CHECK(norm(p) == doctest::Approx(2.0));
}

TEST_CASE("grid: a disk with one boundary loop, all normals +z, exact area") {
  const Mesh m = grid(5, 3, 2.0, 1.5);
  CHECK(m.positions.size() == 6 * 4);
  CHECK(m.triangles.size() == 30);
  const ValidationReport rep = check_valid(m);
  CHECK(rep.boundary_loops == 1);
  CHECK(rep.euler_characteristic == 1);
  CHECK(rep.genus == 0);
  CHECK_FALSE(closed_and_oriented(m));
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 n = triangle_area_vector(m, t);
    CHECK(n.x == 0);
    CHECK(n.y == 0);
    CHECK(n.z > 0);
  }
  CHECK(area(m) == doctest::Approx(3.0));
}

TEST_CASE("cube: closed, flat faces with axis normals, exact volume") {
  for (int n : {1, 3}) {
    CAPTURE(n);
    const double side = 2.0;
    const Mesh m = cube(side, n);
    CHECK(m.positions.size() == size_t(6 * n * n + 2));
    CHECK(m.triangles.size() == size_t(12 * n * n));
    const ValidationReport rep = check_valid(m);
    CHECK(rep.euler_characteristic == 2);
    CHECK(rep.genus == 0);
    CHECK(closed_and_oriented(m));
    CHECK(signed_volume(m) == doctest::Approx(side * side * side));
    CHECK(area(m) == doctest::Approx(6 * side * side));
    // Flat faces: each normal is along one axis, pointing outwards.
    for (uint32_t t = 0; t < m.triangles.size(); ++t) {
      const Vec3 nrm = triangle_area_vector(m, t);
      int axes = 0;
      for (int k = 0; k < 3; ++k) axes += nrm[k] != 0;
      CHECK(axes == 1);
      const Vec3 c = m.positions[m.triangles[t][0]] + m.positions[m.triangles[t][1]] + m.positions[m.triangles[t][2]];
      CHECK(dot(nrm, c) > 0);
    }
  }
}

TEST_CASE("generated meshes round-trip through every writer and reader") {
  for (const Mesh& m : {icosphere(2, 1.7), torus(2, 0.6, 12, 7), grid(3, 4), cube(1.0, 2)}) {
    for (const char* ext : {"ply", "obj", "off"}) {
      CAPTURE(ext);
      const std::string path = temp_path(std::string("gen.") + ext);
      std::string err;
      REQUIRE_MESSAGE(write_mesh(path, m, err, /*double_precision=*/true), err);
      Mesh back;
      REQUIRE_MESSAGE(read_mesh(path, back, err), err);
      CHECK(back.triangles == m.triangles);
      CHECK(back.positions == m.positions);  // exact: double PLY, shortest round-trip text
    }
    const std::string path = temp_path("gen_float.ply");
    std::string err;
    REQUIRE(write_mesh(path, m, err));
    Mesh back;
    REQUIRE(read_mesh(path, back, err));
    CHECK(back.triangles == m.triangles);
    REQUIRE(back.positions.size() == m.positions.size());
    for (size_t i = 0; i < m.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) CHECK(back.positions[i][k] == double(float(m.positions[i][k])));
  }
}
