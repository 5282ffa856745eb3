// Feature curves: a walk along the input's boundary or creases to the plane normal to a
// coarse edge, and the remesh that places boundary and crease vertices there (their
// tangential coefficient zero, a straight crease's vertices coded as scalars).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "codec/geometry/distance.h"
#include "codec/mesh/generators.h"
#include "codec/param/parameterization.h"
#include "codec/remesh/feature_curves.h"
#include "codec/remesh/pierce.h"
#include "codec/remesh/remesher.h"
#include "common/mesh_io.h"
#include "format/refine.h"

using namespace nmsh;

namespace {

// The surface point on grid(4, 4)'s bottom boundary (y = 0) at x.
SurfacePoint on_bottom_edge(const Mesh& g, double x) {
  for (uint32_t t = 0; t < g.triangles.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const Vec3 &p = g.positions[g.triangles[t][i]], &q = g.positions[g.triangles[t][(i + 1) % 3]];
      if (p.y != 0 || q.y != 0 || std::min(p.x, q.x) > x || std::max(p.x, q.x) < x) continue;
      SurfacePoint s;
      s.face = t;
      s.b = {0, 0, 0};
      const double l = (x - p.x) / (q.x - p.x);
      s.b[i] = 1 - l;
      s.b[(i + 1) % 3] = l;
      return s;
    }
  FAIL("no bottom edge at x");
  return {};
}

Vec3 position_of(const Mesh& m, const SurfacePoint& s) {
  const Tri& t = m.triangles[s.face];
  return m.positions[t[0]] * s.b[0] + m.positions[t[1]] * s.b[1] + m.positions[t[2]] * s.b[2];
}

}  // namespace

TEST_CASE("a walk along a boundary stops where it crosses the plane, and nowhere else") {
  const Mesh g = grid(4, 4);  // [0,1]^2, boundary edges 0.25 long
  const FeatureCurves curves(g, 0.0);
  SurfacePoint hit;
  Vec3 at;
  // From x = 0.13 to the plane x = 0.71, three edges along: on the bottom edge, at 0.71.
  REQUIRE(curves.cross_plane(on_bottom_edge(g, 0.13), Vec3{0.71, 0.5, 0}, Vec3{1, 0, 0}, 1.0, &hit, &at));
  CHECK(at.x == doctest::Approx(0.71));
  CHECK(at.y == doctest::Approx(0.0));
  const Vec3 p = position_of(g, hit);  // the barycentrics say the same point
  CHECK(p.x == doctest::Approx(0.71));
  CHECK(p.y == doctest::Approx(0.0));
  // Backwards (the plane behind the start) works the same way.
  REQUIRE(curves.cross_plane(on_bottom_edge(g, 0.9), Vec3{0.3, 0, 0}, Vec3{1, 0, 0}, 1.0, &hit, &at));
  CHECK(at.x == doctest::Approx(0.3));
  // Past the corner (1, 0) the curve runs along x = 1, parallel to the plane x = 1.5:
  // the walk stops approaching and finds nothing.
  CHECK_FALSE(curves.cross_plane(on_bottom_edge(g, 0.6), Vec3{1.5, 0, 0}, Vec3{1, 0, 0}, 10.0, &hit, &at));
  // Around the corner to a plane the side crosses (y = 0.4), if the arc allows it.
  REQUIRE(curves.cross_plane(on_bottom_edge(g, 0.6), Vec3{1, 0.4, 0}, Vec3{0.6, 0.8, 0}, 10.0, &hit, &at));
  CHECK(at.x == doctest::Approx(1.0));
  CHECK(dot(at - Vec3{1, 0.4, 0}, Vec3{0.6, 0.8, 0}) == doctest::Approx(0.0));
  CHECK_FALSE(curves.cross_plane(on_bottom_edge(g, 0.6), Vec3{1, 0.4, 0}, Vec3{0.6, 0.8, 0}, 0.5, &hit, &at));
  // An interior point is on no feature edge.
  SurfacePoint inside;
  inside.face = 5;
  inside.b = {0.3, 0.3, 0.4};
  CHECK_FALSE(curves.cross_plane(inside, Vec3{0.5, 0.5, 0}, Vec3{1, 0, 0}, 1.0, &hit, &at));
}

