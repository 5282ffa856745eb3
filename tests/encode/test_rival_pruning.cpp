// Rival pruning (EncodeOptions::rival_pruning, rate_control.h kRivalBytesPerDb): where the
// input as base is built for the rival bound (small inputs), the pyramid's search stops
// once the monotone model says it ends larger than that file; the input-as-base controller
// then runs. The chosen file must be the one the whole search chooses.
#include <doctest/doctest.h>

#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "encode_helpers.h"

using namespace nmsh;
using nmsh::test::check_same_input_base_file;
using nmsh::test::encode;
using nmsh::test::prepare;

TEST_CASE("elephant-with-holes: the pyramid's search stops, and the file is the whole search's") {
  // 2,775 vertices at the default quality: the input as base gives ~6.4 KB, the pyramid's
  // first 4-level trial ~13.8 KB at 0.8 dB above the window, which the model cannot bring
  // below the rival.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/elephant-with-holes.off");
  EncodeOptions with, without;
  without.rival_pruning = false;
  const EncodeResult a = encode(in, with), b = encode(in, without);
  check_same_input_base_file(a, b);
  CAPTURE(a.encoded_vertices);
  CAPTURE(b.encoded_vertices);
  CHECK(a.encoded_vertices < b.encoded_vertices);
}

TEST_CASE("a rival below every file the search can choose stops it") {
  // The pyramid's search alone against a rival of one byte: it stops at its first trial
  // outside the window, with a bound of at least that trial's bytes shrunk to the window.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/elephant-with-holes.off");
  EncodeOptions opt;
  DistanceOptions d;
  d.samples = opt.distance_samples;
  d.vertex_max = false;
  const DistanceReference ref(in.input(), in.bvh, d);
  EncodeResult tiny;
  std::string err;
  REQUIRE(run_rate_control(in, opt, ref, &tiny, &err, 0, 1.0));
  CHECK(tiny.rate.rival_won);
  CHECK(tiny.rate.rival_bound > 1.0);
  // Probes, then the one trial that stopped it.
  size_t trials = 0;
  for (const RateTrial& t : tiny.rate.trials) trials += !t.probe;
  CHECK(trials == 1);
}
