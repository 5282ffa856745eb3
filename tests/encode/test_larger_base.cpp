// The larger-base candidate (encoder.cpp try_larger_base, EncodeOptions::larger_base_factor):
// with an automatic base and level count the encoder also tries a base 2.5x larger with one
// level fewer, and keeps whichever file serves the goal better.
#include <doctest/doctest.h>

#include "codec/encode/encoder.h"
#include "encode_helpers.h"
#include "format/nmsh_decoder.h"

using namespace nmsh;
using nmsh::test::encode;
using nmsh::test::prepare;

namespace {

size_t base_vertices(const EncodeResult& r) { return r.remesh.levels.front().positions.size(); }

}  // namespace

TEST_CASE("fandisk: the larger base is the smaller file, reaches the goal, and decodes to what was measured") {
  // fandisk (6,475 vertices): the simplifier stops at 41 base vertices and the controller
  // needs 5 levels (about 40k vertices) for 76 dB; a base of 2.5x that reaches it with fewer.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/fandisk.obj");
  EncodeOptions on, off;
  off.larger_base_factor = 0;
  const EncodeResult a = encode(in, on), b = encode(in, off);
  CHECK(a.rate.reached);
  CHECK(b.rate.reached);
  CAPTURE(a.bytes.size());
  CAPTURE(b.bytes.size());
  CHECK(a.bytes.size() < b.bytes.size());
  CHECK(a.larger_base);
  CHECK_FALSE(b.larger_base);
  CHECK(base_vertices(b) == in.param->base().positions.size());
  CHECK(base_vertices(a) > 2 * base_vertices(b));
  CHECK(a.remesh.levels.size() < b.remesh.levels.size());
  // The stream is self-contained: it decodes to the finest level the controller measured.
  Mesh dec;
  REQUIRE(decode_nmsh(a.bytes.data(), a.bytes.size(), -1, &dec) == NmshError::None);
  CHECK(dec.positions.size() == a.remesh.levels.back().positions.size());
  CHECK(dec.triangles == a.remesh.levels.back().triangles);
}

TEST_CASE("the candidate is not built when the user fixes the levels or the base size") {
  const std::string path = std::string(NMSH_CORPUS_DIR) + "/fandisk.obj";
  const PreparedInput in = prepare(path);
  EncodeOptions fixed_levels;
  fixed_levels.remesh.levels = 4;
  fixed_levels.try_input_base = false;
  const EncodeResult a = encode(in, fixed_levels);
  CHECK(base_vertices(a) == in.param->base().positions.size());
  PrepareOptions po;
  po.param.target_base_vertices = 60;
  const PreparedInput sized = prepare(path, po);
  const EncodeResult b = encode(sized, EncodeOptions{});
  CHECK(base_vertices(b) == sized.param->base().positions.size());
}

TEST_CASE("the larger base's parameterization is not simplified again around a fold") {
  // try_larger_base parameterizes with ParamOptions::retry_folds = larger_base_retries
  // (off by default): a map that folds fails with a one-line message instead of
  // simplifying again from the full input. bones' first simplification folds at one
  // input triangle (its automatic parameterization simplifies twice).
  CHECK_FALSE(EncodeOptions{}.larger_base_retries);
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/bones.off");
  REQUIRE(in.param->stats().fold_retries > 0);
  ParamOptions po = in.param_options;
  po.checkpoints = nullptr;
  po.retry_folds = false;
  std::string err;
  CHECK(build_maps_parameterization(in.input(), po, err) == nullptr);
  CAPTURE(err);
  CHECK(err.find("fold (not simplified again)") != std::string::npos);
  CHECK(err.find('\n') == std::string::npos);
  // With retries it gives the prepared map again (the same base).
  po.retry_folds = true;
  err.clear();
  const auto again = build_maps_parameterization(in.input(), po, err);
  REQUIRE_MESSAGE(again != nullptr, err);
  CHECK(again->base().positions == in.param->base().positions);
  CHECK(again->stats().fold_retries == in.param->stats().fold_retries);
}