TEST_CASE("a walk along a crease stops at a corner where three creases meet") {
  const Mesh c = cube(2.0, 4);  // [-1,1]^3, every cube edge a crease
  const FeatureCurves curves(c, 60);
  const FeatureCurves boundary_only(c, 0.0);
  // A point on the cube edge y = -1, z = -1 (x in [-1, 1]).
  SurfacePoint s;
  bool found = false;
  for (uint32_t t = 0; t < c.triangles.size() && !found; ++t)
    for (int i = 0; i < 3 && !found; ++i) {
      const Vec3 &p = c.positions[c.triangles[t][i]], &q = c.positions[c.triangles[t][(i + 1) % 3]];
      if (p.y == -1 && q.y == -1 && p.z == -1 && q.z == -1 && std::min(p.x, q.x) <= -0.7 && std::max(p.x, q.x) >= -0.7) {
        s.face = t;
        s.b = {0, 0, 0};
        const double l = (-0.7 - p.x) / (q.x - p.x);
        s.b[i] = 1 - l;
        s.b[(i + 1) % 3] = l;
        found = true;
      }
    }
  REQUIRE(found);
  SurfacePoint hit;
  Vec3 at;
  REQUIRE(curves.cross_plane(s, Vec3{0.35, 0, 0}, Vec3{1, 0, 0}, 3.0, &hit, &at));
  CHECK(at.x == doctest::Approx(0.35));
  CHECK(at.y == doctest::Approx(-1.0));
  CHECK(at.z == doctest::Approx(-1.0));
  // The corner (1, -1, -1) joins three creases: the walk does not guess which to follow.
  CHECK_FALSE(curves.cross_plane(s, Vec3{1, 0.5, 0}, Vec3{0, 1, 0}, 10.0, &hit, &at));
  // Without creases the cube has no feature curve at all.
  CHECK_FALSE(boundary_only.cross_plane(s, Vec3{0.35, 0, 0}, Vec3{1, 0, 0}, 3.0, &hit, &at));
}

namespace {

// A mesh of the project's corpus.
Mesh corpus_mesh(const char* name) {
  Mesh m;
  std::string err;
  REQUIRE_MESSAGE(read_mesh(std::string(NMSH_CORPUS_DIR) + "/" + name, m, err), err);
  return m;
}

// The remesh of m at `levels` and `step`; by default nmenc's (VNM on the finest level).
struct Remeshed {
  std::unique_ptr<Parameterization> param;
  std::unique_ptr<TriangleBVH> bvh;
  RemeshOptions opt;
  RemeshResult res;
  Remeshed(const Mesh& m, int levels, double step, RemeshMethod method = RemeshMethod::VNM, int vnm_levels = 1) {
    std::string err;
    ParamOptions po;
    param = build_maps_parameterization(m, po, err);
    REQUIRE_MESSAGE(param, err);
    bvh = std::make_unique<TriangleBVH>(param->input());
    opt.method = method;
    opt.vnm_levels = vnm_levels;
    opt.levels = levels;
    opt.step = step;
    REQUIRE_MESSAGE(remesh(*param, *bvh, opt, &res, &err), err);
  }
};

// A bumpy spherical cap: the part of an icosphere below z = 0.45, a jagged boundary loop.
Mesh bumpy_cap() {
  const Mesh s = icosphere(4);
  Mesh out;
  std::vector<uint32_t> remap(s.positions.size(), ~0u);
  for (const Tri& t : s.triangles) {
    bool keep = true;
    for (uint32_t w : t) keep = keep && s.positions[w].z < 0.45;
    if (!keep) continue;
    Tri n;
    for (int k = 0; k < 3; ++k) {
      uint32_t& r = remap[t[k]];
      if (r == ~0u) {
        const Vec3& p = s.positions[t[k]];
        r = uint32_t(out.positions.size());
        out.positions.push_back(p * (1 + 0.05 * std::sin(5 * p.x) * std::cos(4 * p.y)));
      }
      n[k] = r;
    }
    out.triangles.push_back(n);
  }
  return out;
}

// Distance from x to the input's boundary polyline.
double to_boundary(const Mesh& m, const std::vector<std::pair<uint32_t, uint32_t>>& edges, const Vec3& x) {
  double best = 1e300;
  for (const auto& [a, b] : edges) {
    const Vec3 p = m.positions[a], d = m.positions[b] - p;
    const double l = std::clamp(dot(x - p, d) / dot(d, d), 0.0, 1.0);
    best = std::min(best, norm(x - (p + d * l)));
  }
  return best;
}

}  // namespace

