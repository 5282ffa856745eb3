// The rival bound (encoder.cpp input_base_bound, rate_control.h kMinPyramidBitsPerVertex):
// on a small input the pyramid search skips level counts too fine to beat the input coded
// as its own base, and the chosen file is the one the whole search chooses.
#include <doctest/doctest.h>

#include "codec/encode/encoder.h"
#include "encode_helpers.h"

using namespace nmsh;
using nmsh::test::check_same_input_base_file;
using nmsh::test::encode;
using nmsh::test::prepare;


TEST_CASE("a small faceted input: the same file as the whole search, with a fraction of its work") {
  // quint_tris (CGAL, 12 vertices, 20 flat faces; its base has 7): coded as its own base in
  // ~130 bytes, while the pyramid gains about 7 dB per level of 4x the vertices.
  const std::string path = std::string(NMSH_CORPUS_DIR) + "/quint_tris.off";
  const PreparedInput in = prepare(path);
  EncodeOptions with, without;
  with.quality = without.quality = 50;
  without.input_base_bound = false;
  const EncodeResult a = encode(in, with), b = encode(in, without);
  check_same_input_base_file(a, b);
  // Without the bound the pyramid probes and searches up to the level count that reaches
  // the goal; with it, no level count above 8 B / 0.05 finest vertices.
  CAPTURE(a.encoded_vertices);
  CAPTURE(b.encoded_vertices);
  CHECK(a.encoded_vertices * 4 < b.encoded_vertices);
  // The file is the input-as-base controller's own: the identity parameterization, the
  // base alone.
  PrepareOptions po;
  po.param.target_base_vertices = int(in.input().positions.size());
  po.param.smooth = false;
  const PreparedInput id = prepare(path, po);
  EncodeOptions base_only = with;
  base_only.remesh.levels = 1;
  base_only.remesh.base_only = true;
  base_only.try_input_base = false;
  CHECK(encode(id, base_only).bytes == a.bytes);
}

TEST_CASE("the bound changes nothing where the pyramid wins") {
  // spot (2,930 vertices) at -q 20: as its own base ~2.2 KB, so no pyramid finest level
  // above ~356k vertices is tried (the bound is active), and the 3-level pyramid of ~570
  // bytes wins either way.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/spot.obj");
  EncodeOptions with, without;
  with.quality = without.quality = 20;
  without.input_base_bound = false;
  const EncodeResult a = encode(in, with), b = encode(in, without);
  CHECK(a.rate.rival_vertex_limit > 0);
  CHECK(a.rate.rival_vertex_limit < kMinVertexCap);
  CHECK(b.rate.rival_vertex_limit == 0);
  CHECK_FALSE(a.input_base);
  CHECK(a.bytes == b.bytes);
  CHECK(a.rate.levels == b.rate.levels);
  // The input as base at the nominal step is also the rival the search stops at
  // (EncodeOptions::rival_pruning): the pyramid is below it, so no trial stops it.
  EncodeOptions unpruned = with;
  unpruned.rival_pruning = false;
  const EncodeResult c = encode(in, unpruned);
  CHECK_FALSE(a.rate.rival_won);
  CHECK(c.bytes == a.bytes);
  CHECK(c.rate.trials.size() == a.rate.trials.size());
}
