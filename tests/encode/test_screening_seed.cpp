// The screenings' encode as the candidate's first trial (rate_control.h RateSeed,
// EncodeOptions::reuse_screening): the PSNR search at the seed's level count takes it as a
// trial instead of encoding a first guess of its own, and stops there when it lands.
#include <doctest/doctest.h>

#include <cmath>

#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "common/parallel.h"
#include "encode_helpers.h"

using namespace nmsh;
using nmsh::test::encode;
using nmsh::test::prepare;

namespace {

struct Fixture {
  PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/fandisk.obj");
  EncodeOptions opt;
  std::unique_ptr<DistanceReference> ref;
  EncodeResult plain;  // the controller's own search
  Fixture() {
    opt.try_input_base = false;
    opt.remesh.levels = 4;  // one level count: a probe and the search
    DistanceOptions d;
    d.samples = opt.distance_samples;
    d.vertex_max = false;
    ref = std::make_unique<DistanceReference>(in.input(), in.bvh, d);
    plain = control(opt);
  }
  EncodeResult control(const EncodeOptions& o, const RateSeed* seed = nullptr) {
    EncodeResult r;
    std::string err;
    REQUIRE_MESSAGE(run_rate_control(in, o, *ref, &r, &err, 0, 0, seed), err);
    return r;
  }
  // An encode at L levels and this step, measured as the controller measures its trials.
  RateSeed seed(int L, double step) {
    RateSeed s;
    s.levels = L;
    s.result = std::make_shared<EncodeResult>();
    std::string err;
    REQUIRE_MESSAGE(encode_fixed(in, opt, L, step, s.result.get(), &err), err);
    s.result->psnr = ref->measure(s.result->remesh.levels.back()).psnr;
    return s;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

size_t own_encodes(const EncodeResult& r) {
  size_t n = 0;
  for (const RateTrial& t : r.rate.trials) n += !t.cached;
  return n;
}

size_t probes(const EncodeResult& r) {
  size_t n = 0;
  for (const RateTrial& t : r.rate.trials) n += t.probe;
  return n;
}

// The seed changed nothing: the same file after the same number of trials.
void same_search(const EncodeResult& seeded, const EncodeResult& plain) {
  CHECK(seeded.bytes == plain.bytes);
  CHECK(seeded.rate.trials.size() == plain.rate.trials.size());
}

}  // namespace

TEST_CASE("a seed in the window is the search's choice, and nothing more is encoded") {
  Fixture& f = fixture();
  const EncodeResult& plain = f.plain;
  REQUIRE(plain.rate.reached);
  REQUIRE(own_encodes(plain) > probes(plain));  // the search encoded at least one trial of its own
  const double aim = plain.rate.aimed_psnr;
  // A step 1 % finer than the one chosen: another file, inside the +-0.5 dB window.
  RateSeed s = f.seed(plain.rate.levels, plain.step * 0.99);
  const std::vector<uint8_t> seed_bytes = s.result->bytes;
  REQUIRE(std::fabs(s.result->psnr - aim) <= kQualityTolerance);
  REQUIRE(seed_bytes != plain.bytes);
  const EncodeResult seeded = f.control(f.opt, &s);
  CHECK(seeded.bytes == seed_bytes);
  CHECK(seeded.rate.reached);
  CHECK(seeded.rate.levels == plain.rate.levels);
  CHECK(own_encodes(seeded) == probes(seeded));  // the probes only
  CHECK(seeded.rate.encoded_vertices < plain.rate.encoded_vertices);
  CHECK(seeded.rate.trials.back().cached);
  // The option off: the seed is ignored, the search is the plain one.
  EncodeOptions off = f.opt;
  off.reuse_screening = false;
  RateSeed again = f.seed(plain.rate.levels, plain.step * 0.99);
  const EncodeResult ignored = f.control(off, &again);
  same_search(ignored, plain);
}

TEST_CASE("a seed outside the window, or with a target PSNR, leaves the search as it was") {
  Fixture& f = fixture();
  const EncodeResult& plain = f.plain;
  REQUIRE(plain.rate.reached);
  // Eight times the chosen step: far below the window.
  RateSeed s = f.seed(plain.rate.levels, plain.step * 8);
  REQUIRE(s.result->psnr < plain.rate.aimed_psnr - kQualityTolerance);
  const EncodeResult seeded = f.control(f.opt, &s);
  same_search(seeded, plain);
  // A target PSNR: a seed just above it is in its window, and still not taken.
  EncodeOptions psnr = f.opt;
  psnr.target_psnr = plain.rate.psnr - 0.1;
  const EncodeResult target = f.control(psnr);
  RateSeed at = f.seed(plain.rate.levels, plain.step);
  REQUIRE(at.result->psnr >= psnr.target_psnr);
  REQUIRE(at.result->psnr <= psnr.target_psnr + kPsnrOvershoot);
  const EncodeResult target_seeded = f.control(psnr, &at);
  same_search(target_seeded, target);
}

TEST_CASE("a seed at a level count the controller does not choose changes nothing") {
  Fixture& f = fixture();
  const EncodeResult& plain = f.plain;
  REQUIRE(plain.rate.levels > 1);
  RateSeed s = f.seed(plain.rate.levels - 1, plain.step);
  same_search(f.control(f.opt, &s), plain);
}


TEST_CASE("fandisk: where the larger base's screening encode is its file, the search reuses it, for any thread count") {
  // The larger base (103 vertices) screens at the pyramid's step; where its controller
  // chooses the screening's level count and the screening lands, the screening's file is
  // the search's choice and the search encodes only its probe there. Which qualities do
  // that moves with the format and the fit (-q 70 until format 7, -q 68 until the fit's
  // lines were bounded; in this version -q 62, 66, 72 and 74), so the test takes the first
  // of four that does, and needs one.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/fandisk.obj");
  int reused = 0;
  for (int quality : {62, 66, 68, 72}) {
    CAPTURE(quality);
    EncodeOptions with, without;
    with.quality = without.quality = quality;
    without.reuse_screening = false;
    const EncodeResult a = encode(in, with);
    if (!a.larger_base || a.rate.trials.empty() || !a.rate.trials.back().cached) continue;
    ++reused;
    const EncodeResult b = encode(in, without);
    REQUIRE(b.larger_base);
    CHECK(a.rate.reached);
    CHECK(std::fabs(a.rate.psnr - a.rate.aimed_psnr) <= kQualityTolerance);
    CHECK(a.rate.trials.back().bytes == a.bytes.size());
    CHECK(own_encodes(a) == probes(a));
    CAPTURE(a.encoded_vertices);
    CAPTURE(b.encoded_vertices);
    CHECK(a.encoded_vertices < b.encoded_vertices);
    const ThreadLimit one(1);
    CHECK(encode(in, with).bytes == a.bytes);
    break;  // one is the test; the others only stand in when this one moves
  }
  CHECK(reused > 0);
}

namespace {

bool probed(const EncodeResult& r, int L) {
  for (const RateTrial& t : r.rate.trials)
    if (t.probe && t.levels == L) return true;
  return false;
}

}  // namespace

TEST_CASE("a seed at the first probe's level count: one level fewer is probed, the seed's is estimated") {
  // fandisk with a larger base of 1.15x (47 vertices): the pyramid takes 5 levels, the
  // larger base screens at 4, which is also its controller's first probe level count. It
  // probes 3 levels instead (below the target by the margin), estimates 4 levels' ceiling
  // from their gain, and searches at 4 with that ceiling in the step model: a file in the
  // window, no larger than the full probe's, with fewer vertices encoded.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/fandisk.obj");
  EncodeOptions with, without;
  with.quality = without.quality = 60;
  with.larger_base_factor = without.larger_base_factor = 1.15;
  without.probe_below_seed = false;
  const EncodeResult a = encode(in, with), b = encode(in, without);
  REQUIRE(a.larger_base);
  REQUIRE(b.larger_base);
  CHECK(probed(a, 3));
  CHECK_FALSE(probed(a, 4));
  CHECK(probed(b, 4));
  CHECK(a.rate.levels == 4);
  // The full probe finds 4 levels' ceiling just short of the margin (81.8 dB for an aim
  // of 76) and searches at 5: the estimate's file is the smaller one (1,513 B at 76.2 dB
  // against 1,696 B at 75.7 dB).
  CHECK(b.rate.levels >= a.rate.levels);
  CHECK(a.bytes <= b.bytes);
  CHECK(a.rate.reached);
  CHECK_FALSE(a.rate.at_ceiling);
  CHECK(std::fabs(a.rate.psnr - a.rate.aimed_psnr) <= kQualityTolerance);
  CAPTURE(a.encoded_vertices);
  CAPTURE(b.encoded_vertices);
  CHECK(a.encoded_vertices < b.encoded_vertices);
  const ThreadLimit one(1);
  CHECK(encode(in, with).bytes == a.bytes);
}
