// MAPS parameterization: the map's invariants on generated shapes and the corpus.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <thread>

#include "codec/mesh/generators.h"
#include "codec/mesh/validate.h"
#include "codec/param/parameterization.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

struct Topology {
  int euler = 0;
  size_t loops = 0;
};

Topology topology_of(const Mesh& m) {
  Mesh copy = m;
  ValidationOptions vo;
  vo.repair = false;
  ValidationReport rep;
  std::string err;
  const bool ok = validate_mesh("mesh", copy, vo, rep, err);
  INFO(err);
  CHECK(ok);
  return {rep.euler_characteristic, rep.boundary_loops};
}

Vec3 surface_position(const Mesh& m, const SurfacePoint& s) {
  const Tri& t = m.triangles[s.face];
  return m.positions[t[0]] * s.b[0] + m.positions[t[1]] * s.b[1] + m.positions[t[2]] * s.b[2];
}

std::array<double, 3> random_bary(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  double a = u(rng), b = u(rng);
  if (a + b > 1) a = 1 - a, b = 1 - b;
  return {a, b, 1 - a - b};
}

// Every invariant the remesher relies on, checked on one mesh.
// `allowed_overlap`: fraction of evaluate checks allowed to land on another input triangle
// (0 for generated shapes and the small corpus). On the big scans a few input triangles
// whose vertices span several base faces get their image in a fan/tree chart that does not
// match their neighbours' hinge charts exactly, so their images overlap slightly.
void check_parameterization(const std::string& name, const Mesh& input, const ParamOptions& opt = {},
                            int samples = 3000, double allowed_overlap = 0) {
  INFO(name);
  std::string err;
  auto param = build_maps_parameterization(input, opt, err);
  INFO(err);
  REQUIRE(param);
  const ParamStats& st = param->stats();
  MESSAGE(name << ": V " << input.positions.size() << " -> base " << st.base_vertices << ", folds " << st.folds
                << ", fan " << st.fan_chart_triangles << ", distortion median " << st.distortion_median_before << " -> "
                << st.distortion_median << ", " << st.seconds << " s");
  CHECK(st.folds == 0);
  CHECK(st.unmapped_vertices == 0);
  CHECK(st.no_chart_triangles == 0);
  const Mesh& base = param->base();
  CHECK(st.base_vertices == base.positions.size());
  CHECK(base.positions.size() >= 4);
  CHECK(base.positions.size() < input.positions.size());
  // Topology is preserved.
  const Topology ti = topology_of(input), tb = topology_of(base);
  CHECK(ti.euler == tb.euler);
  CHECK(ti.loops == tb.loops);

  const double diag = bounding_box(input.positions).diagonal();
  const auto& vp = param->vertex_params();
  REQUIRE(vp.size() == input.positions.size());
  // Base vertices are input vertices sitting at a corner of their base face.
  const auto& origin = param->base_vertex_origin();
  REQUIRE(origin.size() == base.positions.size());
  for (size_t b = 0; b < origin.size(); ++b) {
    CHECK(base.positions[b] == input.positions[origin[b]]);
    const ParamPoint& p = vp[origin[b]];
    REQUIRE(p.face < base.triangles.size());
    int corner = -1;
    for (int k = 0; k < 3; ++k)
      if (base.triangles[p.face][k] == b) corner = k;
    REQUIRE(corner >= 0);
    CHECK(p.b[corner] == 1.0);
  }
  // Evaluating an input vertex's parameter gives the vertex back.
  size_t vertex_misses = 0;
  for (size_t i = 0; i < vp.size(); ++i) {
    Vec3 x;
    REQUIRE(param->evaluate(vp[i], nullptr, &x));
    if (norm(x - input.positions[i]) > 1e-9 * diag) ++vertex_misses;
  }
  CHECK(double(vertex_misses) <= allowed_overlap * double(vp.size()));

  // evaluate(invert(x)) == x for random surface points.
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<uint32_t> tri(0, uint32_t(input.triangles.size() - 1));
  size_t misses = 0;
  double worst = 0;
  std::vector<ParamPoint> params;
  for (int k = 0; k < samples; ++k) {
    SurfacePoint s{tri(rng), random_bary(rng)};
    ParamPoint p;
    REQUIRE(param->invert(s, &p));
    REQUIRE(p.face < base.triangles.size());
    CHECK(std::fabs(p.b[0] + p.b[1] + p.b[2] - 1) < 1e-12);
    SurfacePoint back;
    Vec3 x;
    REQUIRE(param->evaluate(p, &back, &x));
    const double d = norm(x - surface_position(input, s));
    worst = std::max(worst, d);
    if (d > 1e-9 * diag) ++misses;
    CHECK(norm(surface_position(input, back) - x) <= 1e-12 * diag);
    params.push_back(p);
  }
  INFO("worst evaluate(invert(x)) error / diagonal " << worst / diag);
  CHECK(double(misses) <= allowed_overlap * samples);

  // Charts: round trips, midpoints.
  size_t chart_fail = 0, trip_fail = 0, mid_fail = 0;
  for (size_t k = 0; k + 1 < params.size(); ++k) {
    const ParamPoint& a = params[k];
    Chart ch;
    if (!param->chart_for(&a, 1, &ch)) {
      ++chart_fail;
      continue;
    }
    Vec2 q;
    ParamPoint back;
    REQUIRE(param->to_plane(ch, a, &q));
    REQUIRE(param->from_plane(ch, q, &back));
    Vec3 xa, xb;
    param->evaluate(a, nullptr, &xa);
    param->evaluate(back, nullptr, &xb);
    if (norm(xa - xb) > 1e-9 * diag) ++trip_fail;
    // Midpoint with itself is itself, at distance 0.
    ParamPoint m;
    double dist = -1;
    REQUIRE(param->midpoint(a, a, &m, &dist));
    CHECK(dist <= 1e-12 * diag);
    param->evaluate(m, nullptr, &xb);
    if (norm(xa - xb) > 1e-9 * diag) ++mid_fail;
  }
  CHECK(chart_fail == 0);
  CHECK(trip_fail == 0);
  CHECK(mid_fail == 0);
  // Symmetric midpoints of nearby points (both ends of short input edges).
  size_t asym = 0, nomid = 0, tried = 0;
  for (size_t t = 0; t < input.triangles.size(); t += 7) {
    ++tried;
    const ParamPoint& a = vp[input.triangles[t][0]];
    const ParamPoint& b = vp[input.triangles[t][1]];
    ParamPoint m1, m2;
    double d1, d2;
    if (!param->midpoint(a, b, &m1, &d1) || !param->midpoint(b, a, &m2, &d2)) {
      ++nomid;
      continue;
    }
    Vec3 x1, x2;
    param->evaluate(m1, nullptr, &x1);
    param->evaluate(m2, nullptr, &x2);
    if (norm(x1 - x2) > 1e-9 * diag || std::fabs(d1 - d2) > 1e-12 * diag) ++asym;
    CHECK(d1 > 0);
  }
  MESSAGE(name << ": vertex misses " << vertex_misses << ", evaluate(invert) misses " << misses << " (worst "
                << worst / diag << " of the diagonal), chart trips " << trip_fail << ", self midpoints " << mid_fail
                << ", midpoint failures " << nomid << ", asymmetric " << asym);
  // On the big scans a few input edges (horse: 4-8 of 291k, before and after the stretch
  // relaxation) have a midpoint outside every chart holding both ends (a fan cut between
  // them); the same allowance as for overlaps. None elsewhere.
  CHECK(double(nomid) <= allowed_overlap * double(tried));
  CHECK(asym == 0);

  // Const methods from two threads at once give the same answers as one thread.
  std::vector<Vec3> serial(params.size()), a(params.size()), b(params.size());
  for (size_t k = 0; k < params.size(); ++k) param->evaluate(params[k], nullptr, &serial[k]);
  std::thread t1([&] {
    for (size_t k = 0; k < params.size(); ++k) param->evaluate(params[k], nullptr, &a[k]);
  });
  std::thread t2([&] {
    for (size_t k = params.size(); k-- > 0;) param->evaluate(params[k], nullptr, &b[k]);
  });
  t1.join();
  t2.join();
  size_t differ = 0;
  for (size_t k = 0; k < params.size(); ++k) differ += !(serial[k] == a[k]) || !(serial[k] == b[k]);
  CHECK(differ == 0);
}

