// Generated hard shapes through the whole remeshing stage: thin plates and tubes, sharp
// creases, slivers and needles, many holes, many components, genus 8. On each:
// the MAPS parameterization has no folded and no chartless triangle (by construction,
// maps_parameterization.cpp), the remesh is closed where the input is, and at a fine step
// the error does not grow as levels are added (PSNR non-decreasing in the level count,
// for the default method of nmenc: VNM on the finest level).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "codec/geometry/bvh.h"
#include "codec/geometry/distance.h"
#include "codec/mesh/generators.h"
#include "codec/mesh/validate.h"
#include "codec/param/parameterization.h"
#include "codec/remesh/remesher.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

Mesh scaled(Mesh m, Vec3 s, Vec3 t = {0, 0, 0}) {
  for (Vec3& p : m.positions) p = Vec3{p.x * s.x + t.x, p.y * s.y + t.y, p.z * s.z + t.z};
  return m;
}

Mesh merged(const std::vector<Mesh>& parts) {
  Mesh out;
  for (const Mesh& m : parts) {
    const uint32_t o = uint32_t(out.positions.size());
    out.positions.insert(out.positions.end(), m.positions.begin(), m.positions.end());
    for (const Tri& t : m.triangles) out.triangles.push_back({t[0] + o, t[1] + o, t[2] + o});
  }
  return out;
}

// An icosphere with `holes` holes: the faces around randomly chosen, well separated
// vertices are removed (each hole a loop of 5-6 edges).
Mesh sphere_with_holes(int subdivisions, int holes, uint32_t seed) {
  Mesh m = icosphere(subdivisions);
  std::vector<std::vector<uint32_t>> vf(m.positions.size());
  for (uint32_t f = 0; f < m.triangles.size(); ++f)
    for (uint32_t w : m.triangles[f]) vf[w].push_back(f);
  std::mt19937 rng(seed);
  std::vector<uint8_t> blocked(m.positions.size(), 0), drop(m.triangles.size(), 0);
  int made = 0;
  for (int tries = 0; made < holes && tries < 100000; ++tries) {
    const uint32_t v = rng() % m.positions.size();
    if (blocked[v]) continue;
    // Block the 2-ring so that holes stay apart (each hole's boundary a simple loop).
    std::vector<uint32_t> ring{v};
    for (int r = 0; r < 2; ++r) {
      std::vector<uint32_t> next;
      for (uint32_t w : ring)
        for (uint32_t f : vf[w])
          for (uint32_t x : m.triangles[f]) next.push_back(x);
      ring.insert(ring.end(), next.begin(), next.end());
    }
    bool clear = true;
    for (uint32_t w : ring) clear = clear && !blocked[w];
    if (!clear) continue;
    for (uint32_t w : ring) blocked[w] = 1;
    for (uint32_t f : vf[v]) drop[f] = 1;
    ++made;
  }
  Mesh out;
  std::vector<uint32_t> remap(m.positions.size(), UINT32_MAX);
  for (uint32_t f = 0; f < m.triangles.size(); ++f) {
    if (drop[f]) continue;
    Tri t = m.triangles[f];
    for (uint32_t& w : t) {
      if (remap[w] == UINT32_MAX) remap[w] = uint32_t(out.positions.size()), out.positions.push_back(m.positions[w]);
      w = remap[w];
    }
    out.triangles.push_back(t);
  }
  return out;
}

