// A mesh the simplification cannot reduce is its own pyramid's base, and still gets the
// input-as-base candidate: coded alone (no level), it spares the level a pyramid needs.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "codec/encode/encoder.h"
#include "codec/mesh/generators.h"
#include "common/mesh_io.h"
#include "encode_helpers.h"

using namespace nmsh;

TEST_CASE("an unsimplifiable box is coded without a level, in fewer bytes than its one-level pyramid") {
  // A box turned and sheared off the axes: no coordinate lies on a grid.
  Mesh box = cube(1.0, 1);
  for (Vec3& p : box.positions) {
    const double a = 0.37, b = 0.91;
    const double x = p.x * std::cos(a) - p.y * std::sin(a), y = p.x * std::sin(a) + p.y * std::cos(a);
    p = {1.3 * x + 0.1 * p.z, y * std::cos(b) - p.z * std::sin(b), 0.7 * (y * std::sin(b) + p.z * std::cos(b))};
  }
  const std::string path = "unsimplified_box.off";
  std::string err;
  REQUIRE(write_mesh(path, box, err));
  const PreparedInput in = test::prepare(path);
  REQUIRE(in.param->base().positions.size() == box.positions.size());  // nothing simplified

  EncodeOptions opt;
  opt.quality = 60;  // nmenc's default -q
  const EncodeResult chosen = test::encode(in, opt);
  opt.try_input_base = false;
  const EncodeResult pyramid = test::encode(in, opt);
  CHECK(pyramid.remesh.pyramid.levels.size() >= 1);
  CHECK(chosen.input_base);
  CHECK(chosen.remesh.pyramid.levels.empty());
  CHECK(chosen.bytes.size() < pyramid.bytes.size());
  // -q's quality: within the tolerance of the nominal PSNR, or above it.
  CHECK(chosen.rate.psnr >= nominal_psnr(60) - kQualityTolerance);
}
