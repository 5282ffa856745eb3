// Repair of non-manifold, inconsistently oriented and degenerate input (codec/mesh/repair.h):
// one generated case per repair kind. Each asserts that the result passes the strict
// (no-repair) validation, i.e. is manifold and consistently oriented, that the surface is
// kept (area, and every input face with area is still there), and the reported counts.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "codec/mesh/generators.h"
#include "codec/mesh/validate.h"

using namespace nmsh;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Repaired {
  bool ok = false;
  std::string error;
  ValidationReport report;
  Mesh mesh;
  const RepairCounts& counts() const { return report.counts; }
};

Repaired repair(Mesh m) {
  Repaired r;
  r.ok = validate_mesh("m.obj", m, ValidationOptions{}, r.report, r.error);
  r.mesh = std::move(m);
  return r;
}

// Independent of the repair code's own bookkeeping: the strict validator (duplicate faces,
// edges with more than two faces, vertices with more than one fan, inconsistent orientation,
// degenerate faces) accepts the result, and every vertex is used.
void check_clean(const Mesh& m) {
  Mesh copy = m;
  ValidationOptions strict;
  strict.repair = false;
  ValidationReport rep;
  std::string err;
  CHECK_MESSAGE(validate_mesh("out", copy, strict, rep, err), err);
  std::vector<uint8_t> used(m.positions.size(), 0);
  for (const Tri& t : m.triangles)
    for (uint32_t v : t) used[v] = 1;
  CHECK(std::count(used.begin(), used.end(), 0) == 0);
}

double area(const Mesh& m) {
  double a = 0;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) a += norm(triangle_area_vector(m, t)) / 2;
  return a;
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (const Tri& t : m.triangles) v += dot(m.positions[t[0]], cross(m.positions[t[1]], m.positions[t[2]]));
  return v / 6;
}

bool pos_less(const Vec3& p, const Vec3& q) {
  if (p.x != q.x) return p.x < q.x;
  if (p.y != q.y) return p.y < q.y;
  return p.z < q.z;
}

using PosFace = std::array<Vec3, 3>;
bool face_less(const PosFace& a, const PosFace& b) {
  for (int k = 0; k < 3; ++k) {
    if (pos_less(a[k], b[k])) return true;
    if (pos_less(b[k], a[k])) return false;
  }
  return false;
}

// Each face as its corner positions: `oriented` keeps the cyclic order (rotated to start at
// the smallest corner), otherwise sorted. Sorted and deduplicated, faces with zero area left out.
std::vector<PosFace> faces_by_position(const Mesh& m, bool oriented) {
  std::vector<PosFace> out;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    if (norm2(triangle_area_vector(m, t)) == 0) continue;
    PosFace f{m.positions[m.triangles[t][0]], m.positions[m.triangles[t][1]], m.positions[m.triangles[t][2]]};
    if (oriented) {
      const int k = int(std::min_element(f.begin(), f.end(), pos_less) - f.begin());
      std::rotate(f.begin(), f.begin() + k, f.end());
    } else {
      std::sort(f.begin(), f.end(), pos_less);
    }
    out.push_back(f);
  }
  std::sort(out.begin(), out.end(), face_less);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Every input face with area is in the output (as a set of corner positions).
bool keeps_faces(const Mesh& in, const Mesh& out) {
  const std::vector<PosFace> a = faces_by_position(in, false), b = faces_by_position(out, false);
  return std::includes(b.begin(), b.end(), a.begin(), a.end(), face_less);
}

// The output has only input faces (no face invented).
bool invents_no_face(const Mesh& in, const Mesh& out) {
  const std::vector<PosFace> a = faces_by_position(in, false), b = faces_by_position(out, false);
  return std::includes(a.begin(), a.end(), b.begin(), b.end(), face_less);
}

// Every face with its own three vertices, as an STL or a "triangle soup" OBJ stores them.
Mesh soup_of(const Mesh& m) {
  Mesh soup;
  for (const Tri& t : m.triangles) {
    const uint32_t n = uint32_t(soup.positions.size());
    for (uint32_t v : t) soup.positions.push_back(m.positions[v]);
    soup.triangles.push_back({n, n + 1, n + 2});
  }
  return soup;
}

