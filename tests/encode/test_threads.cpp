// Threads never change the output: the task pool splits work differently on every run
// and for every thread count, yet the bytes are the same; and two encodes running at
// once in one process (different options) give what each gives alone.
#include <doctest/doctest.h>

#include <thread>

#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "common/parallel.h"

using namespace nmsh;

namespace {

const PreparedInput& fandisk() {
  static PreparedInput in;
  static bool ready = false;
  if (!ready) {
    std::string err;
    REQUIRE_MESSAGE(prepare_input(NMSH_CORPUS_DIR "/fandisk.obj", PrepareOptions{}, &in, &err), err);
    ready = true;
  }
  return in;
}

EncodeResult encode(const PreparedInput& in, RemeshMethod method, int threads, double rounding_offset = 0.5) {
  EncodeOptions opt;
  opt.quality = 60;
  opt.remesh.method = method;
  opt.vnm_levels = 0;  // the variational solve on every level
  opt.remesh.threads = threads;
  opt.remesh.rounding_offset = rounding_offset;
  EncodeResult res;
  std::string err;
  REQUIRE_MESSAGE(encode_mesh(in, opt, &res, &err), err);
  return res;
}

}  // namespace

TEST_CASE("encoded bytes do not depend on the thread count") {
  const ThreadLimit allow(4);  // really 4 workers on a 2-core machine
  for (RemeshMethod m : {RemeshMethod::VNM, RemeshMethod::VVM, RemeshMethod::INM}) {
    CAPTURE(method_name(m));
    const EncodeResult one = encode(fandisk(), m, 1);
    REQUIRE(one.bytes.size() > 100);
    for (int t : {2, 3, 4}) {
      CAPTURE(t);
      const EncodeResult many = encode(fandisk(), m, t);
      CHECK(many.bytes == one.bytes);
      CHECK(many.remesh.levels.back().positions == one.remesh.levels.back().positions);
    }
  }
}

TEST_CASE("distance numbers do not depend on the thread count") {
  const EncodeResult r = encode(fandisk(), RemeshMethod::VNM, 2);
  DistanceOptions one, many;
  one.threads = 1;
  many.threads = 4;
  one.samples = many.samples = 300000;  // several fixed chunks
  const DistanceReport a = mesh_distance(fandisk().input(), r.remesh.levels.back(), one);
  const DistanceReport b = mesh_distance(fandisk().input(), r.remesh.levels.back(), many);
  REQUIRE(a.rms > 0);
  CHECK(a.rms == b.rms);
  CHECK(a.hausdorff == b.hausdorff);
  CHECK(a.mean == b.mean);
}

TEST_CASE("two encodes at once give what each gives alone") {
  // Different quantizer dead zones: an encoder keeping any option in shared mutable
  // state would mix them up while both run.
  const EncodeResult serial_a = encode(fandisk(), RemeshMethod::VNM, 2, 0.5);
  const EncodeResult serial_b = encode(fandisk(), RemeshMethod::VNM, 2, 0.3);
  REQUIRE(serial_a.bytes != serial_b.bytes);
  for (int round = 0; round < 2; ++round) {
    EncodeResult a, b;
    std::thread ta([&] { a = encode(fandisk(), RemeshMethod::VNM, 2, 0.5); });
    std::thread tb([&] { b = encode(fandisk(), RemeshMethod::VNM, 2, 0.3); });
    ta.join();
    tb.join();
    CHECK(a.bytes == serial_a.bytes);
    CHECK(b.bytes == serial_b.bytes);
  }
}
