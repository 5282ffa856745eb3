// Validation: each problem class is rejected with a message naming it (topology problems
// only without repair: tests/mesh/test_repair.cpp covers how they are repaired), the
// older repairs are applied and reported with counts, and topology numbers match the corpus.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "codec/mesh/generators.h"
#include "codec/mesh/validate.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

struct Result {
  bool ok;
  std::string error;
  ValidationReport report;
  Mesh mesh;
};

Result run(Mesh m, bool repair = true) {
  Result r;
  ValidationOptions opt;
  opt.repair = repair;
  r.ok = validate_mesh("m.ply", m, opt, r.report, r.error);
  r.mesh = std::move(m);
  return r;
}

void expect_error(const Mesh& m, const std::string& what, bool repair = true) {
  const Result r = run(m, repair);
  CAPTURE(what);
  CAPTURE(r.error);
  CHECK_FALSE(r.ok);
  CHECK(r.error.rfind("m.ply: ", 0) == 0);
  CHECK(r.error.find(what) != std::string::npos);
  CHECK(r.error.find('\n') == std::string::npos);
}

bool has_repair(const ValidationReport& rep, const std::string& what) {
  return std::any_of(rep.repairs.begin(), rep.repairs.end(),
                     [&](const std::string& s) { return s.find(what) != std::string::npos; });
}


double signed_volume(const Mesh& m) {
  double v = 0;
  for (const Tri& t : m.triangles) v += dot(m.positions[t[0]], cross(m.positions[t[1]], m.positions[t[2]]));
  return v / 6;
}

}  // namespace

TEST_CASE("valid generated meshes pass without repairs") {
  for (const Mesh& m : {icosphere(2), torus(3, 1, 16, 8), grid(4, 3), cube(2.0, 2)}) {
    const Result r = run(m);
    CHECK_MESSAGE(r.ok, r.error);
    CHECK(r.report.repairs.empty());
    CHECK(r.mesh.positions == m.positions);
    CHECK(r.mesh.triangles == m.triangles);
  }
}

TEST_CASE("empty meshes are rejected") {
  expect_error(Mesh{}, "empty mesh (0 vertices, 0 triangles)");
  Mesh m = icosphere(0);
  m.triangles.clear();
  expect_error(m, "empty mesh (12 vertices, 0 triangles)");
  Mesh all_repeated;
  all_repeated.positions = {{0, 0, 0}, {1, 0, 0}};
  all_repeated.triangles = {{0, 0, 1}};
  expect_error(all_repeated, "empty mesh");
}

TEST_CASE("NaN and Inf coordinates are rejected before anything else") {
  Mesh m = icosphere(1);
  m.positions[7].y = std::nan("");
  m.triangles[0][0] = 9999;  // also out of range: the coordinate is reported first
  expect_error(m, "vertex 7 has a non-finite coordinate (NaN)");
  m = icosphere(1);
  m.positions[3].z = -INFINITY;
  expect_error(m, "vertex 3 has a non-finite coordinate (Inf)");
}

TEST_CASE("out-of-range indices are rejected") {
  Mesh m = icosphere(1);
  m.triangles[5][2] = uint32_t(m.positions.size());
  expect_error(m, "face 5 references vertex 42 out of range (42 vertices)");
}

TEST_CASE("without repair, a non-manifold edge is rejected: a fin on a grid") {
  Mesh m = grid(2, 2);
  // The diagonal 0-4 of the first cell is an interior edge (2 faces); a fin adds a third.
  m.positions.push_back({0.5, 0.5, 1.0});
  m.triangles.push_back({0, 4, 9});
  expect_error(m, "non-manifold edge between vertices 0 and 4 (3 faces)", /*repair=*/false);
}