void append(Mesh& m, const Mesh& part, Vec3 offset = {0, 0, 0}) {
  const uint32_t n = uint32_t(m.positions.size());
  for (const Vec3& p : part.positions) m.positions.push_back(p + offset);
  for (const Tri& t : part.triangles) m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
}



}  // namespace

TEST_CASE("bowtie vertex: two closed cones sharing their apex become two closed cones") {
  Mesh m;
  add_closed_cone(m, {0, 0, 0}, 1);
  add_closed_cone(m, {0, 0, 0}, -1);
  for (Tri& t : m.triangles)
    for (uint32_t& v : t)
      if (v == 8) v = 0;  // the second apex becomes the first: one vertex, two fans
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().split_vertices == 1);
  CHECK(r.counts().added_vertices == 1);
  CHECK(r.counts().unreferenced_vertices == 1);  // the old vertex 8
  CHECK(r.counts().kept_apart_vertices == 0);
  CHECK(r.report.repairs.size() == 2);
  CHECK(r.report.components == 2);
  CHECK(r.report.boundary_loops == 0);
  CHECK(r.report.genus == 0);
  CHECK(r.mesh.triangles.size() == m.triangles.size());
  CHECK(area(r.mesh) == doctest::Approx(area(m)));
  CHECK(faces_by_position(r.mesh, true) == faces_by_position(m, true));  // nothing flipped
}

TEST_CASE("bowtie vertex: a disk whose boundary touches itself (as in sphereWithHole.stl)") {
  // Two grid squares sharing one corner vertex only.
  Mesh m = grid(2, 2);
  const Mesh b = grid(2, 2);
  append(m, b, {1, 1, 0});  // b's vertex 0 sits on m's vertex 8 (corner (1,1))
  for (Tri& t : m.triangles)
    for (uint32_t& v : t)
      if (v == 9) v = 8;
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().split_vertices == 1);
  CHECK(r.counts().added_vertices == 1);
  CHECK(r.report.components == 2);
  CHECK(r.report.boundary_loops == 2);
  CHECK(area(r.mesh) == doctest::Approx(2.0));
  CHECK(faces_by_position(r.mesh, true) == faces_by_position(m, true));
}

TEST_CASE("three faces on one edge: a fin stays a fin and the plane stays whole") {
  Mesh m = grid(2, 2);
  // The diagonal 0-4 of the first cell is an interior edge (2 faces); a fin adds a third.
  m.positions.push_back({0.5, 0.5, 1.0});
  m.triangles.push_back({0, 4, 9});
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().cut_edges == 1);
  CHECK(r.counts().split_vertices == 2);  // the fin gets its own copy of the edge's two ends
  CHECK(r.counts().added_vertices == 2);
  CHECK(r.counts().flipped_faces == 0);
  CHECK(r.report.components == 2);
  CHECK(r.report.boundary_loops == 2);
  CHECK(r.mesh.positions.size() == 12);
  // The grid keeps its vertices: the first 8 faces are unchanged.
  for (size_t t = 0; t < 8; ++t) CHECK(r.mesh.triangles[t] == m.triangles[t]);
  CHECK(area(r.mesh) == doctest::Approx(area(m)));
  CHECK(faces_by_position(r.mesh, true) == faces_by_position(m, true));
  CHECK(std::count_if(r.report.repairs.begin(), r.report.repairs.end(), [](const std::string& s) {
          return s == "cut 1 non-manifold edge into manifold sheets";
        }) == 1);
}

