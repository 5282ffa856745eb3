// The rate controller (codec/encode/rate_control.h): -q delivers its nominal PSNR or the
// mesh's ceiling and rises with q; a target PSNR is reached or reported out of reach with
// the best PSNR; a target size is kept; the vertex cap holds. Measured independently of the
// controller's own numbers (another sampling seed).
#include <doctest/doctest.h>

#include <cmath>

#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "format/nmsh_decoder.h"

using namespace nmsh;

namespace {

// PSNR of the decoded file against the input, with a sampling of its own.
double decoded_psnr(const PreparedInput& in, const EncodeResult& r) {
  Mesh decoded;
  std::string detail;
  REQUIRE(decode_nmsh(r.bytes.data(), r.bytes.size(), -1, &decoded, nullptr, &detail) == NmshError::None);
  DistanceOptions d;
  d.samples = 200000;
  d.seed = 7;
  return mesh_distance(in.input(), decoded, d).psnr;
}

PreparedInput prepare(const std::string& path) {
  PreparedInput in;
  std::string err;
  REQUIRE_MESSAGE(prepare_input(path, PrepareOptions{}, &in, &err), err);
  return in;
}

EncodeResult encode(const PreparedInput& in, const EncodeOptions& opt) {
  EncodeResult r;
  std::string err;
  REQUIRE_MESSAGE(encode_mesh(in, opt, &r, &err), err);
  REQUIRE(!r.rate.trials.empty());
  return r;
}

}  // namespace

TEST_CASE("-q: PSNR rises with q and lands within 1.5 dB of nominal or at the reported ceiling") {
  for (const std::string& path : {std::string("zone-sphere:5"), std::string(NMSH_CORPUS_DIR) + "/spot.obj"}) {
    CAPTURE(path);
    const PreparedInput in = prepare(path);
    double prev = 0;
    for (double q : {20.0, 40.0, 60.0, 80.0}) {
      CAPTURE(q);
      EncodeOptions opt;
      opt.quality = q;
      const EncodeResult r = encode(in, opt);
      const double p = decoded_psnr(in, r);
      CAPTURE(p);
      CAPTURE(r.rate.ceiling_psnr);
      CHECK(std::fabs(r.rate.psnr - p) < 0.5);  // the controller's measurement agrees
      if (r.rate.at_ceiling) {
        CHECK(nominal_psnr(q) > r.rate.ceiling_psnr - kCeilingBackoff);
        CHECK(p > r.rate.ceiling_psnr - 1.5);
      } else {
        CHECK(std::fabs(p - nominal_psnr(q)) <= 1.5);
      }
      CHECK(p > prev - 0.25);  // rises, or stays at the ceiling
      prev = p;
    }
  }
}

TEST_CASE("-q above the ceiling writes the same file: no bytes for nothing") {
  // The pyramid's ceiling (the input as base mesh has none below the quantizer's: tested below).
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/spot.obj");
  EncodeOptions a, b;
  a.quality = 90;
  b.quality = 100;
  a.try_input_base = b.try_input_base = false;
  const EncodeResult ra = encode(in, a), rb = encode(in, b);
  REQUIRE(ra.rate.at_ceiling);
  CHECK(ra.bytes == rb.bytes);
}

TEST_CASE("-q above the ceiling: the search's trial at the probe step is the probe, not a second encode") {
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/spot.obj");
  EncodeOptions opt;
  opt.quality = 100;
  opt.try_input_base = false;
  opt.larger_base_factor = 0;  // the trials of one search, not those of a second base's
  const EncodeResult r = encode(in, opt);
  REQUIRE(r.rate.at_ceiling);
  int reused = 0;
  for (size_t j = 0; j < r.rate.trials.size(); ++j)
    for (size_t i = 0; i < j; ++i) {
      const RateTrial &a = r.rate.trials[i], &b = r.rate.trials[j];
      if (a.levels != b.levels || std::fabs(std::log(a.step / b.step)) > 1e-9) continue;
      CAPTURE(j);
      CHECK(b.cached);  // the same levels and step again: taken, not encoded
      CHECK(b.bytes == a.bytes);
      CHECK(b.psnr == a.psnr);
      reused += b.cached;
    }
  CHECK(reused >= 1);
  // Still the file of the probe's settings: at the ceiling, and the best PSNR of any trial.
  double best = 0;
  for (const RateTrial& t : r.rate.trials) best = std::max(best, t.psnr);
  CHECK(r.rate.psnr == best);
}

