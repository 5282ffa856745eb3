// Mesh reader/writer tests: formats agree, writers round-trip exactly, every class of bad
// input is rejected with a message that names it, and mutated files never crash.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "common/mesh_io.h"

using namespace nmsh;

namespace {

bool parse(const std::string& text, MeshFormat fmt, Mesh& m, std::string& err, const std::string& name = "test") {
  return read_mesh_from_memory(name, fmt, text.data(), text.size(), m, err);
}

// Reads must fail, and the one-line message must name the file and contain `what`.
void expect_reject(const std::string& bytes, MeshFormat fmt, const std::string& what) {
  Mesh m;
  std::string err;
  CAPTURE(what);
  CHECK_FALSE(parse(bytes, fmt, m, err, "bad.file"));
  CAPTURE(err);
  CHECK(err.rfind("bad.file: ", 0) == 0);
  CHECK(err.find(what) != std::string::npos);
  CHECK(err.find('\n') == std::string::npos);
  CHECK(m.positions.empty());
  CHECK(m.triangles.empty());
}

// A small closed mesh (octahedron) with awkward double coordinates that need all 17 digits.
Mesh awkward_octahedron() {
  Mesh m;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  const Vec3 base[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Vec3& b : base) m.positions.push_back(b * (1.0 / 3.0) + Vec3{jitter(rng), jitter(rng), jitter(rng) * 1e-200});
  m.positions[1].x = -1e300 / 7;  // extreme exponents survive text round trips too
  m.positions[3].y = 5e-324;      // smallest subnormal
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

std::string temp_path(const std::string& file) {
  auto dir = std::filesystem::temp_directory_path() / ("nmsh_test_mesh_io_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / file).string();
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Binary writers for building test files with exact control over every byte.
struct Bytes {
  std::string s;
  bool big = false;
  template <typename T>
  Bytes& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
    return *this;
  }
};

// The same two-triangle square with extra properties and elements, in every PLY encoding.
// Vertex: double x, uchar red, float y, int z (mixed types); face: uchar flags before the
// list, a float list after it; an "edge" element before and a "material" element after.
const double kSquareX[4] = {0.5, 1.25, 1.25, 0.5};
const float kSquareY[4] = {-2.0f, -2.0f, 3.5f, 3.5f};
const int32_t kSquareZ[4] = {7, 7, -7, 100000};

std::string square_header(const std::string& format) {
  return "ply\nformat " + format +
         " 1.0\ncomment mixed types\nelement edge 1\nproperty int vertex1\nproperty int vertex2\n"
         "element vertex 4\nproperty double x\nproperty uchar red\nproperty float y\nproperty int z\n"
         "element face 1\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
         "property list uchar float texcoord\n"
         "element material 2\nproperty list int uchar name\nend_header\n";
}

std::string square_ply_binary(bool big) {
  Bytes b;
  b.big = big;
  b.s = square_header(big ? "binary_big_endian" : "binary_little_endian");
  b.put<int32_t>(0).put<int32_t>(1);
  for (int i = 0; i < 4; ++i) b.put<double>(kSquareX[i]).put<uint8_t>(200).put<float>(kSquareY[i]).put<int32_t>(kSquareZ[i]);
  // One quad face (fan-triangulated on read) with a 2-float texcoord list.
  b.put<uint8_t>(9).put<uint8_t>(4).put<int32_t>(0).put<int32_t>(1).put<int32_t>(2).put<int32_t>(3);
  b.put<uint8_t>(2).put<float>(0.f).put<float>(1.f);
  b.put<int32_t>(3).put<uint8_t>('a').put<uint8_t>('b').put<uint8_t>('c');
  b.put<int32_t>(0);
  return b.s;
}

std::string square_ply_ascii() {
  return square_header("ascii") +
         "0 1\n0.5 200 -2 7\n1.25 200 -2 7\n1.25 200 3.5 -7\n0.5 200 3.5 100000\n9 4 0 1 2 3 2 0 1\n3 97 98 99\n0\n";
}

void check_square(const Mesh& m) {
  REQUIRE(m.positions.size() == 4);
  for (int i = 0; i < 4; ++i) {
    CHECK(m.positions[i].x == kSquareX[i]);
    CHECK(m.positions[i].y == double(kSquareY[i]));
    CHECK(m.positions[i].z == double(kSquareZ[i]));
  }
  REQUIRE(m.triangles.size() == 2);
  CHECK(m.triangles[0] == Tri{0, 1, 2});
  CHECK(m.triangles[1] == Tri{0, 2, 3});
}

// A tiny binary PLY (float xyz, list uchar int) for truncation and mutation tests.
std::string tetra_ply_binary() {
  Bytes b;
  b.s = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";
  const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (auto& v : p) b.put(v[0]).put(v[1]).put(v[2]);
  const int32_t f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (auto& t : f) b.put<uint8_t>(3).put(t[0]).put(t[1]).put(t[2]);
  return b.s;
}

const char* kTetraObj = "# tetra\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
const char* kTetraOff = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

// Binary STL of the tetrahedron: 4 facets, 12 corners, 4 distinct positions.
std::string tetra_stl_binary(const std::string& header80) {
  Bytes b;
  b.s = header80;
  b.s.resize(80, ' ');
  b.put<uint32_t>(4);
  const float p[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (auto& t : f) {
    b.put(0.f).put(0.f).put(0.f);
    for (int k : t) b.put(p[k][0]).put(p[k][1]).put(p[k][2]);
    b.put<uint16_t>(0);
  }
  return b.s;
}

// The tetrahedron, compared by corner positions so that a reader may number the vertices
// in any order (STL welding numbers them by first occurrence).
void check_tetra(const Mesh& m) {
  REQUIRE(m.positions.size() == 4);
  REQUIRE(m.triangles.size() == 4);
  const Vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 3; ++k) CHECK(m.positions[m.triangles[t][k]] == p[f[t][k]]);
}

}  // namespace

TEST_CASE("format from extension is case-insensitive and ignores directories") {
  CHECK(mesh_format_from_path("a/b.PLY") == MeshFormat::Ply);
  CHECK(mesh_format_from_path("x.obj") == MeshFormat::Obj);
  CHECK(mesh_format_from_path("x.Off") == MeshFormat::Off);
  CHECK(mesh_format_from_path("x.stl") == MeshFormat::Stl);
  CHECK(mesh_format_from_path("dir.ply/mesh") == MeshFormat::Unknown);
  CHECK(mesh_format_from_path("noext") == MeshFormat::Unknown);
}

TEST_CASE("ascii, little-endian and big-endian PLY with mixed types parse to the same mesh") {
  Mesh a, le, be;
  std::string err;
  REQUIRE_MESSAGE(parse(square_ply_ascii(), MeshFormat::Ply, a, err), err);
  REQUIRE_MESSAGE(parse(square_ply_binary(false), MeshFormat::Ply, le, err), err);
  REQUIRE_MESSAGE(parse(square_ply_binary(true), MeshFormat::Ply, be, err), err);
  check_square(a);
  check_square(le);
  check_square(be);
}

TEST_CASE("PLY accepts vertex_index with ushort counts and uint indices, and CRLF headers") {
  Bytes b;
  b.s = "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 3\r\nproperty float32 x\r\nproperty float32 y\r\n"
        "property float32 z\r\nelement face 1\r\nproperty list ushort uint vertex_index\r\nend_header\r\n";
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(v);
  b.put<uint16_t>(3).put<uint32_t>(0).put<uint32_t>(1).put<uint32_t>(2);
  Mesh m;
  std::string err;
  REQUIRE_MESSAGE(parse(b.s, MeshFormat::Ply, m, err), err);
  CHECK(m.positions.size() == 3);
  REQUIRE(m.triangles.size() == 1);
  CHECK(m.triangles[0] == Tri{0, 1, 2});
  CHECK(m.positions[1] == Vec3{1, 0, 0});
}

TEST_CASE("polygons are fan-triangulated in OBJ, OFF and PLY") {
  Mesh m;
  std::string err;
  const char* pent_obj = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n";
  REQUIRE_MESSAGE(parse(pent_obj, MeshFormat::Obj, m, err), err);
  REQUIRE(m.triangles.size() == 3);
  CHECK(m.triangles[0] == Tri{0, 1, 2});
  CHECK(m.triangles[1] == Tri{0, 2, 3});
  CHECK(m.triangles[2] == Tri{0, 3, 4});
  const char* pent_off = "OFF\n5 1 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n5 4 3 2 1 0\n";
  REQUIRE_MESSAGE(parse(pent_off, MeshFormat::Off, m, err), err);
  REQUIRE(m.triangles.size() == 3);
  CHECK(m.triangles[0] == Tri{4, 3, 2});
  CHECK(m.triangles[2] == Tri{4, 1, 0});
  const std::string quad_ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 3 2 1 0\n";
  REQUIRE_MESSAGE(parse(quad_ply, MeshFormat::Ply, m, err), err);
  REQUIRE(m.triangles.size() == 2);
  CHECK(m.triangles[1] == Tri{3, 1, 0});
}

TEST_CASE("OBJ corner forms v, v/vt, v//vn, v/vt/vn and negative indices resolve to the same faces") {
  const std::string head = "o thing\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1 1.0\nvt 0 0\nvn 0 0 1\ns off\n";
  Mesh ref, m;
  std::string err;
  REQUIRE(parse(head + "f 1 2 3\nf 1 2 4\n", MeshFormat::Obj, ref, err));
  for (const char* faces : {"f 1/1 2/1 3/1\nf 1/1 2/1 4/1\n", "f 1//1 2//1 3//1\nf 1//1 2//1 4//1\n",
                            "f 1/1/1 2/1/1 3/1/1\nf 1/1/1 2/1/1 4/1/1\n", "f -4 -3 -2\nf -4/-1 -3/-1/-1 -1//-1\n",
                            "f\t1 2 3 \r\nf 1 2 4\r\n"}) {
    CAPTURE(faces);
    REQUIRE_MESSAGE(parse(head + faces, MeshFormat::Obj, m, err), err);
    CHECK(m.triangles == ref.triangles);
  }
  CHECK(ref.positions.size() == 4);
  // A negative index is relative to the vertices read so far, not to the whole file.
  REQUIRE(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\n", MeshFormat::Obj, m, err));
  CHECK(m.triangles[0] == Tri{0, 1, 2});
  // Forward references are legal OBJ.
  REQUIRE_MESSAGE(parse("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n", MeshFormat::Obj, m, err), err);
  CHECK(m.triangles[0] == Tri{0, 1, 2});
}

TEST_CASE("OFF with comments, counts on the header line, and colour variants") {
  Mesh m;
  std::string err;
  REQUIRE_MESSAGE(parse("# c\nOFF 4 4 0 # counts here\n# more\n0 0 0\n1 0 0 # x\n\n0 1 0\n0 0 1\n"
                        "3 0 2 1\n3 0 1 3 255 0 0\n# mid\n3 0 3 2\n3 1 2 3\n",
                        MeshFormat::Off, m, err),
                  err);
  check_tetra(m);
  REQUIRE_MESSAGE(parse("COFF\n4 4 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n0 0 1 1 1 1 1\n"
                        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
                        MeshFormat::Off, m, err),
                  err);
  check_tetra(m);
  REQUIRE_MESSAGE(parse(kTetraOff, MeshFormat::Off, m, err), err);
  check_tetra(m);
}

TEST_CASE("STL ascii and binary weld exactly equal positions into an indexed mesh") {
  Mesh m;
  std::string err;
  // A binary STL whose 80-byte header starts with "solid" is still read as binary.
  for (const std::string& hdr : {std::string("binary tetra"), std::string("solid but binary")}) {
    REQUIRE_MESSAGE(parse(tetra_stl_binary(hdr), MeshFormat::Stl, m, err), err);
    check_tetra(m);
  }
  std::string ascii = "solid t\n";
  const char* corners[4] = {"0 0 0\n", "1 0 0\n", "0 1 0\n", "0 0 1\n"};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (auto& t : f) {
    ascii += " facet normal 0 0 0\n  outer loop\n";
    for (int k : t) ascii += std::string("   vertex ") + corners[k];
    ascii += "  endloop\n endfacet\n";
  }
  ascii += "endsolid t\n";
  REQUIRE_MESSAGE(parse(ascii, MeshFormat::Stl, m, err), err);
  check_tetra(m);
  // -0.0 and 0.0 are the same position; 1e-30 is not.
  std::string signs = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
                      "facet normal 0 0 1\nouter loop\nvertex -0 0 0\nvertex 0 1 0\nvertex 1e-30 1 0\nendloop\nendfacet\n"
                      "endsolid s\n";
  REQUIRE_MESSAGE(parse(signs, MeshFormat::Stl, m, err), err);
  CHECK(m.positions.size() == 4);
  CHECK(m.triangles[1][0] == 0);
  CHECK(m.triangles[1][1] == 2);
}

TEST_CASE("unknown extensions are sniffed from content") {
  Mesh m;
  std::string err;
  REQUIRE(parse(tetra_ply_binary(), MeshFormat::Unknown, m, err));
  check_tetra(m);
  REQUIRE(parse(kTetraObj, MeshFormat::Unknown, m, err));
  check_tetra(m);
  REQUIRE(parse(kTetraOff, MeshFormat::Unknown, m, err));
  check_tetra(m);
  REQUIRE(parse(tetra_stl_binary("x"), MeshFormat::Unknown, m, err));
  check_tetra(m);
  expect_reject("hello world\n", MeshFormat::Unknown, "unrecognized mesh format");
}

TEST_CASE("writers round-trip: double PLY, OBJ and OFF exactly; float PLY to float precision") {
  const Mesh m = awkward_octahedron();
  for (const char* ext : {"ply", "obj", "off"}) {
    CAPTURE(ext);
    const std::string path = temp_path(std::string("rt.") + ext);
    std::string err;
    REQUIRE_MESSAGE(write_mesh(path, m, err, /*double_precision=*/true), err);
    Mesh back;
    REQUIRE_MESSAGE(read_mesh(path, back, err), err);
    CHECK(back.triangles == m.triangles);
    REQUIRE(back.positions.size() == m.positions.size());
    for (size_t i = 0; i < m.positions.size(); ++i) CHECK(back.positions[i] == m.positions[i]);
  }
  const std::string path = temp_path("rt_float.ply");
  std::string err;
  Mesh small = m;
  small.positions[1].x = -0.25;
  small.positions[3].y = 0.125;
  REQUIRE(write_mesh(path, small, err));
  const std::string bytes = slurp(path);
  CHECK(bytes.find("property float x") != std::string::npos);
  CHECK(bytes.find("binary_little_endian") != std::string::npos);
  Mesh back;
  REQUIRE(read_mesh(path, back, err));
  CHECK(back.triangles == small.triangles);
  for (size_t i = 0; i < small.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) CHECK(back.positions[i][k] == double(float(small.positions[i][k])));
}

TEST_CASE("a PLY of a model far from the origin is written in float64, so no precision is lost") {
  // fandisk-sized (diagonal ~ 2) but 1e7 from the origin: float32's step there is 1, half
  // the model; a decoded file written so would be a different shape.
  Mesh near = awkward_octahedron();
  near.positions[1].x = -0.25;
  near.positions[3].y = 0.125;
  Mesh far = near;
  for (Vec3& p : far.positions) p = p + Vec3{1e7, -3e6, 5e5};
  CHECK(float32_suffices(near));
  CHECK_FALSE(float32_suffices(far));
  CHECK_FALSE(float32_suffices(awkward_octahedron()));  // -1e300 / 7 overflows float
  std::string err;
  const std::string path = temp_path("far.ply");
  REQUIRE_MESSAGE(write_mesh(path, far, err), err);
  CHECK(slurp(path).find("property double x") != std::string::npos);
  Mesh back;
  REQUIRE_MESSAGE(read_mesh(path, back, err), err);
  REQUIRE(back.positions.size() == far.positions.size());
  for (size_t i = 0; i < far.positions.size(); ++i) CHECK(back.positions[i] == far.positions[i]);
}

TEST_CASE("writers reject unknown formats and out-of-range indices") {
  Mesh m = awkward_octahedron();
  std::string err;
  CHECK_FALSE(write_mesh(temp_path("x.stl"), m, err));
  CHECK(err.find("cannot write") != std::string::npos);
  m.triangles[2][1] = 6;
  CHECK_FALSE(write_mesh(temp_path("bad.ply"), m, err));
  CHECK(err.find("out of range") != std::string::npos);
  CHECK_FALSE(write_mesh("/nonexistent-dir/x.ply", awkward_octahedron(), err));
  CHECK(err.find("cannot create") != std::string::npos);
}

TEST_CASE("missing and empty files are rejected") {
  Mesh m;
  std::string err;
  CHECK_FALSE(read_mesh("/nonexistent/nothing.ply", m, err));
  CHECK(err.find("nothing.ply: cannot open") != std::string::npos);
  const std::string dir = temp_path("a_directory.ply");
  std::filesystem::create_directories(dir);
  CHECK_FALSE(read_mesh(dir, m, err));
  CHECK(err.find("a_directory.ply: is a directory") != std::string::npos);
  const std::string empty = temp_path("empty.obj");
  { std::ofstream f(empty); }
  CHECK_FALSE(read_mesh(empty, m, err));
  CHECK(err.find("empty file") != std::string::npos);
  for (MeshFormat f : {MeshFormat::Ply, MeshFormat::Obj, MeshFormat::Off, MeshFormat::Stl, MeshFormat::Unknown})
    expect_reject("", f, "empty");
  expect_reject("   \n# only a comment\n", MeshFormat::Off, "empty OFF");
  expect_reject("# nothing\n\n", MeshFormat::Obj, "no vertices or faces");
}

TEST_CASE("every proper prefix of a binary PLY is rejected as truncated") {
  const std::string full = tetra_ply_binary();
  const size_t header = full.find("end_header\n") + 11;
  Mesh m;
  std::string err;
  REQUIRE(parse(full, MeshFormat::Ply, m, err));
  for (size_t n = 1; n < full.size(); ++n) {
    CAPTURE(n);
    CHECK_FALSE(parse(full.substr(0, n), MeshFormat::Ply, m, err));
    if (n >= header) CHECK(err.find("truncated") != std::string::npos);
  }
}

TEST_CASE("an ASCII PLY error names the file's line, header lines counted") {
  // 7 header lines: the bad coordinate of record 1 is on the file's line 9.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "end_header\n0 0 0\n1 x 0\n0 1 0\n";
  expect_reject(ply, MeshFormat::Ply, "at record 1 of 3 (line 9)");
}

TEST_CASE("truncated ASCII PLY, OFF and STL are rejected") {
  std::string ply = square_ply_ascii();
  expect_reject(ply.substr(0, ply.find("1.25 200 3.5")), MeshFormat::Ply, "truncated ASCII");
  // Cut a lot: the counts cannot fit in what is left. Cut a little (numbers written long
  // enough that the count check passes): the parser reaches the end mid-record.
  std::string off = kTetraOff;
  expect_reject(off.substr(0, off.find("0 0 1\n")), MeshFormat::Off, "exceed what the file");
  std::string long_off = "OFF\n4 4 6\n0.00 0.00 0.00\n1.00 0.00 0.00\n0.00 1.00 0.00\n0.00 0.00 1.00\n"
                         "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  expect_reject(long_off.substr(0, long_off.size() - 2), MeshFormat::Off, "truncated OFF face 3");
  const std::string verts_only = "OFF\n4 0 0\n0.00 0.00 0.00\n1.00 0.00 0.00\n0.00 1.00 0.00\n0.00 0.00 1.00\n";
  expect_reject(verts_only.substr(0, verts_only.size() - 6), MeshFormat::Off, "truncated OFF vertex 3");
  expect_reject("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n", MeshFormat::Stl,
                "truncated ASCII STL");
  std::string stl = tetra_stl_binary("x");
  expect_reject(stl.substr(0, stl.size() - 1), MeshFormat::Stl, "declares 4 triangles");
}

TEST_CASE("bad headers are rejected") {
  expect_reject("plx\nformat ascii 1.0\nend_header\n", MeshFormat::Ply, "missing 'ply' magic");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", MeshFormat::Ply, "no end_header");
  expect_reject("ply\nformat ebcdic 1.0\nend_header\n", MeshFormat::Ply, "unknown format");
  expect_reject("ply\nelement vertex 0\nend_header\n", MeshFormat::Ply, "no format line");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", MeshFormat::Ply,
                "unknown property type");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n",
                MeshFormat::Ply, "lacks x, y or z");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 1x\nend_header\n", MeshFormat::Ply, "not an integer");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 0\nproperty int vertex_indices\nend_header\n",
                MeshFormat::Ply, "no vertex_indices list");
  expect_reject("4OFF\n1 0 0\n0 0 0 0\n", MeshFormat::Off, "unsupported OFF variant");
  expect_reject("OBJ\n1 0 0\n", MeshFormat::Off, "not an OFF file");
  expect_reject("OFF\nfour 1 0\n", MeshFormat::Off, "bad OFF counts");
  expect_reject("ASCII\nfacet\n", MeshFormat::Stl, "too short for a binary STL");
}