TEST_CASE("four faces on one edge: two cubes sharing an edge become two closed cubes") {
  const Mesh c = cube(1.0, 1);
  // Shared indices: b's vertices on the shared edge are a's.
  Mesh m = c;
  append(m, c, {1, 1, 0});
  const uint32_t n = uint32_t(c.positions.size());
  size_t shared = 0;
  for (uint32_t i = n; i < 2 * n; ++i)
    for (uint32_t j = 0; j < n; ++j)
      if (m.positions[i] == m.positions[j]) {
        for (Tri& t : m.triangles)
          for (uint32_t& v : t)
            if (v == i) v = j;
        ++shared;
      }
  REQUIRE(shared == 2);
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().cut_edges == 1);
  CHECK(r.counts().split_vertices == 2);
  CHECK(r.counts().added_vertices == 2);
  CHECK(r.counts().flipped_faces == 0);
  // Paired by angle through the material: each cube closes on itself (pairing across the
  // empty wedges instead would give one surface pinched along the edge).
  CHECK(r.report.components == 2);
  CHECK(r.report.boundary_loops == 0);
  CHECK(r.report.genus == 0);
  CHECK(signed_volume(r.mesh) == doctest::Approx(2.0));
  CHECK(faces_by_position(r.mesh, true) == faces_by_position(m, true));

  // Separate but coincident vertices: the weld would make the same edge; net, nothing is
  // merged, cut or split, and the two coincident pairs are reported as kept apart.
  Mesh soup = c;
  append(soup, c, {1, 1, 0});
  const Repaired s = repair(soup);
  REQUIRE_MESSAGE(s.ok, s.error);
  check_clean(s.mesh);
  CHECK(s.counts().merged_vertices == 0);
  CHECK(s.counts().cut_edges == 0);
  CHECK(s.counts().split_vertices == 0);
  CHECK(s.counts().kept_apart_vertices == 2);
  CHECK(s.mesh.triangles.size() == soup.triangles.size());
  CHECK(faces_by_position(s.mesh, true) == faces_by_position(soup, true));
  CHECK(s.report.components == 2);
  CHECK(s.report.boundary_loops == 0);
}

TEST_CASE("many faces on one edge: a book of pages around a spine, each page its own sheet") {
  // 7 pages (one face each, both directions mixed) around the edge 0-1 plus a closed
  // tetrahedron on it: every face keeps its area, the result is manifold.
  Mesh m;
  m.positions = {{0, 0, 0}, {0, 0, 1}};
  for (int i = 0; i < 7; ++i) {
    const double t = 2 * kPi * i / 7 + 0.1;
    m.positions.push_back({std::cos(t), std::sin(t), 0.5});
    const uint32_t v = uint32_t(m.positions.size() - 1);
    if (i % 3 == 0) m.triangles.push_back({0, 1, v});
    else m.triangles.push_back({1, 0, v});
  }
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().cut_edges == 1);
  CHECK(r.mesh.triangles.size() == 7);
  CHECK(r.report.components >= 4);  // at most two pages glued per sheet
  CHECK(area(r.mesh) == doctest::Approx(area(m)));
  CHECK(keeps_faces(m, r.mesh));
}

TEST_CASE("a flipped face is flipped back; a consistent inside-out mesh is left alone") {
  const Mesh orig = icosphere(1);
  Mesh m = orig;
  std::swap(m.triangles[11][1], m.triangles[11][2]);
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().flipped_faces == 1);
  CHECK(r.counts().reoriented_components == 1);
  CHECK(r.report.repairs == std::vector<std::string>{"flipped 1 face to orient 1 component consistently"});
  CHECK(r.mesh.triangles == orig.triangles);

  Mesh inside_out = orig;
  for (Tri& t : inside_out.triangles) std::swap(t[1], t[2]);
  const Repaired io = repair(inside_out);
  REQUIRE_MESSAGE(io.ok, io.error);
  CHECK(io.report.repairs.empty());
  CHECK(io.mesh.triangles == inside_out.triangles);
}