TEST_CASE("--target-psnr: reached on generated and real meshes, or out of reach with the best PSNR") {
  for (const auto& [path_, target] : {std::pair<std::string, double>{"zone-sphere:5", 62},
                                      {std::string(NMSH_CORPUS_DIR) + "/fandisk.obj", 66}}) {
    const std::string path = path_;  // clang 14 cannot CAPTURE a structured binding
    CAPTURE(path);
    const PreparedInput in = prepare(path);
    EncodeOptions opt;
    opt.target_psnr = target;
    const EncodeResult r = encode(in, opt);
    CHECK(r.rate.reached);
    CHECK(r.rate.message.empty());
    CHECK(r.rate.psnr >= target);
    CHECK(decoded_psnr(in, r) >= target - 0.3);  // another sampling: within its noise
    // The smallest file reaching it: no setting the controller tried reaches it with fewer bytes.
    for (const RateTrial& t : r.rate.trials)
      if (t.psnr >= target) CHECK(t.bytes >= r.bytes.size());
  }
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/spot.obj");
  EncodeOptions opt;
  opt.target_psnr = 95;
  opt.try_input_base = false;  // the pyramid alone cannot reach 95 dB on spot
  const EncodeResult r = encode(in, opt);
  CHECK_FALSE(r.rate.reached);
  CHECK(r.rate.message.find("highest PSNR reached is") != std::string::npos);
  CHECK(r.rate.ceiling_psnr < 95);
  // The file kept is the best one: the highest PSNR of every trial.
  for (const RateTrial& t : r.rate.trials) CHECK(t.psnr <= r.rate.psnr);
  CHECK(r.rate.psnr == doctest::Approx(r.rate.ceiling_psnr));
}

TEST_CASE("--target-size: the file fits, and a larger budget buys no lower PSNR") {
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/fandisk.obj");
  double prev = 0;
  for (uint64_t budget : {1200u, 3000u}) {
    CAPTURE(budget);
    EncodeOptions opt;
    opt.target_size = budget;
    const EncodeResult r = encode(in, opt);
    CHECK(r.rate.reached);
    CHECK(r.bytes.size() <= budget);
    CHECK(r.bytes.size() > budget / 2);  // it uses the budget
    const double p = decoded_psnr(in, r);
    CHECK(p > prev);
    prev = p;
  }
  EncodeOptions tiny;
  tiny.target_size = 10;
  const EncodeResult r = encode(in, tiny);
  CHECK_FALSE(r.rate.reached);
  CHECK(r.rate.message.find("smallest file is") != std::string::npos);
}

TEST_CASE("--max-vertices caps the finest level; the automatic cap keeps output near the input's size") {
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/fertility.off");
  EncodeOptions opt;
  opt.quality = 95;  // would like every level it can get
  opt.max_vertices = 8000;
  const EncodeResult r = encode(in, opt);
  CHECK(r.remesh.levels.back().positions.size() <= 8000);
  CHECK(r.rate.vertex_cap == 8000);
  EncodeOptions dflt;
  dflt.quality = 95;
  const EncodeResult d = encode(in, dflt);
  CHECK(d.remesh.levels.back().positions.size() <= std::max<size_t>(4 * in.mesh.positions.size(), kMinVertexCap));
  EncodeOptions impossible;
  impossible.max_vertices = 10;
  EncodeResult x;
  std::string err;
  CHECK_FALSE(encode_mesh(in, impossible, &x, &err));
  CHECK(err.find("max-vertices") != std::string::npos);
}

TEST_CASE("finest_vertices follows the 1-to-4 refinement") {
  // An octahedron: 6 vertices, 12 edges, 8 faces -> 18 -> 66 vertices.
  CHECK(finest_vertices(6, 12, 8, 0) == 6);
  CHECK(finest_vertices(6, 12, 8, 1) == 18);
  CHECK(finest_vertices(6, 12, 8, 2) == 66);
}