bool load(const std::string& path, Mesh& m) {
  std::ifstream probe(path);
  if (!probe) return false;
  std::string err;
  if (!read_mesh(path, m, err)) {
    FAIL(err);
    return false;
  }
  ValidationReport rep;
  REQUIRE(validate_mesh(path, m, ValidationOptions{}, rep, err));
  return true;
}

}  // namespace

TEST_CASE("maps parameterization of generated shapes keeps every invariant") {
  check_parameterization("icosphere(4)", icosphere(4));
  check_parameterization("torus", torus(1.0, 0.35, 48, 24));
  check_parameterization("grid", grid(30, 20, 1.5, 1.0));
  check_parameterization("cube(8)", cube(1.0, 8));
}

TEST_CASE("maps parameterization of several components keeps each one") {
  // A sphere and a torus side by side: chi = 2 + 0, one mesh.
  Mesh m = icosphere(3);
  const Mesh t = torus(1.0, 0.3, 32, 16);
  const uint32_t off = uint32_t(m.positions.size());
  for (const Vec3& p : t.positions) m.positions.push_back(p + Vec3{4, 0, 0});
  for (const Tri& f : t.triangles) m.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  check_parameterization("sphere + torus", m);
  std::string err;
  auto p = build_maps_parameterization(m, ParamOptions{}, err);
  REQUIRE(p);
  // No base face mixes the components.
  for (const Tri& f : p->base().triangles) {
    int in_sphere = 0;
    for (uint32_t b : f) in_sphere += p->base_vertex_origin()[b] < off;
    CHECK((in_sphere == 0 || in_sphere == 3));
  }
}