TEST_CASE("a flipped half of a closed component: turned outward, whichever half is larger") {
  const Mesh orig = icosphere(2);
  for (double cut : {0.0, 0.6, -0.6}) {
    CAPTURE(cut);
    Mesh m = orig;
    size_t flipped = 0;
    for (Tri& t : m.triangles) {
      const double z = m.positions[t[0]].z + m.positions[t[1]].z + m.positions[t[2]].z;
      if (z > 3 * cut) { std::swap(t[1], t[2]); ++flipped; }
    }
    REQUIRE(flipped > 0);
    REQUIRE(flipped < m.triangles.size());
    const Repaired r = repair(m);
    REQUIRE_MESSAGE(r.ok, r.error);
    check_clean(r.mesh);
    // With cut = -0.6 most faces are inward; a closed surface still ends up outward.
    CHECK(r.counts().flipped_faces == flipped);
    CHECK(r.counts().reoriented_components == 1);
    CHECK(signed_volume(r.mesh) > 0);
    CHECK(r.mesh.triangles == orig.triangles);
  }
}

TEST_CASE("an open component keeps the orientation of most of its area, not most of its faces") {
  // A strip: one wide cell (2 faces, area 8) then 10 narrow cells (20 faces, area 2).
  Mesh m = grid(11, 1);
  for (Vec3& p : m.positions) {
    const int i = int(std::lround(p.x * 11));
    p.x = i == 0 ? 0.0 : 8.0 + 0.2 * (i - 1);
  }
  // grid() numbers cells row-major: the wide cell's two faces are 0 and 1. Flip them.
  std::swap(m.triangles[0][1], m.triangles[0][2]);
  std::swap(m.triangles[1][1], m.triangles[1][2]);
  REQUIRE(norm(triangle_area_vector(m, 0)) / 2 == doctest::Approx(4.0));
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().flipped_faces == 20);
  for (uint32_t t = 0; t < r.mesh.triangles.size(); ++t) CHECK(triangle_area_vector(r.mesh, t).z < 0);
}

TEST_CASE("several components are oriented each on its own") {
  // A sphere with one face flipped, a torus with a flipped band, an inside-out cube that is
  // consistent (left alone) and a grid with two faces flipped (majority wins).
  Mesh m;
  Mesh s = icosphere(1);
  std::swap(s.triangles[5][1], s.triangles[5][2]);
  append(m, s);
  Mesh t = torus(3, 1, 12, 6);
  size_t band = 0;
  for (Tri& f : t.triangles)
    if (t.positions[f[0]].x > 2.5 && t.positions[f[1]].x > 2.5 && t.positions[f[2]].x > 2.5) {
      std::swap(f[1], f[2]);
      ++band;
    }
  REQUIRE(band > 0);
  append(m, t, {10, 0, 0});
  Mesh c = cube(1.0, 2);
  for (Tri& f : c.triangles) std::swap(f[1], f[2]);
  append(m, c, {0, 10, 0});
  Mesh g = grid(3, 3);
  std::swap(g.triangles[4][1], g.triangles[4][2]);
  std::swap(g.triangles[7][1], g.triangles[7][2]);
  append(m, g, {0, 0, 10});
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().flipped_faces == 1 + band + 2);
  CHECK(r.counts().reoriented_components == 3);
  CHECK(r.report.components == 4);
  CHECK(r.report.genus == 1);
  CHECK(r.mesh.triangles.size() == m.triangles.size());
  // The cube stays inside out: its faces are exactly as given.
  const size_t cube_first = s.triangles.size() + t.triangles.size();
  for (size_t f = 0; f < c.triangles.size(); ++f) {
    const Tri& in = m.triangles[cube_first + f];
    CHECK(r.mesh.triangles[cube_first + f] == in);
  }
}

