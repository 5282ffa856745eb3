// Version-2 and -3 base coding (format/base_coding.h): the traversal order is a fixed
// point, the writer codes any manifold base in that order and the decoder gives back
// the same triangles and positions, in a few bits per triangle; a base in another
// order, or a version-1 stream with version-2 features, is refused by the writer.
// Version 3: every base position predictor round-trips, the writer's choice is the
// smallest, and a fine mesh codes smaller than in version 2.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include "codec/encode/stream_writer.h"
#include "codec/mesh/generators.h"
#include "common/mesh_io.h"
#include "format/base_coding.h"
#include "format/checksum.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "tests/encode/test_stream_pyramids.h"

using namespace nmsh;

namespace {

// Several components, a boundary, irregular valences, shuffled triangles and vertices.
std::vector<std::pair<std::string, Mesh>> bases() {
  std::vector<std::pair<std::string, Mesh>> out;
  out.push_back({"icosphere-2", icosphere(2)});
  out.push_back({"torus", torus(2, 0.5, 12, 7)});
  out.push_back({"grid", grid(6, 4)});
  out.push_back({"cube", cube(1.0, 3)});
  Mesh two = icosphere(1);
  const Mesh t = torus(3, 1, 8, 5);
  const uint32_t off = uint32_t(two.positions.size());
  for (const Vec3& p : t.positions) two.positions.push_back(p + Vec3{5, 0, 0});
  for (const Tri& f : t.triangles) two.triangles.push_back({f[0] + off, f[1] + off, f[2] + off});
  out.push_back({"two-components", two});
  std::mt19937 rng(7);
  for (auto& [name, m] : std::vector<std::pair<std::string, Mesh>>(out)) {
    Mesh s = m;
    std::vector<uint32_t> perm(s.positions.size());
    for (uint32_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Vec3> p(s.positions.size());
    for (uint32_t i = 0; i < perm.size(); ++i) p[perm[i]] = s.positions[i];
    s.positions = p;
    for (Tri& f : s.triangles) {
      for (uint32_t& v : f) v = perm[v];
      std::rotate(f.begin(), f.begin() + (rng() % 3), f.end());
    }
    std::shuffle(s.triangles.begin(), s.triangles.end(), rng);
    out.push_back({name + "-shuffled", s});
  }
  return out;
}

// The mesh renumbered into the traversal order of format `version`.
Mesh in_traversal_order(const Mesh& m, int version = wire::kVersion) {
  std::vector<uint32_t> order;
  Mesh out;
  REQUIRE(coding::base_traversal_order(m.triangles, uint32_t(m.positions.size()), &out.triangles, &order, version));
  for (uint32_t v : order) out.positions.push_back(m.positions[v]);
  return out;
}

// The mesh on a grid: step 1/1024 from -10, or with `cells`, the bounding box's diagonal / cells.
QuantizedPyramid base_only(const Mesh& m, int cells = 0) {
  QuantizedPyramid P;
  P.base.origin = {-10, -10, -10};
  P.base.step = 1.0 / 1024;
  if (cells > 0) {
    Vec3 lo = m.positions[0], hi = lo;
    for (const Vec3& p : m.positions) lo = vmin(lo, p), hi = vmax(hi, p);
    P.base.origin = {wire::round_to_f32(lo.x), wire::round_to_f32(lo.y), wire::round_to_f32(lo.z)};
    P.base.step = wire::round_to_f32(norm(hi - lo) / cells);
  }
  P.base.triangles = m.triangles;
  for (const Vec3& p : m.positions) {
    const Vec3 g = (p - P.base.origin) / P.base.step;
    P.base.grid.push_back({int32_t(std::lround(g.x)), int32_t(std::lround(g.y)), int32_t(std::lround(g.z))});
  }
  return P;
}

}  // namespace

TEST_CASE("traversal order: a fixed point, and the decoder reproduces it bit for bit") {
  for (auto& [name, mesh] : bases()) {
    const std::string file = name;  // a copy: clang 14 cannot capture a structured binding
    CAPTURE(file);
    std::vector<Tri> ordered;
    std::vector<uint32_t> order;
    REQUIRE(coding::base_traversal_order(mesh.triangles, uint32_t(mesh.positions.size()), &ordered, &order, wire::kVersion));
    REQUIRE(ordered.size() == mesh.triangles.size());
    // A renumbering of the same triangles (same corner cycles).
    std::vector<std::array<uint32_t, 3>> a, b;
    auto canon = [](Tri t) {
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
      return std::array<uint32_t, 3>{t[0], t[1], t[2]};
    };
    for (const Tri& t : mesh.triangles) a.push_back(canon(t));
    for (const Tri& t : ordered) b.push_back(canon(Tri{order[t[0]], order[t[1]], order[t[2]]}));
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
    std::vector<Tri> again;
    std::vector<uint32_t> order2;
    REQUIRE(coding::base_traversal_order(ordered, uint32_t(order.size()), &again, &order2, wire::kVersion));
    CHECK(again == ordered);
    for (uint32_t v = 0; v < order2.size(); ++v) CHECK(order2[v] == v);

    Mesh m;
    m.triangles = ordered;
    for (uint32_t v : order) m.positions.push_back(mesh.positions[v]);
    const QuantizedPyramid P = base_only(m);
    std::vector<uint8_t> bytes;
    StreamStats stats;
    std::string err;
    REQUIRE(write_nmsh(P, StreamMetadata{}, &bytes, &stats, &err));
    QuantizedPyramid D;
    REQUIRE(decode_nmsh_pyramid(bytes.data(), bytes.size(), &D) == NmshError::None);
    CHECK(D.base.triangles == P.base.triangles);
    CHECK(D.base.grid == P.base.grid);
    // Edgebreaker-like cost: about 2 bits per triangle (version 1 needed ~14).
    const double bits = stats.levels[0].coded_bits[int(coding::Stream::BaseConnectivity)];
    CHECK(bits / double(m.triangles.size()) < 4.0);
  }
}

TEST_CASE("the writer refuses a base out of traversal order, and version 2 features in version 1") {
  QuantizedPyramid P = base_only(in_traversal_order(torus(2, 0.5, 10, 6)));
  std::swap(P.base.triangles[3], P.base.triangles[7]);
  std::vector<uint8_t> bytes;
  std::string err;
  CHECK_FALSE(write_nmsh(P, StreamMetadata{}, &bytes, nullptr, &err));
  CHECK(err.find("traversal order") != std::string::npos);
  // The same base in version 1 (move-to-front cache) codes in any order.
  StreamMetadata v1;
  v1.format_version = 1;
  REQUIRE(write_nmsh(P, v1, &bytes, nullptr, &err));
  QuantizedPyramid D;
  REQUIRE(decode_nmsh_pyramid(bytes.data(), bytes.size(), &D) == NmshError::None);
  CHECK(D.base.triangles == P.base.triangles);
  CHECK(bytes[4] == 1);
  StreamMetadata unknown;
  unknown.format_version = wire::kVersion + 1;
  CHECK_FALSE(write_nmsh(P, unknown, &bytes, nullptr, &err));
  CHECK(err.find("cannot be written") != std::string::npos);
}

TEST_CASE("version 2 stores steps and origin as binary32: the writer refuses values that would change") {
  QuantizedPyramid P = base_only(in_traversal_order(icosphere(1)));
  P.base.origin.x = 0.1;  // not a binary32 value
  std::vector<uint8_t> bytes;
  std::string err;
  CHECK_FALSE(write_nmsh(P, StreamMetadata{}, &bytes, nullptr, &err));
  CHECK(err.find("binary32") != std::string::npos);
  P.base.origin.x = double(0.1f);
  REQUIRE(write_nmsh(P, StreamMetadata{}, &bytes, nullptr, &err));
  QuantizedPyramid D;
  REQUIRE(decode_nmsh_pyramid(bytes.data(), bytes.size(), &D) == NmshError::None);
  CHECK(D.base.origin.x == P.base.origin.x);
  CHECK(D.base.step == P.base.step);
}

namespace {

struct Coded {
  std::vector<uint8_t> bytes;
  double connectivity_bits = 0, position_bits = 0;
};

Coded code(const QuantizedPyramid& P, int version, int predictor = -1) {
  Coded out;
  StreamMetadata meta;
  meta.format_version = version;
  meta.base_predictor = predictor;
  StreamStats stats;
  std::string err;
  REQUIRE_MESSAGE(write_nmsh(P, meta, &out.bytes, &stats, &err), err);
  out.connectivity_bits = stats.levels[0].coded_bits[int(coding::Stream::BaseConnectivity)];
  out.position_bits = stats.levels[0].coded_bits[int(coding::Stream::BasePositions)];
  return out;
}

// A fine, smooth, irregular base: a bumpy icosphere with jittered vertices.
Mesh fine_bumpy_sphere() {
  Mesh m = icosphere(4);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  for (Vec3& p : m.positions) {
    p = p * (1 + 0.05 * std::sin(5 * p.x) * std::cos(3 * p.y));
    p = p + Vec3{jitter(rng), jitter(rng), jitter(rng)};
  }
  return m;
}

// Two octahedra sharing one vertex: the second component's first triangle has a coded corner.
Mesh pinched_octahedra() {
  Mesh m;
  testing::base_shape(testing::BaseShape::PinchedOctahedra, &m.positions, &m.triangles);
  return m;
}

}  // namespace

TEST_CASE("versions 3 to 5: every base predictor round-trips, and the writer keeps the smallest") {
  std::vector<std::pair<std::string, Mesh>> meshes = bases();
  meshes.push_back({"fine-bumpy-sphere", fine_bumpy_sphere()});
  meshes.push_back({"pinched-octahedra", pinched_octahedra()});
  for (int version : {3, 4, 5})
    for (auto& [name, mesh] : meshes) {
      const std::string file = name;
      CAPTURE(file);
      CAPTURE(version);
      const QuantizedPyramid P = base_only(in_traversal_order(mesh, version));
      const Coded chosen = code(P, version);
      size_t smallest = SIZE_MAX;
      for (uint8_t order = 0; order <= (version >= 5 ? 1 : 0); ++order)
        for (uint8_t mode = 0; mode <= coding::BasePredictor::kChosen; ++mode)
          for (uint8_t damping = 0; damping <= 4; ++damping) {
            CAPTURE(int(order));
            CAPTURE(int(mode));
            CAPTURE(int(damping));
            const Coded c = code(P, version, coding::predictor_byte({damping, mode, order}));
            QuantizedPyramid D;
            REQUIRE(decode_nmsh_pyramid(c.bytes.data(), c.bytes.size(), &D) == NmshError::None);
            CHECK(D.base.triangles == P.base.triangles);
            CHECK(D.base.grid == P.base.grid);
            if (damping >= 2) smallest = std::min(smallest, c.bytes.size());  // the writer's candidates
          }
      CHECK(chosen.bytes.size() == smallest);
    }
}

// The degree order codes a vertex when the most parallelograms predict it; birth order
// gives most vertices only the one they were born across. Measured (positions, best of
// the writer's candidates in each order): fandisk 9.93 -> 8.99 bits per vertex, rotor_small
// 7.90 -> 7.53; on smooth regular meshes little changes (a fine bumpy sphere +0.4 %), and
// there the writer keeps the birth order.
TEST_CASE("version 5: the degree order codes real CAD bases in fewer position bits, and is kept only when smaller") {
  for (const std::string file : {"fandisk.obj", "rotor_small.off", "bumpy sphere"}) {
    CAPTURE(file);
    Mesh mesh;
    if (file == "bumpy sphere") {
      mesh = fine_bumpy_sphere();
    } else {
      std::string err;
      REQUIRE_MESSAGE(read_mesh(std::string(NMSH_CORPUS_DIR) + "/" + file, mesh, err), err);
    }
    const QuantizedPyramid P = base_only(in_traversal_order(mesh, 5), 4096);
    double best[2] = {1e300, 1e300};
    for (uint8_t order = 0; order <= 1; ++order)
      for (uint8_t mode = 0; mode <= coding::BasePredictor::kChosen; ++mode)
        for (uint8_t damping = 2; damping <= 4; ++damping)
          best[order] = std::min(best[order], code(P, 5, coding::predictor_byte({damping, mode, order})).position_bits);
    CAPTURE(best[0]);
    CAPTURE(best[1]);
    if (file != "bumpy sphere") CHECK(best[1] < 0.96 * best[0]);
    const Coded chosen = code(P, 5), v4 = code(base_only(in_traversal_order(mesh, 4), 4096), 4);
    CHECK(chosen.position_bits == doctest::Approx(std::min(best[0], best[1])).epsilon(0.002));
    CHECK(chosen.position_bits <= v4.position_bits + 16);  // never worse than version 4 (byte rounding)
  }
}
// Measured on this mesh: connectivity 2,798 -> 1,105 bits, positions 47,080 -> 34,808.
TEST_CASE("version 3 codes a fine mesh's base smaller than version 2") {
  const Mesh m = fine_bumpy_sphere();
  const Coded v2 = code(base_only(in_traversal_order(m, 2)), 2);
  const Coded v3 = code(base_only(in_traversal_order(m, 3)), 3);
  CAPTURE(v2.connectivity_bits);
  CAPTURE(v3.connectivity_bits);
  CAPTURE(v2.position_bits);
  CAPTURE(v3.position_bits);
  CHECK(v3.connectivity_bits < 0.8 * v2.connectivity_bits);
  CHECK(v3.position_bits < 0.9 * v2.position_bits);
}

// Version 4 changes only the contexts of the connectivity's bits: the same traversal and
// positions, fewer connectivity bits where fans close at valence 6 or boundaries run.
// Measured: bumpy sphere 1,105 -> 381 bits, grid 60 x 40 (boundary) 1,708 -> 1,053,
// torus 48 x 24 1,101 -> 193.
TEST_CASE("version 4 codes the base connectivity in fewer bits than version 3, positions alike") {
  for (auto& [name, mesh] : std::vector<std::pair<std::string, Mesh>>{
           {"fine-bumpy-sphere", fine_bumpy_sphere()}, {"grid", grid(60, 40)}, {"torus", torus(2, 0.5, 48, 24)}}) {
    const std::string file = name;  // clang cannot capture a structured binding
    CAPTURE(file);
    const QuantizedPyramid P3 = base_only(in_traversal_order(mesh, 3)), P4 = base_only(in_traversal_order(mesh, 4));
    CHECK(P3.base.triangles == P4.base.triangles);
    const Coded v3 = code(P3, 3), v4 = code(P4, 4);
    CAPTURE(v3.connectivity_bits);
    CAPTURE(v4.connectivity_bits);
    CHECK(v4.connectivity_bits < 0.7 * v3.connectivity_bits);
    CHECK(v4.position_bits == doctest::Approx(v3.position_bits).epsilon(1e-9));  // sums in another order
    QuantizedPyramid D;
    REQUIRE(decode_nmsh_pyramid(v4.bytes.data(), v4.bytes.size(), &D) == NmshError::None);
    CHECK(D.base.triangles == P4.base.triangles);
    CHECK(D.base.grid == P4.base.grid);
  }
}

TEST_CASE("versions 3 to 6: an undefined base predictor byte is refused by the writer and the decoder") {
  for (int version : {3, 4, 5, 6}) {
    CAPTURE(version);
    const QuantizedPyramid P = base_only(in_traversal_order(torus(2, 0.5, 10, 6), version));
    std::vector<uint8_t> bytes;
    std::string err;
    StreamMetadata meta;
    meta.format_version = version;
    const uint8_t degree = coding::predictor_byte({4, coding::BasePredictor::kChosen, coding::BasePredictor::kDegree});
    meta.base_predictor = 5;  // damping 5
    CHECK_FALSE(write_nmsh(P, meta, &bytes, nullptr, &err));
    CHECK(err.find("base predictor") != std::string::npos);
    meta.base_predictor = degree;  // the order bit exists from version 5 on
    CHECK(write_nmsh(P, meta, &bytes, nullptr, &err) == (version >= 5));
    meta.base_predictor = coding::predictor_byte({4, coding::BasePredictor::kChosen});
    REQUIRE(write_nmsh(P, meta, &bytes, nullptr, &err));
    // The base chunk follows the header chunk; its byte 16 is Base_Predictor.
    const wire::ChunkSpan B = wire::list_chunks(bytes.data(), bytes.size()).at(1);
    REQUIRE(B.frame.type == wire::kBaseChunk);
    std::vector<uint8_t> bad = {uint8_t(5), uint8_t(0x18), uint8_t(0x80), uint8_t(0x40 | 0x10)};
    if (version < 5) bad.push_back(degree);
    for (uint8_t value : bad) {
      CAPTURE(int(value));
      std::vector<uint8_t> b = bytes;
      b[B.payload() + 16] = value;
      wire::rewrite_chunk_check(&b[B.offset], B.frame, version);
      Mesh out;
      std::string detail;
      CHECK(decode_nmsh(b.data(), b.size(), -1, &out, nullptr, &detail) == NmshError::MalformedField);
      CHECK(detail.find("base predictor") != std::string::npos);
    }
  }
}

// Two vertices of valence 20,000 (a bipyramid over a 20,000-gon): every vertex of the
// ring has a twin apex at a pole, so the degree order raises the poles' counts from
// thousands of triangles. Round trip in both orders and every mode (the per-vertex work
// is over a vertex's own corners, so this decodes in linear time; a scan of the poles'
// fans per ring vertex would take minutes).
TEST_CASE("version 5: a bipyramid of valence 20,000 round-trips in both position orders") {
  const uint32_t n = 20000;
  Mesh m;
  for (uint32_t i = 0; i < n; ++i) {
    const double a = 2 * 3.14159265358979 * i / n;
    m.positions.push_back({std::cos(a), std::sin(a), 0.01 * std::sin(7 * a)});
  }
  m.positions.push_back({0, 0, 1});
  m.positions.push_back({0, 0, -1});
  for (uint32_t i = 0; i < n; ++i) {
    m.triangles.push_back({i, (i + 1) % n, n});
    m.triangles.push_back({(i + 1) % n, i, n + 1});
  }
  const QuantizedPyramid P = base_only(in_traversal_order(m, 5), 1 << 16);
  for (uint8_t order = 0; order <= 1; ++order)
    for (uint8_t mode = 0; mode <= coding::BasePredictor::kChosen; ++mode) {
      CAPTURE(int(order));
      CAPTURE(int(mode));
      const Coded c = code(P, 5, coding::predictor_byte({4, mode, order}));
      QuantizedPyramid D;
      REQUIRE(decode_nmsh_pyramid(c.bytes.data(), c.bytes.size(), &D) == NmshError::None);
      CHECK(D.base.triangles == P.base.triangles);
      CHECK(D.base.grid == P.base.grid);
    }
}