// A plate with g square through-holes in a row (genus g): a grid of cells, the hole cells
// left out on both faces and joined by walls.
Mesh plate_with_holes(int g) {
  const int nx = 2 * g + 1, ny = 3;
  const double thick = 0.2;
  Mesh m;
  std::map<std::array<int, 3>, uint32_t> index;
  auto vert = [&](int i, int j, int k) {
    const std::array<int, 3> key{i, j, k};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const uint32_t id = uint32_t(m.positions.size());
    m.positions.push_back(Vec3{double(i), double(j), k * thick});
    index[key] = id;
    return id;
  };
  auto quad = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d) {  // CCW seen from outside
    m.triangles.push_back({a, b, c});
    m.triangles.push_back({a, c, d});
  };
  auto hole = [&](int i, int j) { return j == 1 && i % 2 == 1; };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (hole(i, j)) continue;
      quad(vert(i, j, 1), vert(i + 1, j, 1), vert(i + 1, j + 1, 1), vert(i, j + 1, 1));  // top
      quad(vert(i, j, 0), vert(i, j + 1, 0), vert(i + 1, j + 1, 0), vert(i + 1, j, 0));  // bottom
      // Walls where a cell side faces the outside or a hole.
      auto outside = [&](int a, int b) { return a < 0 || b < 0 || a >= nx || b >= ny || hole(a, b); };
      if (outside(i, j - 1)) quad(vert(i, j, 0), vert(i + 1, j, 0), vert(i + 1, j, 1), vert(i, j, 1));
      if (outside(i, j + 1)) quad(vert(i + 1, j + 1, 0), vert(i, j + 1, 0), vert(i, j + 1, 1), vert(i + 1, j + 1, 1));
      if (outside(i - 1, j)) quad(vert(i, j + 1, 0), vert(i, j, 0), vert(i, j, 1), vert(i, j + 1, 1));
      if (outside(i + 1, j)) quad(vert(i + 1, j, 0), vert(i + 1, j + 1, 0), vert(i + 1, j + 1, 1), vert(i + 1, j, 1));
    }
  // Refine 1-to-4 twice so there is something to simplify.
  for (int r = 0; r < 2; ++r) {
    Mesh f;
    f.positions = m.positions;
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const uint32_t id = uint32_t(f.positions.size());
      f.positions.push_back((m.positions[a] + m.positions[b]) * 0.5);
      mid[key] = id;
      return id;
    };
    for (const Tri& t : m.triangles) {
      const uint32_t a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      f.triangles.push_back({t[0], a, c});
      f.triangles.push_back({a, t[1], b});
      f.triangles.push_back({c, b, t[2]});
      f.triangles.push_back({a, b, c});
    }
    m = std::move(f);
  }
  return m;
}

size_t boundary_edges(const Mesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> count;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++count[std::minmax(t[k], t[(k + 1) % 3])];
  size_t b = 0;
  for (const auto& [e, c] : count) b += c == 1;
  return b;
}

struct Case {
  const char* name;
  Mesh mesh;
};

// Returns the finest-level PSNR at each level count from 3 to max_levels (index 0 = 3).
std::vector<double> check_shape(const Case& c, int max_levels, int min_levels = 2, double tolerance = 0.25) {
  const std::string name = c.name;
  CAPTURE(name);
  Mesh mesh = c.mesh;
  ValidationReport vrep;
  std::string err;
  REQUIRE_MESSAGE(validate_mesh(c.name, mesh, ValidationOptions{}, vrep, err), err);
  const bool closed = vrep.boundary_loops == 0;

  ParamOptions po;
  auto param = build_maps_parameterization(mesh, po, err);
  REQUIRE_MESSAGE(param, err);
  CHECK(param->stats().folds == 0);
  CHECK(param->stats().no_chart_triangles == 0);
  CHECK(param->stats().unmapped_vertices == 0);

  const TriangleBVH bvh(param->input());
  DistanceOptions dopt;
  dopt.samples = 100000;
  const DistanceReference ref(param->input(), dopt);
  double previous = -1e300;
  std::vector<double> out;
  for (int levels = min_levels; levels <= max_levels; ++levels) {
    CAPTURE(levels);
    RemeshOptions opt;
    opt.method = RemeshMethod::VNM;
    opt.vnm_levels = 1;
    opt.levels = levels;
    opt.step = 1e-6 * ref.diagonal();
    RemeshResult res;
    REQUIRE_MESSAGE(remesh(*param, bvh, opt, &res, &err), err);
    const Mesh& fine = res.levels.back();
    if (closed) CHECK(boundary_edges(fine) == 0);
    const double psnr = ref.measure(fine).psnr;
    MESSAGE(name << ": " << levels << " levels, base " << param->base().positions.size() << ", PSNR " << psnr);
    // Non-decreasing, up to sampling noise; above kExactPsnr the remesh is the input up to
    // the 1e-6 quantization step (a piecewise-planar shape with its creases kept), and the
    // value only wiggles with the quantization.
    constexpr double kExactPsnr = 120;
    CHECK((psnr >= previous - tolerance || std::min(psnr, previous) > kExactPsnr));
    previous = psnr;
    out.push_back(psnr);
  }
  return out;
}