TEST_CASE("a Moebius strip (non-orientable) is cut along its seam") {
  Mesh m;
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    for (double s : {-1.0, 1.0}) {
      const double w = 0.3 * s;
      m.positions.push_back({(2 + w * std::cos(t / 2)) * std::cos(t), (2 + w * std::cos(t / 2)) * std::sin(t),
                             w * std::sin(t / 2)});
    }
  }
  for (uint32_t i = 0; i < uint32_t(n); ++i) {
    const uint32_t b0 = 2 * i, t0 = 2 * i + 1;
    uint32_t b1 = 2 * (i + 1), t1 = 2 * (i + 1) + 1;
    if (i == uint32_t(n) - 1) { b1 = 1; t1 = 0; }  // the half twist: sides swap
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
  }
  {
    ValidationOptions strict;
    strict.repair = false;
    Mesh copy = m;
    ValidationReport rep;
    std::string err;
    REQUIRE_FALSE(validate_mesh("m", copy, strict, rep, err));
  }
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().orientation_cuts >= 1);
  CHECK(r.mesh.triangles.size() == m.triangles.size());
  CHECK(r.report.components == 1);
  CHECK(area(r.mesh) == doctest::Approx(area(m)));
  CHECK(keeps_faces(m, r.mesh));
}

TEST_CASE("duplicate faces: same and opposite orientation, keeping one of each") {
  const Mesh orig = icosphere(1);
  for (bool reversed : {false, true}) {
    CAPTURE(reversed);
    Mesh m = orig;
    const Tri t = m.triangles[3];
    m.triangles.push_back(reversed ? Tri{t[0], t[2], t[1]} : t);
    m.triangles.push_back(t);
    const Repaired r = repair(m);
    REQUIRE_MESSAGE(r.ok, r.error);
    check_clean(r.mesh);
    CHECK(r.counts().duplicate_faces == 2);
    CHECK(r.counts().reversed_duplicate_faces == (reversed ? 1u : 0u));
    CHECK(r.report.repairs.size() == 1);
    CHECK(r.mesh.triangles == orig.triangles);
  }
}

TEST_CASE("opposite duplicates: a double-sided sheet keeps one side, a doubled shell keeps one shell") {
  // A double-sided plane (every face also listed reversed, as game assets do): one sheet.
  Mesh sheet = grid(3, 2);
  const size_t nf = sheet.triangles.size();
  for (size_t f = 0; f < nf; ++f) {
    const Tri t = sheet.triangles[f];
    sheet.triangles.push_back({t[0], t[2], t[1]});
  }
  const Repaired r = repair(sheet);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().duplicate_faces == nf);
  CHECK(r.counts().reversed_duplicate_faces == nf);
  CHECK(r.mesh.triangles == grid(3, 2).triangles);
  CHECK(area(r.mesh) == doctest::Approx(1.0));
  CHECK(r.report.boundary_loops == 1);

  // A closed shell with its reversed copy first: the copy's faces win, then the
  // orientation step sees a consistent (inside-out) shell and leaves it.
  Mesh shell = icosphere(1);
  std::vector<Tri> both;
  for (const Tri& t : shell.triangles) both.push_back({t[0], t[2], t[1]});
  both.insert(both.end(), shell.triangles.begin(), shell.triangles.end());
  shell.triangles = both;
  const Repaired s = repair(shell);
  REQUIRE_MESSAGE(s.ok, s.error);
  check_clean(s.mesh);
  CHECK(s.counts().duplicate_faces == 80);
  CHECK(s.counts().reversed_duplicate_faces == 80);
  CHECK(s.mesh.triangles.size() == 80);
  CHECK(s.report.boundary_loops == 0);
}

TEST_CASE("zero-area faces: flipped where possible, dropped otherwise; slivers stay") {
  // A cap (p00, m, p11) with m on the diagonal next to a boundary: the longest edge of the
  // cap is a boundary edge, so there is nothing to flip with: the cap is dropped.
  Mesh g = grid(2, 2, 2.0, 2.0);
  const uint32_t mid = uint32_t(g.positions.size());
  g.positions.push_back({0.5, 0, 0});  // on the bottom boundary edge 0-1 of cell 0
  REQUIRE(g.triangles[0] == Tri{0, 1, 4});
  g.triangles[0] = {0, mid, 4};
  g.triangles.push_back({mid, 1, 4});
  g.triangles.push_back({1, mid, 0});  // zero area, longest edge 0-1 on the boundary
  const Repaired r = repair(g);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().zero_area_faces == 1);
  CHECK(r.counts().zero_area_flips == 0);
  CHECK(r.mesh.triangles.size() == g.triangles.size() - 1);
  CHECK(area(r.mesh) == doctest::Approx(4.0));
  CHECK(keeps_faces(g, r.mesh));

  // The same with the middle point lifted by 1e-9: a sliver with area, not degenerate. It
  // stands on the boundary as a fin-like flap folded back: kept, the mesh is valid.
  Mesh s = g;
  s.positions[mid].y = -1e-9;
  const Repaired rs = repair(s);
  REQUIRE_MESSAGE(rs.ok, rs.error);
  check_clean(rs.mesh);
  CHECK(rs.report.repairs.empty());
  CHECK(rs.mesh.triangles == s.triangles);
}