TEST_CASE("without repair, a non-manifold vertex is rejected: two cones touching at their tips") {
  Mesh m;
  add_closed_cone(m, {0, 0, 0}, 1);
  add_closed_cone(m, {0, 0, 0}, -1);
  // Share the apex: redirect the second cone's apex (vertex 8) to vertex 0.
  for (Tri& t : m.triangles)
    for (uint32_t& v : t)
      if (v == 8) v = 0;
  const Result r = run(m, /*repair=*/false);
  CHECK_FALSE(r.ok);
  CHECK(r.error.find("non-manifold vertex 0 (its faces form 2 separate fans)") != std::string::npos);
}

TEST_CASE("without repair, duplicate faces are rejected in either orientation") {
  Mesh m = icosphere(1);
  m.triangles.push_back(m.triangles[3]);
  expect_error(m, "duplicate faces 3 and 80", /*repair=*/false);
  m = icosphere(1);
  const Tri t = m.triangles[3];
  m.triangles.push_back({t[0], t[2], t[1]});
  expect_error(m, "duplicate faces 3 and 80", /*repair=*/false);
}

TEST_CASE("without repair, a flipped face is an inconsistent orientation") {
  Mesh m = icosphere(1);
  std::swap(m.triangles[11][1], m.triangles[11][2]);
  const Result r = run(m, /*repair=*/false);
  CHECK_FALSE(r.ok);
  CHECK(r.error.find("inconsistent orientation") != std::string::npos);
  CHECK(r.error.find("faces") != std::string::npos);
  CHECK(r.error.find("11") != std::string::npos);
  // A flipped face disagrees with its 3 neighbours: one message, with the rest counted.
  CHECK(r.error.find("(and 2 more)") != std::string::npos);
}

TEST_CASE("without repair, two halves of a closed mesh oriented apart are rejected") {
  // Flip every face with z > 0: the equator edges are then used twice in one direction.
  Mesh m = icosphere(2);
  size_t flipped = 0;
  for (Tri& t : m.triangles) {
    const double z = m.positions[t[0]].z + m.positions[t[1]].z + m.positions[t[2]].z;
    if (z > 0) { std::swap(t[1], t[2]); ++flipped; }
  }
  REQUIRE(flipped > 0);
  expect_error(m, "inconsistent orientation", /*repair=*/false);
}

TEST_CASE("degenerate faces: repeated indices are removed, or rejected without repair") {
  Mesh m = icosphere(1);
  m.triangles.push_back({4, 4, 7});
  m.triangles.push_back({2, 9, 2});
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(has_repair(r.report, "removed 2 faces with repeated vertex indices"));
  CHECK(r.mesh.triangles.size() == 80);
  expect_error(m, "degenerate face 80 (repeated vertex index: 4, 4, 7)", /*repair=*/false);
}

TEST_CASE("degenerate faces: a zero-area face that no flip can fix is dropped, or rejected without repair") {
  // An isolated collinear triangle has no neighbour to flip with: it is dropped (it has no
  // area: no surface is lost), and its vertices with it.
  Mesh m = icosphere(1);
  const uint32_t n = uint32_t(m.positions.size());
  m.positions.push_back({5, 0, 0});
  m.positions.push_back({6, 0, 0});
  m.positions.push_back({7, 0, 0});
  m.triangles.push_back({n, n + 1, n + 2});
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(r.report.counts.zero_area_faces == 1);
  CHECK(r.report.counts.unreferenced_vertices == 3);
  CHECK(has_repair(r.report, "removed 1 zero-area face (no edge flip could fix them)"));
  CHECK(has_repair(r.report, "removed 3 unreferenced vertices"));
  CHECK(r.mesh.positions == icosphere(1).positions);
  CHECK(r.mesh.triangles == icosphere(1).triangles);
  expect_error(m, "degenerate face 80 (zero area, vertices 42, 43, 44)", /*repair=*/false);
  // Nothing but zero-area faces: nothing can become a mesh.
  Mesh flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  flat.triangles = {{0, 1, 2}, {1, 3, 2}};
  expect_error(flat, "empty mesh (every face has zero area)");
}