TEST_CASE("boundary vertices sit where the boundary crosses their edge's normal plane: no tangential coefficient") {
  const Mesh cap = bumpy_cap();
  const Remeshed r(cap, 4, 1e-5);
  const RemeshResult& res = r.res;
  std::string err;

  std::vector<std::pair<uint32_t, uint32_t>> input_boundary;
  {
    std::map<std::pair<uint32_t, uint32_t>, int> count;
    for (const Tri& t : cap.triangles)
      for (int k = 0; k < 3; ++k) ++count[std::minmax(t[k], t[(k + 1) % 3])];
    for (const auto& [e, n] : count)
      if (n == 1) input_boundary.push_back(e);
  }
  REQUIRE(input_boundary.size() > 20);

  LevelTopology topo;
  REQUIRE(build_base_topology(res.pyramid.base.triangles, uint32_t(res.pyramid.base.grid.size()), &topo, &err));
  size_t boundary_odd = 0, on_plane = 0;
  for (size_t l = 0; l < res.pyramid.levels.size(); ++l) {
    const QuantizedLevel& q = res.pyramid.levels[l];
    const Mesh& fine = res.levels[l + 1];
    CHECK(res.stats[l].curve_edges > 0);
    CHECK(res.stats[l].on_curve == res.stats[l].curve_edges);  // a smooth loop: every walk finds its crossing
    for (uint32_t e = 0; e < topo.edge_count(); ++e) {
      if (topo.edge_faces[e][1] != kNoFace) continue;
      ++boundary_odd;
      // The vertex is on the input's boundary (up to the quantization of its coefficients)...
      CHECK(to_boundary(cap, input_boundary, fine.positions[topo.vertex_count + e]) < 1e-4);
      // ...and its coefficient has no component along the edge.
      const int32_t tangential = q.non_normal[e] ? q.odd_vector[e][1] : 0;
      on_plane += tangential == 0;
    }
    LevelTopology next;
    refine_topology(topo, &next);
    topo = std::move(next);
  }
  CHECK(boundary_odd > 50);
  CHECK(on_plane == boundary_odd);
}

TEST_CASE("a cube's straight creases: every crease vertex is a scalar, none is non-normal") {
  const Mesh c = cube(2.0, 6);
  const Remeshed r(c, 3, 1e-5);
  size_t curve_edges = 0, on_curve = 0, non_normal = 0;
  for (const RemeshLevelStats& st : r.res.stats) {
    curve_edges += st.curve_edges;
    on_curve += st.on_curve;
    non_normal += st.non_normal;
  }
  MESSAGE("crease edges " << curve_edges << ", on the curve " << on_curve << ", non-normal " << non_normal);
  REQUIRE(curve_edges > 0);
  CHECK(on_curve == curve_edges);
  CHECK(non_normal == 0);
}

TEST_CASE("at a VNM level every odd vertex off the feature curves is on its normal line") {
  // spot: some pierce points miss the aperture or would fold the domain, and fall back to
  // their midpoints, at every level.
  const Mesh m = corpus_mesh("spot.obj");
  DistanceOptions dopt;
  dopt.samples = 100000;
  const DistanceReference ref(m, dopt);
  const Remeshed vnm(m, 3, 1e-6 * ref.diagonal());
  const RemeshResult& res = vnm.res;
  size_t fell_back = 0;
  for (size_t l = 0; l + 1 < res.stats.size(); ++l) fell_back += res.stats[l].non_normal;
  const RemeshLevelStats& finest = res.stats.back();
  MESSAGE("interpolating levels: " << fell_back << " non-normal; finest: " << finest.untangled << " reverted, "
                                   << finest.on_line << " started on their line, " << finest.left_line
                                   << " put back off it, " << finest.non_normal << " non-normal, "
                                   << finest.curve_edges << " on creases");
  CHECK(fell_back > 0);  // the shape does make pierce points fall back...
  CHECK(finest.untangled > finest.curve_edges);
  // ...and on the VNM level they stay on their lines: the only vectors left are crease
  // vertices (their curve leaves the normal plane's line) and the few whose line stays
  // off the input by more than the fit's bound allows (fit_bound.h)
  CHECK(finest.on_line > 0);
  CHECK(finest.left_line < finest.on_line);  // most keep their line
  CHECK(finest.non_normal <= finest.curve_edges + finest.left_line);
  // The fit is no worse for it than interpolating R at every level.
  const Remeshed inm(m, 3, 1e-6 * ref.diagonal(), RemeshMethod::INM);
  CHECK(ref.measure(res.levels.back()).psnr >= ref.measure(inm.res.levels.back()).psnr);
}

TEST_CASE("the paper's VNM on every level: the lines for all only on the finest, the fit still beats INM (fandisk)") {
  // Started on its line at a coarser VNM level, a fallback vertex's finer levels pierce
  // from a position its parameter does not describe: fandisk's finest RMS grew 13x INM's.
  const Mesh m = corpus_mesh("fandisk.obj");
  DistanceOptions dopt;
  dopt.samples = 100000;
  const DistanceReference ref(m, dopt);
  Remeshed vnm(m, 4, 1e-6 * ref.diagonal(), RemeshMethod::VNM, 0);
  const Remeshed inm(m, 4, 1e-6 * ref.diagonal(), RemeshMethod::INM);
  for (size_t l = 0; l + 1 < vnm.res.stats.size(); ++l) CHECK(vnm.res.stats[l].on_line == 0);
  CHECK(vnm.res.stats.back().on_line > 0);
  CHECK(ref.measure(vnm.res.levels.back()).rms < ref.measure(inm.res.levels.back()).rms);
}