TEST_CASE("maps parameterization keeps boundary vertices on the base boundary") {
  const Mesh m = grid(24, 16, 2.0, 1.0);
  std::string err;
  auto p = build_maps_parameterization(m, ParamOptions{}, err);
  REQUIRE(p);
  // The four grid corners are boundary corners (the boundary turns 90 degrees there).
  size_t corners = 0;
  for (const Vec3& x : p->base().positions)
    corners += (x.x == 0 || x.x == 2.0) && (x.y == 0 || x.y == 1.0);
  CHECK(corners == 4);
  // A boundary input vertex lies on a base edge that is a boundary edge of the base.
  const Mesh& base = p->base();
  auto is_base_boundary_edge = [&](uint32_t a, uint32_t b) {
    int n = 0;
    for (const Tri& f : base.triangles)
      for (int e = 0; e < 3; ++e) n += (f[e] == a && f[(e + 1) % 3] == b) || (f[e] == b && f[(e + 1) % 3] == a);
    return n == 1;
  };
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3 x = m.positions[i];
    if (!(x.x == 0 || x.x == 2.0 || x.y == 0 || x.y == 1.0)) continue;
    const ParamPoint& q = p->vertex_params()[i];
    const Tri& f = base.triangles[q.face];
    bool on_boundary = false;
    for (int k = 0; k < 3; ++k)
      if (q.b[k] == 0 && is_base_boundary_edge(f[(k + 1) % 3], f[(k + 2) % 3])) on_boundary = true;
    for (int k = 0; k < 3; ++k)
      if (q.b[k] == 1) on_boundary = true;  // a base vertex
    CHECK(on_boundary);
  }
}