TEST_CASE("repair: a collinear cap is removed by flipping its longest edge") {
  // Grid cell (0,0)-(1,1) split so that vertex m = (0.5,0.5) lies exactly on its diagonal:
  // T1 -> (p00, p10, m), (m, p10, p11) and the zero-area cap (p00, m, p11).
  Mesh g = grid(2, 2, 2.0, 2.0);  // vertices at integer coordinates, p00=0, p10=1, p11=4, p01=3
  const uint32_t mid = uint32_t(g.positions.size());
  g.positions.push_back({0.5, 0.5, 0});
  REQUIRE(g.triangles[0] == Tri{0, 1, 4});
  g.triangles[0] = {0, 1, mid};
  g.triangles.push_back({mid, 1, 4});
  g.triangles.push_back({0, mid, 4});
  const size_t faces = g.triangles.size();
  const Result r = run(g);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(has_repair(r.report, "flipped 1 edge to remove zero-area faces"));
  CHECK(r.report.counts.zero_area_flips == 1);
  CHECK(r.report.counts.zero_area_faces == 0);
  CHECK(r.mesh.triangles.size() == faces);
  for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) CHECK(norm(triangle_area_vector(r.mesh, t)) > 0);
  CHECK(r.report.boundary_loops == 1);
  CHECK(r.report.euler_characteristic == 1);
  // The surface is unchanged: total area (z = 0, all facing +z) is still 4.
  double area = 0;
  for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) area += triangle_area_vector(r.mesh, t).z / 2;
  CHECK(area == doctest::Approx(4.0));
  expect_error(g, "degenerate face", /*repair=*/false);
}

TEST_CASE("repair: unreferenced vertices are removed and counted") {
  Mesh m = icosphere(1);
  m.positions.insert(m.positions.begin(), {9, 9, 9});
  m.positions.insert(m.positions.begin(), {8, 8, 8});
  for (Tri& t : m.triangles)
    for (uint32_t& v : t) v += 2;
  m.positions.push_back({7, 7, 7});
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(has_repair(r.report, "removed 3 unreferenced vertices"));
  CHECK(r.report.counts.unreferenced_vertices == 3);
  CHECK(r.report.repairs.size() == 1);
  CHECK(r.mesh.positions == icosphere(1).positions);
  CHECK(r.mesh.triangles == icosphere(1).triangles);
  // Without repair the extra vertices are kept and ignored by the topology numbers.
  const Result keep = run(m, false);
  REQUIRE_MESSAGE(keep.ok, keep.error);
  CHECK(keep.mesh.positions.size() == 45);
  CHECK(keep.report.components == 1);
  CHECK(keep.report.euler_characteristic == 2);
}

TEST_CASE("repair: a seam of duplicated vertices is merged, closing the mesh") {
  // Give the southern faces their own copy of every vertex: two open hemispheres.
  const Mesh sphere = icosphere(2);
  Mesh m = sphere;
  const uint32_t n = uint32_t(sphere.positions.size());
  m.positions.insert(m.positions.end(), sphere.positions.begin(), sphere.positions.end());
  for (Tri& t : m.triangles) {
    const double z = m.positions[t[0]].z + m.positions[t[1]].z + m.positions[t[2]].z;
    if (z < 0)
      for (uint32_t& v : t) v += n;
  }
  {
    const Result split = run(m, false);
    REQUIRE_MESSAGE(split.ok, split.error);
    CHECK(split.report.components == 2);
    CHECK(split.report.boundary_loops == 2);
  }
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  // Vertices used by neither half were dropped first; the seam copies were then merged.
  CHECK(has_repair(r.report, "unreferenced vertices"));
  CHECK(has_repair(r.report, "duplicate vertices"));
  CHECK(r.mesh.positions.size() == sphere.positions.size());
  CHECK(r.mesh.triangles.size() == sphere.triangles.size());
  CHECK(r.report.components == 1);
  CHECK(r.report.boundary_loops == 0);
  CHECK(r.report.euler_characteristic == 2);
  CHECK(r.report.genus == 0);
}