Mesh read_corpus(const std::string& name) {
  Mesh m;
  std::string err;
  REQUIRE_MESSAGE(read_mesh(std::string(NMSH_CORPUS_DIR) + "/" + name, m, err), err);
  return m;
}

}  // namespace

TEST_CASE("hard shapes: thin plate, thin tube, crease block, needles") {
  check_shape({"thin plate", scaled(cube(1.0, 8), {1, 1, 0.02})}, 4);
  check_shape({"thin tube", torus(1.0, 0.04, 96, 8)}, 4);
  check_shape({"crease block", scaled(cube(1.0, 6), {2, 1, 0.5})}, 4);
  check_shape({"needles and slivers", torus(1.0, 0.3, 160, 5)}, 4);
  // Poles of valence 256, as in a modelling tool's UV sphere: refused as "non-manifold"
  // while the simplifier's vertex rings were capped at 64 faces.
  check_shape({"UV sphere with valence-256 poles", uv_sphere(256, 24)}, 4);
}

TEST_CASE("hard shapes: 200 holes, 50 components, genus 8") {
  check_shape({"sphere with 200 holes", sphere_with_holes(5, 200, 7)}, 3);
  std::vector<Mesh> parts;
  for (int i = 0; i < 50; ++i) parts.push_back(scaled(icosphere(2), {0.3, 0.3, 0.3}, {double(i % 10), double(i / 10), 0}));
  check_shape({"50 components", merged(parts)}, 3);
  check_shape({"plate of genus 8", plate_with_holes(8)}, 3);
}

// The real files that failed at commit 0fb0804 (corpus/SOURCES.md): folds, a capped or
// falling PSNR, a refused non-manifold vertex. At a fine step (nmenc -q 95) and 3/4/5
// levels they now encode without a fold, with PSNR non-decreasing and >= 70 dB at 5 levels.
// elephant-with-holes fell at its fifth level until fan charts around its hole corners
// (faces turning 373 degrees) were made injective (base_charts.h, kMaxFanSpan).
TEST_CASE("robustness files: cow, bones, rotor_small, sphereWithHole, elephant-with-holes") {
  for (const char* name : {"cow.off", "bones.off", "rotor_small.off", "sphereWithHole.stl", "elephant-with-holes.off"}) {
    const std::vector<double> psnr = check_shape({name, read_corpus(name)}, 5, 3);
    REQUIRE(psnr.size() == 3);
    CHECK(psnr.back() >= 70);
  }
}

// Creases (RemeshOptions::crease_angle_deg): the parameterization keeps fandisk's sharp
// edges on base edges; the remesher keeps the odd vertices along them on the crease at
// every level, instead of letting pierce points round it. Measured at 4 levels, step 1e-5
// of the diagonal, without -> with: 66.8 -> 80.0 dB, Hausdorff 0.77 -> 0.35 % of the diagonal.
TEST_CASE("creases: fandisk keeps its sharp edges at every level") {
  const Mesh mesh = read_corpus("fandisk.obj");
  std::string err;
  auto param = build_maps_parameterization(mesh, ParamOptions{}, err);
  REQUIRE_MESSAGE(param, err);
  const TriangleBVH bvh(param->input());
  DistanceOptions dopt;
  dopt.samples = 100000;
  const DistanceReference ref(param->input(), dopt);
  double psnr[2], hausdorff[2];
  for (int on = 0; on < 2; ++on) {
    RemeshOptions opt;
    opt.vnm_levels = 1;
    opt.levels = 4;
    opt.step = 1e-5 * ref.diagonal();
    opt.crease_angle_deg = on ? 60 : 0;
    RemeshResult res;
    REQUIRE_MESSAGE(remesh(*param, bvh, opt, &res, &err), err);
    const DistanceReport d = ref.measure(res.levels.back());
    psnr[on] = d.psnr;
    hausdorff[on] = d.hausdorff;
  }
  MESSAGE("fandisk 4 levels: PSNR " << psnr[0] << " -> " << psnr[1] << " dB, Hausdorff " << hausdorff[0] << " -> "
                                    << hausdorff[1]);
  CHECK(psnr[1] > psnr[0] + 5);
  CHECK(hausdorff[1] < 0.6 * hausdorff[0]);
}