TEST_CASE("slivers at a non-manifold edge are paired, not dropped") {
  // Two needle-thin fins on the interior diagonal of a grid.
  Mesh m = grid(2, 2);
  m.positions.push_back({0.5, 0.5 + 1e-12, 1e-12});
  m.positions.push_back({0.5, 0.5 - 1e-12, -1e-12});
  m.triangles.push_back({0, 4, 9});
  m.triangles.push_back({4, 0, 10});
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().zero_area_faces == 0);
  CHECK(r.mesh.triangles.size() == m.triangles.size());
  CHECK(keeps_faces(m, r.mesh));
  CHECK(r.counts().cut_edges == 1);
}

TEST_CASE("an STL-style soup of a closed mesh welds back into it") {
  const Mesh orig = torus(3, 1, 10, 6);
  const Mesh soup = soup_of(orig);
  const Repaired r = repair(soup);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().merged_vertices == soup.positions.size() - orig.positions.size());
  CHECK(r.counts().merged_places == orig.positions.size());
  CHECK(r.counts().split_vertices == 0);
  CHECK(r.counts().cut_edges == 0);
  CHECK(r.mesh.positions.size() == orig.positions.size());
  CHECK(r.report.genus == 1);
  CHECK(r.report.boundary_loops == 0);
  CHECK(faces_by_position(r.mesh, true) == faces_by_position(orig, true));
}

TEST_CASE("repairs combine: a soup with a flipped face, a duplicate and a fin") {
  Mesh base = icosphere(1);
  std::swap(base.triangles[0][1], base.triangles[0][2]);
  base.triangles.push_back(base.triangles[10]);
  const Tri e = base.triangles[20];
  base.positions.push_back((base.positions[e[0]] + base.positions[e[1]]) * 1.5);
  base.triangles.push_back({e[0], e[1], uint32_t(base.positions.size() - 1)});
  const Mesh soup = soup_of(base);
  const Repaired r = repair(soup);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().duplicate_faces == 1);
  CHECK(r.counts().flipped_faces == 1);
  CHECK(r.report.components == 2);  // the sphere, closed, and the fin
  CHECK(r.report.boundary_loops == 1);
  CHECK(signed_volume(r.mesh) > 0);
  CHECK(keeps_faces(base, r.mesh));
  CHECK(invents_no_face(base, r.mesh));
}