TEST_CASE("repair: merging a zero-length edge collapses its two zero-area faces") {
  // Split edge (v, w) at a new vertex m placed exactly on v: the faces (v, m, x) and
  // (m, v, y) have zero area. Merging m into v restores the original mesh.
  const Mesh orig = icosphere(1);
  Mesh m = orig;
  const Tri f = m.triangles[0];
  const uint32_t v = f[0], w = f[1], x = f[2];
  uint32_t g = 0, y = 0;
  for (uint32_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (m.triangles[t][k] == w && m.triangles[t][(k + 1) % 3] == v) { g = t; y = m.triangles[t][(k + 2) % 3]; }
  REQUIRE(g != 0);
  const uint32_t mid = uint32_t(m.positions.size());
  m.positions.push_back(m.positions[v]);
  m.triangles[0] = {v, mid, x};
  m.triangles.push_back({mid, w, x});
  m.triangles[g] = {w, mid, y};
  m.triangles.push_back({mid, v, y});
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(has_repair(r.report, "merged 1 duplicate vertex (exactly equal positions, at 1 place)"));
  CHECK(r.report.counts.merged_vertices == 1);
  CHECK(r.report.counts.collapsed_faces == 2);
  CHECK(has_repair(r.report, "collapsing 2 zero-area faces"));
  CHECK(r.mesh.positions.size() == orig.positions.size());
  CHECK(r.mesh.triangles.size() == orig.triangles.size());
  CHECK(r.report.euler_characteristic == 2);
  expect_error(m, "zero area", /*repair=*/false);
}

TEST_CASE("repair: duplicates are kept apart when merging would make a non-manifold vertex") {
  // Two closed cones whose apexes are distinct vertices at the same position.
  Mesh m;
  add_closed_cone(m, {0, 0, 0}, 1);
  add_closed_cone(m, {0, 0, 0}, -1);
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(has_repair(r.report, "kept 1 duplicate vertex apart"));
  CHECK(r.report.counts.kept_apart_vertices == 1);
  // The weld made a bowtie that the fan split undid: net, nothing merged or split.
  CHECK_FALSE(has_repair(r.report, "merged"));
  CHECK_FALSE(has_repair(r.report, "split"));
  CHECK(r.mesh.positions.size() == 16);
  CHECK(r.report.components == 2);
  CHECK(r.report.genus == 0);
  CHECK(r.report.euler_characteristic == 4);
  CHECK(signed_volume(r.mesh) > 0);
}

TEST_CASE("repair: duplicates are kept apart when merging would glue two coincident sheets") {
  // Two copies of a closed mesh with opposite orientation occupy the same place; merging
  // would make every face a duplicate. Each copy alone is valid.
  const Mesh a = cube(1.0, 1);
  Mesh m = a;
  const uint32_t n = uint32_t(a.positions.size());
  m.positions.insert(m.positions.end(), a.positions.begin(), a.positions.end());
  for (const Tri& t : a.triangles) m.triangles.push_back({t[0] + n, t[2] + n, t[1] + n});
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(has_repair(r.report, "kept 8 duplicate vertices apart"));
  CHECK(r.report.counts.kept_apart_vertices == 8);
  CHECK_FALSE(has_repair(r.report, "duplicate face"));
  CHECK(r.mesh.triangles.size() == 2 * a.triangles.size());
  CHECK(r.report.components == 2);
}

TEST_CASE("connected components by shared vertices") {
  Mesh m = icosphere(1);
  const Mesh b = torus(3, 1, 8, 6);
  const uint32_t n = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
  for (Tri t : b.triangles) m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  m.positions.push_back({0, 0, 9});  // isolated: its own component
  std::vector<uint32_t> comp;
  CHECK(connected_components(m, comp) == 3);
  REQUIRE(comp.size() == m.positions.size());
  CHECK(comp[0] == 0);
  CHECK(comp[n - 1] == 0);
  CHECK(comp[n] == 1);
  CHECK(comp.back() == 2);
  const Result r = run(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  CHECK(r.report.components == 2);
  CHECK(r.report.genus == 1);  // 0 + 1
  CHECK(r.report.euler_characteristic == 2);
}

TEST_CASE("shared corpus topology numbers") {
  struct Expect { const char* file; size_t loops; int genus; int chi; };
  for (const Expect& e : {Expect{"fertility.off", 0, 4, -6}, Expect{"rocker-arm.obj", 0, 1, 0},
                          Expect{"bunny70k.ply", 5, 0, -3}, Expect{"camelhead.off", 1, 0, 1},
                          Expect{"spot.obj", 0, 0, 2}, Expect{"fandisk.obj", 0, 0, 2},
                          Expect{"armadillo.obj", 0, 0, 2}, Expect{"horse.ply", 0, 0, 2},
                          Expect{"igea.ply", 0, 0, 2}}) {
    const std::string path = std::string(NMSH_SHARED_CORPUS_DIR) + "/" + e.file;
    if (!std::filesystem::exists(path)) {
      FAIL_CHECK("corpus mesh missing: " << path << " (no silent skips: tests need corpus/ and ../shared/corpus)");
      continue;
    }
    CAPTURE(std::string(e.file));
    Mesh m;
    std::string err;
    REQUIRE_MESSAGE(read_mesh(path, m, err), err);
    const size_t v = m.positions.size(), f = m.triangles.size();
    ValidationReport rep;
    REQUIRE_MESSAGE(validate_mesh(e.file, m, ValidationOptions{}, rep, err), err);
    CHECK(rep.repairs.empty());
    CHECK(m.positions.size() == v);
    CHECK(m.triangles.size() == f);
    CHECK(rep.components == 1);
    CHECK(rep.boundary_loops == e.loops);
    CHECK(rep.genus == e.genus);
    CHECK(rep.euler_characteristic == e.chi);
  }
}

TEST_CASE("corpus/bad files are each rejected with their problem named (topology problems without repair)") {
  struct Expect { const char* file; const char* what; bool repairable = false; };
  for (const Expect& e : {Expect{"empty.ply", "empty file"}, Expect{"truncated.ply", "truncated binary data"},
                          Expect{"bad_header.ply", "unknown format"}, Expect{"huge_count.off", "exceed what the file"},
                          Expect{"out_of_range.obj", "out of range"}, Expect{"nan.obj", "non-finite coordinate (NaN)"},
                          Expect{"non_manifold_edge.obj", "non-manifold edge between vertices 0 and 1 (3 faces)", true},
                          Expect{"non_manifold_vertex.off", "non-manifold vertex 0", true},
                          Expect{"duplicate_face.obj", "duplicate faces 3 and 4", true},
                          Expect{"flipped_face.obj", "inconsistent orientation", true}}) {
    const std::string path = std::string(NMSH_CORPUS_DIR) + "/bad/" + e.file;
    CAPTURE(path);
    REQUIRE(std::filesystem::exists(path));
    Mesh m;
    std::string err;
    bool ok = read_mesh(path, m, err);
    if (ok && e.repairable) {
      Mesh copy = m;
      ValidationReport rep;
      std::string rerr;
      CHECK_MESSAGE(validate_mesh(path, copy, ValidationOptions{}, rep, rerr), rerr);
      CHECK(!rep.repairs.empty());
    }
    if (ok) {
      ValidationReport rep;
      ValidationOptions strict;
      strict.repair = !e.repairable;
      ok = validate_mesh(path, m, strict, rep, err);
    }
    CAPTURE(err);
    CHECK_FALSE(ok);
    CHECK(err.rfind(path + ": ", 0) == 0);
    CHECK(err.find(e.what) != std::string::npos);
  }
}