TEST_CASE("maps parameterization honours the target base size") {
  ParamOptions opt;
  opt.target_base_vertices = 200;
  std::string err;
  auto p = build_maps_parameterization(icosphere(4), opt, err);
  REQUIRE(p);
  CHECK(p->stats().base_vertices == 200);
  CHECK(p->stats().folds == 0);
}

TEST_CASE("maps parameterization of a cube keeps its corners and edges") {
  const Mesh m = cube(2.0, 6);
  std::string err;
  auto p = build_maps_parameterization(m, ParamOptions{}, err);
  REQUIRE(p);
  // The 8 corners are feature corners: never removed.
  size_t corners = 0;
  for (const Vec3& x : p->base().positions)
    corners += std::fabs(std::fabs(x.x) - 1) < 1e-12 && std::fabs(std::fabs(x.y) - 1) < 1e-12 &&
               std::fabs(std::fabs(x.z) - 1) < 1e-12;
  CHECK(corners == 8);
  // Every input vertex on a cube edge maps onto a base edge (a zero barycentric).
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3 x = m.positions[i];
    const int on = (std::fabs(std::fabs(x.x) - 1) < 1e-12) + (std::fabs(std::fabs(x.y) - 1) < 1e-12) +
                   (std::fabs(std::fabs(x.z) - 1) < 1e-12);
    if (on < 2) continue;
    const ParamPoint& q = p->vertex_params()[i];
    CHECK(std::min({q.b[0], q.b[1], q.b[2]}) == 0.0);
  }
}

TEST_CASE("maps parameterization rejects an empty mesh with a reason") {
  std::string err;
  auto p = build_maps_parameterization(Mesh{}, ParamOptions{}, err);
  CHECK(!p);
  CHECK(!err.empty());
}

TEST_CASE("maps parameterization of the small corpus meshes") {
  for (const char* name : {"spot.obj", "fandisk.obj", "fertility.off"}) {
    Mesh m;
    if (!load(std::string(NMSH_CORPUS_DIR) + "/" + name, m)) {
      FAIL_CHECK("corpus mesh missing or unreadable: " << name << " (no silent skips)");
      continue;
    }
    check_parameterization(name, m);
  }
}

TEST_CASE("maps parameterization of the shared corpus meshes") {
  for (const char* name :
       {"rocker-arm.obj", "camelhead.off", "bunny70k.ply", "armadillo.obj", "horse.ply", "igea.ply"}) {
    Mesh m;
    if (!load(std::string(NMSH_SHARED_CORPUS_DIR) + "/" + name, m)) {
      FAIL_CHECK("corpus mesh missing or unreadable: " << name << " (no silent skips)");
      continue;
    }
    check_parameterization(name, m, ParamOptions{}, 2000, 5e-4);
  }
}

TEST_CASE("maps parameterization without diagnostics is the same map, minus the report's figures") {
  const Mesh m = torus(1.0, 0.35, 48, 20);
  ParamOptions full, lean;
  lean.diagnostics = false;
  std::string err;
  auto a = build_maps_parameterization(m, full, err);
  REQUIRE_MESSAGE(a, err);
  auto b = build_maps_parameterization(m, lean, err);
  REQUIRE_MESSAGE(b, err);
  REQUIRE(a->vertex_params().size() == b->vertex_params().size());
  for (size_t i = 0; i < a->vertex_params().size(); ++i) {
    CHECK(a->vertex_params()[i].face == b->vertex_params()[i].face);
    CHECK(a->vertex_params()[i].b == b->vertex_params()[i].b);
  }
  CHECK(a->base().triangles == b->base().triangles);
  // The stretch after smoothing drives the stretch retry: always measured.
  CHECK(b->stats().stretch_linf_median == a->stats().stretch_linf_median);
  CHECK(a->stats().distortion_median > 0);
  CHECK(b->stats().distortion_median == 0);
  CHECK(b->stats().distortion_median_before == 0);
}
