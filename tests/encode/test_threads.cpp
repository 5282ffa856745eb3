// Threads never change the output: the task pool splits work differently on every run
// and for every thread count, yet the bytes are the same; and two encodes running at
// once in one process (different options) give what each gives alone.
#include <doctest/doctest.h>

#include <map>
#include <thread>

#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "codec/param/maps_parameterization.h"
#include "codec/param/maps_simplify.h"
#include "codec/param/param_smoothing.h"
#include "common/parallel.h"
#include "encode_helpers.h"

using namespace nmsh;
using nmsh::test::check_same;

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

const PreparedInput& prepared(const std::string& file, int thread_limit) {
  static std::map<std::pair<std::string, int>, PreparedInput> cache;
  auto it = cache.find({file, thread_limit});
  if (it == cache.end()) {
    const ThreadLimit limit(thread_limit);
    PreparedInput in;
    std::string err;
    REQUIRE_MESSAGE(prepare_input(NMSH_CORPUS_DIR "/" + file, PrepareOptions{}, &in, &err), err);
    it = cache.emplace(std::make_pair(file, thread_limit), std::move(in)).first;
  }
  return it->second;
}

// Simplification options; with `keep`, every 97th vertex stays in the base, the way the
// fold retries keep vertices.
SimplifyOptions simplify_options(const Mesh& mesh, bool keep) {
  SimplifyOptions so;
  if (keep) {
    so.keep.assign(mesh.positions.size(), 0);
    for (size_t i = 0; i < so.keep.size(); i += 97) so.keep[i] = 1;
  }
  return so;
}

}  // namespace

TEST_CASE("the MAPS simplification does not depend on the thread count") {
  const ThreadLimit allow(4);  // really 4 workers on a 2-core machine
  // Feature lines (fandisk), boundaries (the elephant's holes), and vertices kept in the
  // base the way the fold retries keep them.
  for (std::string file : {"fandisk.obj", "elephant-with-holes.off"})
    for (bool keep : {false, true}) {
      CAPTURE(file);
      CAPTURE(keep);
      const Mesh& mesh = prepared(file, 2).input();
      SimplifyOptions so = simplify_options(mesh, keep);
      so.threads = 1;
      SimplifyResult one;
      std::string err;
      REQUIRE_MESSAGE(maps_simplify(mesh, so, one, err), err);
      REQUIRE(one.base.positions.size() * 2 < mesh.positions.size());  // many rounds
      for (int t : {2, 3, 4}) {
        CAPTURE(t);
        so.threads = t;
        SimplifyResult many;
        REQUIRE_MESSAGE(maps_simplify(mesh, so, many, err), err);
        check_same(one, many);
      }
    }
}

TEST_CASE("deferring conflicting removals gives the priority order's simplification") {
  // Without a target a batch defers the candidates whose closed 1-rings meet an earlier
  // one's and takes later independent ones (and renumbers the round's new faces); with a
  // target it stops at its first conflict (priority order exactly). A target of one vertex
  // is never reached, so both runs must end with the same base, face order and map.
  for (std::string file : {"fandisk.obj", "elephant-with-holes.off", "spot.obj"})
    for (bool keep : {false, true}) {
      CAPTURE(file);
      CAPTURE(keep);
      const Mesh& mesh = prepared(file, 2).input();
      SimplifyOptions so = simplify_options(mesh, keep);
      SimplifyResult deferred, ordered;
      std::string err;
      REQUIRE_MESSAGE(maps_simplify(mesh, so, deferred, err), err);
      so.target_vertices = 1;
      REQUIRE_MESSAGE(maps_simplify(mesh, so, ordered, err), err);
      REQUIRE(deferred.base.positions.size() * 2 < mesh.positions.size());  // many rounds
      REQUIRE(deferred.base.positions.size() > 1);                         // the target is not reached
      check_same(deferred, ordered);
    }
}

TEST_CASE("the smoothing and the stretch relaxation do not depend on the thread count") {
  const ThreadLimit allow(4);  // really 4 workers on a 2-core machine
  // A closed smooth mesh (spot) and one with feature lines (fandisk, fixed vertices).
  for (std::string file : {"spot.obj", "fandisk.obj"}) {
    CAPTURE(file);
    const Mesh& mesh = prepared(file, 2).input();
    SimplifyOptions so;
    SimplifyResult sr;
    std::string err;
    REQUIRE_MESSAGE(maps_simplify(mesh, so, sr, err), err);
    std::vector<uint8_t> fixed = sr.constrained;
    for (uint32_t o : sr.origin) fixed[o] = 1;
    const MapsParameterization p(mesh, std::move(sr));
    const std::vector<ParamPoint> start = p.vertex_params();
    auto run = [&](int threads, bool stretch, SmoothingReport* rep) {
      std::vector<ParamPoint> params = start;
      // Every mesh here is under kSmoothingMinBlocks blocks: schedule in blocks anyway.
      *rep = stretch ? minimize_stretch(mesh, p.charts(), fixed, 2, 2, params, threads, 1)
                     : smooth_parameterization(mesh, p.charts(), fixed, 10, params, threads, 1);
      return params;
    };
    for (bool stretch : {false, true}) {
      CAPTURE(stretch);
      SmoothingReport one_rep;
      const std::vector<ParamPoint> one = run(1, stretch, &one_rep);
      REQUIRE(one_rep.moves > mesh.positions.size());  // many vertices moved, over several sweeps
      for (int t : {2, 3, 4}) {
        CAPTURE(t);
        SmoothingReport many_rep;
        const std::vector<ParamPoint> many = run(t, stretch, &many_rep);
        CHECK(many_rep.moves == one_rep.moves);
        CHECK(many_rep.sweeps == one_rep.sweeps);
        size_t differ = 0;
        for (size_t i = 0; i < one.size(); ++i) differ += one[i].face != many[i].face || one[i].b != many[i].b;
        CHECK(differ == 0);
      }
    }
  }
}

TEST_CASE("the parameterization does not depend on the process's thread limit") {
  // prepare_input parameterizes on every allowed core (the fold retries simplify again);
  // one core must give the same map.
  const Parameterization& one = *prepared("fandisk.obj", 1).param;
  const Parameterization& many = *prepared("fandisk.obj", 4).param;
  CHECK(many.base().positions == one.base().positions);
  CHECK(many.base().triangles == one.base().triangles);
  CHECK(many.base_vertex_origin() == one.base_vertex_origin());
  const auto &a = one.vertex_params(), &b = many.vertex_params();
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() == one.input().positions.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i) differ += a[i].face != b[i].face || a[i].b != b[i].b;
  CHECK(differ == 0);
}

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