TEST_CASE("random meshes always become manifold, oriented meshes") {
  // Three kinds of positions: a 3x3x3 lattice (coincident vertices, collinear corners, many
  // faces per edge), a plane (every face around an edge at angle 0 or pi: ties), and
  // continuous random points (few vertices, so edges carry many faces at real angles).
  // Random faces. Every seed: a clean result with all the input's faces of non-zero area, or
  // the one refusal for "nothing has area".
  size_t refused = 0, flips = 0;
  for (uint32_t seed = 1; seed <= 900; ++seed) {
    CAPTURE(seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(-1, 1);
    Mesh m;
    const int kind = int(seed % 3);
    const int nv = (kind == 2 ? 4 : 8) + int(rng() % 30), nf = 1 + int(rng() % 60);
    for (int v = 0; v < nv; ++v) {
      if (kind == 0) m.positions.push_back({double(rng() % 3), double(rng() % 3), double(rng() % 3)});
      else if (kind == 1) m.positions.push_back({double(rng() % 4), double(rng() % 4), 0});
      else m.positions.push_back({unit(rng), unit(rng), unit(rng)});
    }
    for (int f = 0; f < nf; ++f) m.triangles.push_back({uint32_t(rng() % nv), uint32_t(rng() % nv), uint32_t(rng() % nv)});
    const Repaired r = repair(m);
    if (!r.ok) {
      CHECK(r.error.rfind("m.obj: empty mesh", 0) == 0);
      CHECK(faces_by_position(m, false).empty());
      ++refused;
      continue;
    }
    check_clean(r.mesh);
    if (r.counts().zero_area_flips == 0) {  // a flip replaces a face by two halves
      CHECK(keeps_faces(m, r.mesh));
      CHECK(invents_no_face(m, r.mesh));
    }
    flips += r.counts().zero_area_flips;
    // Area: at least that of the distinct input faces (by position), at most all of them.
    double distinct = 0;
    for (const PosFace& f : faces_by_position(m, false)) distinct += norm(cross(f[1] - f[0], f[2] - f[0])) / 2;
    CHECK(area(r.mesh) >= distinct * (1 - 1e-12));
    CHECK(area(r.mesh) <= area(m) * (1 + 1e-12));
  }
  CHECK(refused < 60);
  MESSAGE("refused " << refused << " of 900 (no face with area), " << flips << " zero-area flips");
}

TEST_CASE("degenerate extremes: one face many times, all faces on three vertices, all on one point") {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int i = 0; i < 1000; ++i) m.triangles.push_back(i % 2 ? Tri{0, 1, 2} : Tri{0, 2, 1});
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.mesh.triangles.size() == 1);
  CHECK(r.counts().duplicate_faces == 999);
  CHECK(r.counts().reversed_duplicate_faces == 500);
  // Every triple of 7 points in general position (35 faces, 5 on each edge).
  Mesh k;
  for (int i = 0; i < 7; ++i) k.positions.push_back({std::cos(i * 1.1), std::sin(i * 2.3), std::cos(i * 0.7 + 1)});
  for (uint32_t a = 0; a < 7; ++a)
    for (uint32_t b = a + 1; b < 7; ++b)
      for (uint32_t c = b + 1; c < 7; ++c) k.triangles.push_back({a, b, c});
  const Repaired rk = repair(k);
  REQUIRE_MESSAGE(rk.ok, rk.error);
  check_clean(rk.mesh);
  CHECK(rk.mesh.triangles.size() == 35);
  CHECK(rk.counts().cut_edges == 21);
  CHECK(keeps_faces(k, rk.mesh));
  // Coordinates near the double range: differences overflow, the repair still ends clean.
  Mesh huge = k;
  for (Vec3& v : huge.positions) v = v * 1.7e308;
  const Repaired rh = repair(huge);
  REQUIRE_MESSAGE(rh.ok, rh.error);
  check_clean(rh.mesh);
  // Every vertex at one point: nothing has area.
  Mesh p = icosphere(1);
  for (Vec3& v : p.positions) v = {1, 2, 3};
  const Repaired rp = repair(p);
  CHECK_FALSE(rp.ok);
  CHECK(rp.error == "m.obj: empty mesh (every face collapsed: no face has three distinct corners)");
}

TEST_CASE("twenty thousand faces on one edge are paired in n log n, not n^2") {
  Mesh m;
  m.positions = {{0, 0, 0}, {0, 0, 1}};
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    m.positions.push_back({std::cos(t), std::sin(t), 0.5});
    const uint32_t v = uint32_t(m.positions.size() - 1);
    m.triangles.push_back(i % 2 ? Tri{0, 1, v} : Tri{1, 0, v});
  }
  const Repaired r = repair(m);
  REQUIRE_MESSAGE(r.ok, r.error);
  check_clean(r.mesh);
  CHECK(r.counts().cut_edges == 1);
  CHECK(r.report.components == size_t(n / 2));  // alternating directions: pages paired two by two
}
