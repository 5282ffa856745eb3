// The fold retry repeats the previous simplification's history (SimplifyOptions::replay)
// up to its first removal of a newly kept vertex: the result must be exactly the one a
// simplification from scratch with the same kept vertices gives, whatever is kept.
#include <doctest/doctest.h>

#include <string>

#include "codec/encode/encoder.h"
#include "codec/param/maps_simplify.h"

using namespace nmsh;

namespace {

Mesh input(const std::string& file) {
  PreparedInput in;
  std::string err;
  REQUIRE_MESSAGE(prepare_input(NMSH_CORPUS_DIR "/" + file, PrepareOptions{}, &in, &err), err);
  return in.input();
}

void check_same(const SimplifyResult& a, const SimplifyResult& b) {
  CHECK(a.base.positions == b.base.positions);
  CHECK(a.base.triangles == b.base.triangles);
  CHECK(a.origin == b.origin);
  CHECK(a.base_feature_edges == b.base_feature_edges);
  CHECK(a.rounds == b.rounds);
  REQUIRE(a.params.size() == b.params.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.params.size(); ++i) differ += a.params[i].face != b.params[i].face || a.params[i].b != b.params[i].b;
  CHECK(differ == 0);
}

// Simplifies with `keep` from scratch and by repeating `history`; both must agree.
// Returns the events the repeat took from the history.
size_t scratch_vs_replay(const Mesh& mesh, const std::vector<uint8_t>& keep, const SimplifyHistory& history) {
  std::string err;
  SimplifyOptions so;
  so.keep = keep;
  SimplifyResult scratch, repeated;
  REQUIRE_MESSAGE(maps_simplify(mesh, so, scratch, err), err);
  SimplifyHistory rec;
  so.replay = &history;
  so.record = &rec;
  REQUIRE_MESSAGE(maps_simplify(mesh, so, repeated, err), err);
  check_same(scratch, repeated);
  return rec.replayed;
}

}  // namespace

TEST_CASE("a repeated simplification history gives the simplification from scratch") {
  for (std::string file : {"fandisk.obj", "elephant-with-holes.off"}) {
    CAPTURE(file);
    const Mesh mesh = input(file);
    const size_t nv = mesh.positions.size();
    SimplifyHistory first;
    SimplifyOptions so;
    so.record = &first;
    SimplifyResult sr;
    std::string err;
    REQUIRE_MESSAGE(maps_simplify(mesh, so, sr, err), err);
    REQUIRE(first.rounds.size() > 3);
    REQUIRE(first.events.size() > nv / 2);

    SUBCASE("keeping a vertex the first run removed half-way through its history") {
      size_t mid = first.events.size() / 2;
      while (first.events[mid].target < 0) ++mid;
      std::vector<uint8_t> keep(nv, 0);
      keep[first.events[mid].u] = 1;
      const size_t replayed = scratch_vs_replay(mesh, keep, first);
      // The history up to that removal is repeated, not more (minus the kept vertex's failures).
      CHECK(replayed > mid / 2);
      CHECK(replayed <= mid);
    }
    SUBCASE("keeping the vertex that scaled round 1's priorities: that round is ordered again") {
      REQUIRE(first.rounds.size() > 1);
      std::vector<uint8_t> keep(nv, 0);
      keep[first.rounds[1].area_max_vertex] = 1;
      const size_t replayed = scratch_vs_replay(mesh, keep, first);
      CHECK(replayed <= first.rounds[1].first_event);
    }
    SUBCASE("keeping many vertices, then more on top (the retries' growing keep)") {
      std::vector<uint8_t> keep(nv, 0);
      for (size_t i = 0; i < nv; i += 97) keep[i] = 1;
      SimplifyHistory second;
      so.keep = keep;
      so.replay = &first;
      so.record = &second;
      REQUIRE_MESSAGE(maps_simplify(mesh, so, sr, err), err);
      for (size_t i = 5; i < nv; i += 89) keep[i] = 1;
      scratch_vs_replay(mesh, keep, second);
    }
    SUBCASE("a history that kept a vertex this run does not keep is not repeated") {
      std::vector<uint8_t> keep(nv, 0);
      keep[first.events[first.events.size() / 2].u] = 1;
      SimplifyHistory kept_one;
      so.keep = keep;
      so.replay = nullptr;
      so.record = &kept_one;
      REQUIRE_MESSAGE(maps_simplify(mesh, so, sr, err), err);
      CHECK(scratch_vs_replay(mesh, std::vector<uint8_t>(nv, 0), kept_one) == 0);
    }
  }
}