TEST_CASE("huge and negative counts are rejected before allocating") {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  expect_reject("ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n" + xyz + "end_header\n" +
                    std::string(24, '\0'),
                MeshFormat::Ply, "declares 4000000000 records");
  expect_reject("ply\nformat binary_little_endian 1.0\nelement vertex 0\n" + xyz +
                    "element face 3000000000\nproperty list uchar int vertex_indices\nend_header\n" + std::string(64, '\3'),
                MeshFormat::Ply, "declares 3000000000 records");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 900000000\n" + xyz + "end_header\n0 0 0\n", MeshFormat::Ply,
                "declares 900000000 records");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 99999999999\n" + xyz + "end_header\n", MeshFormat::Ply,
                "too large");
  expect_reject("ply\nformat ascii 1.0\nelement vertex -3\n" + xyz + "end_header\n", MeshFormat::Ply,
                "negative element count");
  expect_reject("OFF\n1000000000 1 0\n0 0 0\n", MeshFormat::Off, "exceed what the file");
  expect_reject("OFF\n3 -1 0\n0 0 0\n", MeshFormat::Off, "negative OFF counts");
  // A list length larger than the remaining bytes, in binary and ASCII.
  Bytes b;
  b.s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + xyz +
        "element face 1\nproperty list int int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) b.put(0.5f);
  b.put<int32_t>(2000000000).put<int32_t>(0).put<int32_t>(1).put<int32_t>(2);
  expect_reject(b.s, MeshFormat::Ply, "truncated binary data in element 'face' at record 0");
  expect_reject("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n", MeshFormat::Off, "OFF face 0");
  std::string neg = b.s.substr(0, b.s.size() - 16);
  Bytes nb;
  nb.s = neg;
  nb.put<int32_t>(-5).put<int32_t>(0).put<int32_t>(1).put<int32_t>(2);
  expect_reject(nb.s, MeshFormat::Ply, "negative list length");
}