TEST_CASE("the input as base mesh: taken where it is the smaller file for the goal, never otherwise") {
  // spot (2,930 vertices) at 95 dB: out of the pyramid's reach, reached with the input as base.
  {
    const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/spot.obj");
    EncodeOptions opt;
    opt.target_psnr = 95;
    const EncodeResult r = encode(in, opt);
    CHECK(r.input_base);
    CHECK(r.rate.reached);
    CHECK(decoded_psnr(in, r) >= 95 - 0.3);
    // No refinement level: the stream is the quantized input in its own connectivity.
    REQUIRE(r.remesh.levels.size() == 1);
    CHECK(r.remesh.pyramid.levels.empty());
    CHECK(r.remesh.levels.front().positions.size() == in.input().positions.size());
    CHECK(r.remesh.levels.front().triangles.size() == in.input().triangles.size());
  }
  // Under a user's vertex cap below one level over the input, the input as base (no level:
  // its finest level is the input) still fits and is taken where the pyramid falls short.
  {
    const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/spot.obj");
    EncodeOptions opt;
    opt.target_psnr = 85;
    opt.max_vertices = 2 * in.input().positions.size();
    const EncodeResult r = encode(in, opt);
    CHECK(r.input_base);
    CHECK(r.rate.reached);
    CHECK(r.remesh.levels.back().positions.size() <= opt.max_vertices);
  }
  // A smooth sphere of 10k vertices: the pyramid is far smaller; the option changes nothing.
  {
    const PreparedInput in = prepare("zone-sphere:5");
    EncodeOptions with, without;
    with.target_psnr = without.target_psnr = 70;
    without.try_input_base = false;
    const EncodeResult a = encode(in, with), b = encode(in, without);
    CHECK_FALSE(a.input_base);
    CHECK(a.bytes == b.bytes);
  }
}

TEST_CASE("-q: the most levels under the cap are chosen without their probe when the last gain clears the target") {
  // cow (2.9k vertices): probes at 2, 3, 4 levels; 5 is the cap and 4 -> 5 is estimated.
  const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + "/cow.off");
  EncodeOptions opt;
  opt.quality = 60;
  opt.try_input_base = false;  // the pyramid's own search (cow takes the input as base otherwise)
  const EncodeResult r = encode(in, opt);
  CAPTURE(r.rate.levels);
  CHECK(r.rate.levels == r.rate.level_cap);
  for (const RateTrial& t : r.rate.trials) CHECK(!(t.probe && t.levels == r.rate.levels));
  CHECK(!r.rate.at_ceiling);
  CHECK(std::fabs(r.rate.psnr - nominal_psnr(60)) <= kQualityTolerance);
  CHECK(std::fabs(decoded_psnr(in, r) - r.rate.psnr) < 0.5);
}

TEST_CASE("-q and --target-psnr: the same file whether the probes' prefixes are measured at once (probe cache) or when needed") {
  // Without a probe cache the controller measures a probe's shorter prefixes only when a
  // decision needs them, first by their one-direction upper bound; with one it measures
  // them all with the probe (the cache keeps them). The decisions must not differ.
  for (const char* name : {"/cow.off", "/fandisk.obj"}) {
    CAPTURE(name);
    const PreparedInput in = prepare(std::string(NMSH_CORPUS_DIR) + name);
    for (int goal = 0; goal < 2; ++goal) {
      EncodeOptions opt;
      opt.try_input_base = false;
      if (goal == 0) opt.quality = 60;
      else opt.target_psnr = 70;
      const EncodeResult lazy = encode(in, opt);
      RateProbeCache cache;
      opt.probe_cache = &cache;
      const EncodeResult eager = encode(in, opt);
      CHECK(lazy.bytes == eager.bytes);
      CHECK(lazy.rate.levels == eager.rate.levels);
      CHECK(lazy.rate.psnr == eager.rate.psnr);
      CHECK(lazy.rate.trials.size() == eager.rate.trials.size());
    }
  }
}
