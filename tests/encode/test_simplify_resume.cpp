// The second base size resumes the first simplification (maps_simplify.h,
// SimplifyCheckpoints): a run with a target, resumed from a round-start state of the
// automatic run, must give exactly what the same run from scratch gives, and the encoder's
// file with the larger base must not depend on whether the states were kept.
#include <doctest/doctest.h>

#include <cmath>

#include "codec/encode/encoder.h"
#include "codec/param/maps_simplify.h"
#include "encode_helpers.h"

using namespace nmsh;
using nmsh::test::check_same;
using nmsh::test::encode;
using nmsh::test::prepare;

TEST_CASE("a simplification resumed from a checkpoint is the one run from scratch") {
  // Feature lines (fandisk: the feature set's order reaches the base's feature edges), a
  // boundary (sphereWithHole), neither (spot); targets at a state's own count, just below
  // it, and the encoder's 2.5 x the automatic base.
  for (std::string file : {"fandisk.obj", "sphereWithHole.stl", "spot.obj"}) {
    CAPTURE(file);
    const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/" + file);
    const Mesh& mesh = in.input();
    SimplifyCheckpoints cp;
    SimplifyOptions so;
    so.checkpoints = &cp;
    SimplifyResult automatic;
    std::string err;
    REQUIRE_MESSAGE(maps_simplify(mesh, so, automatic, err), err);
    REQUIRE(cp.states.size() >= 2);
    const size_t base = automatic.base.positions.size();
    for (size_t target : {cp.states[1].alive, cp.states[1].alive - 1, size_t(std::round(2.5 * double(base)))}) {
      CAPTURE(target);
      SimplifyOptions t;
      t.target_vertices = int(target);
      SimplifyResult scratch, resumed;
      REQUIRE_MESSAGE(maps_simplify(mesh, t, scratch, err), err);
      CHECK(scratch.resumed_round < 0);
      t.checkpoints = &cp;
      REQUIRE_MESSAGE(maps_simplify(mesh, t, resumed, err), err);
      CHECK(resumed.resumed_round > 0);
      CHECK(resumed.base.positions.size() == target);
      check_same(scratch, resumed);
    }
    // Other options: the states are not theirs, the run starts over.
    SimplifyOptions other;
    other.target_vertices = int(cp.states[0].alive);
    other.max_area_ratio = 2;
    other.checkpoints = &cp;
    SimplifyResult r;
    REQUIRE_MESSAGE(maps_simplify(mesh, other, r, err), err);
    CHECK(r.resumed_round < 0);
  }
}

TEST_CASE("fandisk: the larger base's file is the same with the simplification's states kept") {
  // fandisk takes the larger base (test_larger_base.cpp): its second simplification resumes.
  const std::string path = std::string(NMSH_CORPUS_DIR) + "/fandisk.obj";
  EncodeOptions opt;
  PrepareOptions with;
  record_for_larger_base(opt, &with);
  REQUIRE(with.param.checkpoints);
  const PreparedInput a = prepare(path, with), b = prepare(path);
  // The automatic run kept at most two states with 2.5x its base or more ...
  REQUIRE(!a.param_options.checkpoints->states.empty());
  CHECK(a.param_options.checkpoints->states.size() <= 2);
  const EncodeResult ra = encode(a, opt), rb = encode(b, opt);
  CHECK(ra.larger_base);
  CHECK(ra.bytes == rb.bytes);
  // ... and of them only the one the larger base resumes from is kept through the search.
  CHECK(a.param_options.checkpoints->states.size() == 1);
}