TEST_CASE("out-of-range and invalid face indices are rejected") {
  std::string ply = tetra_ply_binary();
  std::string bad = ply;
  const int32_t big = 4;
  std::memcpy(&bad[bad.size() - 4], &big, 4);  // last index of the last face
  expect_reject(bad, MeshFormat::Ply, "face 3 references vertex 4 out of range (4 vertices)");
  const int32_t negative = -1;
  std::memcpy(&bad[bad.size() - 4], &negative, 4);
  expect_reject(bad, MeshFormat::Ply, "references vertex -1 out of range");
  expect_reject("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", MeshFormat::Off, "face 0 references vertex 3 out of range");
  expect_reject("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", MeshFormat::Obj, "line 4: face references vertex 4 out of range");
  expect_reject("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", MeshFormat::Obj, "face index 0");
  expect_reject("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", MeshFormat::Obj, "before the first vertex");
  expect_reject("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", MeshFormat::Obj, "face has 2 vertices");
  expect_reject("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", MeshFormat::Obj, "bad face index");
  expect_reject("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", MeshFormat::Off, "face 0 has 2 vertices");
  expect_reject("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999\n", MeshFormat::Obj, "out of range");
}

TEST_CASE("NaN and Inf coordinates are rejected in every format") {
  expect_reject("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj, "non-finite coordinate (NaN)");
  expect_reject("v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj, "non-finite coordinate (Inf)");
  expect_reject("v 0 0 0\nv 1 1e999 0\nv 0 1 0\nf 1 2 3\n", MeshFormat::Obj, "non-finite coordinate (Inf)");
  expect_reject("OFF\n3 1 0\n0 0 0\n1 0 -inf\n0 1 0\n3 0 1 2\n", MeshFormat::Off, "vertex 1 has a non-finite coordinate (Inf)");
  expect_reject("OFF\n3 1 0\n0 0 0\n1 0 0\n0 NaN 0\n3 0 1 2\n", MeshFormat::Off, "vertex 2 has a non-finite coordinate (NaN)");
  std::string ply = tetra_ply_binary();
  const size_t data = ply.find("end_header\n") + 11;
  std::string bad = ply;
  const float nan = std::nanf("");
  std::memcpy(&bad[data + 12 * 2 + 4], &nan, 4);  // vertex 2, y
  expect_reject(bad, MeshFormat::Ply, "vertex 2 has a non-finite coordinate (NaN)");
  const float inf = INFINITY;
  std::memcpy(&bad[data + 12 * 2 + 4], &inf, 4);
  expect_reject(bad, MeshFormat::Ply, "vertex 2 has a non-finite coordinate (Inf)");
  std::string stl = tetra_stl_binary("x");
  std::memcpy(&stl[84 + 12 + 4], &nan, 4);
  expect_reject(stl, MeshFormat::Stl, "triangle 0 has a non-finite coordinate (NaN)");
  expect_reject("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                "end_header\n0 inf 0\n",
                MeshFormat::Ply, "vertex 0 has a non-finite coordinate (Inf)");
}

TEST_CASE("garbage is rejected with a one-line message") {
  std::string junk(300, '\0');
  std::mt19937 rng(1);
  for (char& c : junk) c = char(rng());
  expect_reject("ply\n" + junk, MeshFormat::Ply, "bad.file: ");
  expect_reject(junk, MeshFormat::Obj, "binary data in OBJ text");
  expect_reject(junk, MeshFormat::Off, "OFF");
  expect_reject(junk, MeshFormat::Stl, "STL");
  expect_reject("v 1 2\n", MeshFormat::Obj, "line 1: vertex needs 3 coordinates");
  expect_reject("v 1 2 abc\n", MeshFormat::Obj, "line 1: bad vertex coordinate");
  expect_reject("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1x 0\n3 0 1 2\n", MeshFormat::Off, "bad number in OFF vertex 2");
  expect_reject("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                "endfacet\nwhatever\n",
                MeshFormat::Stl, "unexpected 'whatever'");
}

TEST_CASE("mutated and truncated files never crash, and whatever parses is in range") {
  const std::vector<std::pair<std::string, MeshFormat>> seeds = {
      {tetra_ply_binary(), MeshFormat::Ply},     {square_ply_binary(false), MeshFormat::Ply},
      {square_ply_binary(true), MeshFormat::Ply}, {square_ply_ascii(), MeshFormat::Ply},
      {kTetraObj, MeshFormat::Obj},              {kTetraOff, MeshFormat::Off},
      {tetra_stl_binary("x"), MeshFormat::Stl},  {tetra_stl_binary("x"), MeshFormat::Unknown}};
  std::mt19937_64 rng(12345);
  const char interesting[] = {'0', '9', '-', '+', '.', 'e', '\n', ' ', '/', '#', '\0', '\xff', '\x7f', 'n'};
  size_t accepted = 0, total = 0;
  for (const auto& [seed, fmt] : seeds) {
    for (int iter = 0; iter < 1500; ++iter) {
      std::string s = seed;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits && !s.empty(); ++e) {
        const size_t pos = rng() % s.size();
        switch (rng() % 5) {
          case 0: s[pos] = char(rng()); break;
          case 1: s[pos] = interesting[rng() % sizeof interesting]; break;
          case 2: s.erase(pos, 1 + rng() % 8); break;
          case 3: s.insert(pos, 1, interesting[rng() % sizeof interesting]); break;
          case 4: s.resize(pos); break;
        }
      }
      Mesh m;
      std::string err;
      ++total;
      if (parse(s, fmt, m, err)) {
        ++accepted;
        for (const Vec3& p : m.positions) REQUIRE(is_finite(p));
        for (const Tri& t : m.triangles)
          for (uint32_t i : t) REQUIRE(i < m.positions.size());
      } else {
        REQUIRE(!err.empty());
        REQUIRE(err.find('\n') == std::string::npos);
      }
    }
  }
  MESSAGE("mutated inputs: " << total << ", accepted: " << accepted);
  CHECK(accepted < total);
}

TEST_CASE("project corpus files read with their documented counts") {
  struct Expect { const char* file; size_t v, f; };
  for (const Expect& e : {Expect{"fandisk.obj", 6475, 12946}, Expect{"spot.obj", 2930, 5856},
                          Expect{"fertility.off", 4494, 9000}}) {
    const std::string path = std::string(NMSH_CORPUS_DIR) + "/" + e.file;
    if (!std::filesystem::exists(path)) {
      FAIL_CHECK("corpus mesh missing: " << path << " (no silent skips: tests need corpus/ and ../shared/corpus)");
      continue;
    }
    Mesh m;
    std::string err;
    REQUIRE_MESSAGE(read_mesh(path, m, err), err);
    CHECK(m.positions.size() == e.v);
    CHECK(m.triangles.size() == e.f);
  }
}

TEST_CASE("shared corpus meshes read with their documented counts; igea timing") {
  struct Expect { const char* file; size_t v, f; };
  for (const Expect& e : {Expect{"bunny70k.ply", 34834, 69451}, Expect{"horse.ply", 48485, 96966},
                          Expect{"igea.ply", 134345, 268686}, Expect{"armadillo.obj", 43243, 86482},
                          Expect{"rocker-arm.obj", 10044, 20088}, Expect{"camelhead.off", 11381, 22704}}) {
    const std::string path = std::string(NMSH_SHARED_CORPUS_DIR) + "/" + e.file;
    if (!std::filesystem::exists(path)) {
      FAIL_CHECK("corpus mesh missing: " << path << " (no silent skips: tests need corpus/ and ../shared/corpus)");
      continue;
    }
    Mesh m;
    std::string err;
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE_MESSAGE(read_mesh(path, m, err), err);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE(std::string(e.file) << ": read in " << ms << " ms");
    CHECK(m.positions.size() == e.v);
    CHECK(m.triangles.size() == e.f);
  }
}

TEST_CASE("free text in a PLY header is read as a comment, as old Blender exporters wrote it") {
  const std::string ply =
      "ply\nformat ascii 1.0\nCreated by Blender3D 247 - www.blender.org, source file: \nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  Mesh m;
  std::string err;
  REQUIRE_MESSAGE(read_mesh_from_memory("blender.ply", MeshFormat::Ply, ply.data(), ply.size(), m, err), err);
  CHECK(m.positions.size() == 3);
  CHECK(m.triangles.size() == 1);
}

TEST_CASE("OBJ text saved as UTF-16 (either byte order, with its byte-order mark) reads like the ASCII file") {
  const std::string ascii = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  for (bool le : {true, false}) {
    std::string utf16 = le ? std::string("\xFF\xFE") : std::string("\xFE\xFF");
    for (char c : ascii) {
      if (le) utf16 += c, utf16 += '\0';
      else utf16 += '\0', utf16 += c;
    }
    Mesh m;
    std::string err;
    REQUIRE_MESSAGE(read_mesh_from_memory("box.obj", MeshFormat::Obj, utf16.data(), utf16.size(), m, err), err);
    CHECK(m.positions.size() == 3);
    CHECK(m.triangles.size() == 1);
  }
  const std::string accented("\xFF\xFEv\0 \0\xE9\0", 8);
  Mesh m;
  std::string err;
  CHECK_FALSE(read_mesh_from_memory("box.obj", MeshFormat::Obj, accented.data(), accented.size(), m, err));
  CHECK(err.find("UTF-16") != std::string::npos);
}
