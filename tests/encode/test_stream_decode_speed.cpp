// Decode speed on igea-sized output (134k vertices, 269k triangles in the corpus; here
// an icosahedron base refined 7 times: 163,842 vertices, 327,680 triangles), in
// triangles per second of the finest level, best of 5. Prints the figure (run with -s);
// with NMSH_SPEED_OUT=FILE also writes the stream for whole-process timing against
// draco_decoder. Checks only that the fast path decodes the right mesh.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "codec/encode/stream_writer.h"
#include "format/nmsh_decoder.h"
#include "tests/encode/test_stream_pyramids.h"

using namespace nmsh;
using namespace nmsh::testing;

TEST_CASE("decodeSpeedOnAnIgeaSizedPyramid") {
  PyramidSpec spec;
  spec.shape = BaseShape::Icosahedron;
  spec.levels = 7;
  spec.even = EvenUpdate::Scalar;
  spec.step = 1.0 / 8192;
  const QuantizedPyramid p = make_pyramid(spec);
  std::vector<uint8_t> bytes;
  REQUIRE(write_nmsh(p, StreamMetadata{}, &bytes));
  if (const char* out = std::getenv("NMSH_SPEED_OUT")) {
    std::ofstream f(out, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  }
  double best = 1e9;
  Mesh m;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE(decode_nmsh(bytes.data(), bytes.size(), -1, &m) == NmshError::None);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<Mesh> ref;
  std::string err;
  REQUIRE(reconstruct_pyramid(p, &ref, &err));
  CHECK(m.triangles == ref.back().triangles);
  CHECK(std::memcmp(m.positions.data(), ref.back().positions.data(), m.positions.size() * sizeof(Vec3)) == 0);
  MESSAGE(m.positions.size() << " vertices, " << m.triangles.size() << " triangles, " << bytes.size()
                             << " bytes: decoded (all 8 levels) in " << best * 1e3 << " ms = "
                             << double(m.triangles.size()) / best / 1e6 << " M triangles/s");
}
