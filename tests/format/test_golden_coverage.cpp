// What the golden files cover (spec/nmsh-format.md; issue 12): each feature of versions
// 2 and 3 is exercised by at least one golden stream, checked here from the streams
// themselves so a regenerated golden set cannot silently lose one: midpoint and
// butterfly levels, flagged and all-vector odd coding with vector coefficients, scalar
// and vector even updates, several components (several traversal seeds), explicit apex
// indices; in version 3 apexes found along the front and each base position predictor; in
// version 4 the connectivity's boundary and fan contexts; in version 5 each predictor mode
// in the degree order.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>

#include "format/base_coding.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "format/range_decoder.h"
#include "format/reconstruct.h"
#include "format/refine.h"

using namespace nmsh;

namespace {

const std::string kGolden = std::string(NMSH_CORPUS_DIR) + "/golden/";

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  REQUIRE_MESSAGE(f.good(), path);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Decodes like the stream decoder and counts the base traversal's apex symbols
// (0 new, 1 via a, 2 via b, 3 explicit).
struct CountingDecoder {
  static constexpr bool kEncoding = false;
  RangeDecoder& rc;
  std::map<int64_t, int>* symbols;
  const coding::ChunkModels* models;
  int explicit_seeds = 0;  // seed corners decoded as "not new" (an explicit index follows)
  int front_walks = 0;     // version 3 apexes found along the front
  int rim_bits = 0;        // version 4: has_triangle bits in a boundary context (R > 0)
  int fan_bits = 0;        // version 4: apex bits in a fan context (N > 0)
  int bit(BitModel& m, int) {
    const int b = rc.bit(m);
    rim_bits += &m == &models->has_triangle4[1] || &m == &models->has_triangle4[2];
    for (const auto* table : {&models->apex_new4, &models->apex_via_a4, &models->apex_via_b4})
      for (const auto& row : *table)
        for (int n = 1; n < 16; ++n) fan_bits += &m == &row[n];
    for (const BitModel& s : models->seed_new)
      if (&m == &s && b == 0) ++explicit_seeds;
    for (const BitModel& s : models->apex_walk)
      if (&m == &s && b == 1) ++front_walks;
    return b;
  }
  uint32_t direct(uint32_t, int n) { return rc.direct_bits(n); }
  void stream(coding::Stream) {}
  void symbol(int64_t s) { ++(*symbols)[s]; }
  bool ok() const { return !rc.overran(); }
};

struct BaseFacts {
  int seeds = 0;
  bool explicit_seed = false;
  int front_walks = 0;
  int rim_bits = 0, fan_bits = 0;
  coding::BasePredictor predictor;
  std::map<int64_t, int> apex;
};

BaseFacts base_facts(const std::vector<uint8_t>& b, const NmshInfo& info) {
  const std::vector<wire::ChunkSpan> chunks = wire::list_chunks(b.data(), b.size());
  const auto base = std::find_if(chunks.begin(), chunks.end(),
                                 [](const wire::ChunkSpan& c) { return c.frame.type == wire::kBaseChunk; });
  REQUIRE(base != chunks.end());
  const wire::ChunkSpan& B = *base;
  const size_t fixed = wire::base_fixed_bytes(info.version);
  RangeDecoder rc;
  REQUIRE(rc.init(&b[B.payload() + fixed], B.frame.length - fixed, info.version >= wire::kCompactFramingVersion));
  BaseFacts facts;
  coding::ChunkModels models;
  CountingDecoder c{rc, &facts.apex, &models};
  std::vector<Tri> tris;
  std::vector<uint32_t> order;
  std::vector<coding::VertexBirth> births;
  REQUIRE(coding::code_base_connectivity(c, models, uint32_t(info.levels[0].vertices), tris, &order, &births,
                                         info.version, info.levels[0].triangles));
  if (info.version >= 3) REQUIRE(coding::parse_predictor_byte(b[B.payload() + 16], &facts.predictor, info.version));
  facts.front_walks = c.front_walks;
  facts.rim_bits = c.rim_bits;
  facts.fan_bits = c.fan_bits;
  for (const coding::VertexBirth& v : births) facts.seeds += !v.across && v.seed_corners == 0;
  facts.explicit_seed = c.explicit_seeds > 0;

  return facts;
}

}  // namespace

TEST_CASE("theVersion2To7GoldenFilesCoverEveryFeature") {
  std::set<std::string> seen[8];  // per version
  std::ifstream list(kGolden + "hashes.txt");
  REQUIRE(list.good());
  std::set<std::string> names;
  for (std::string line; std::getline(list, line);)
    if (!line.empty() && line[0] != '#') names.insert(line.substr(0, line.find(' ')));
  for (const std::string& name : names) {
    CAPTURE(name);
    const std::vector<uint8_t> b = read_file(kGolden + name);
    NmshInfo info;
    REQUIRE(nmsh_peek_header(b.data(), b.size(), &info).status == NmshStatus::HeaderReady);
    if (info.version < 2) continue;
    std::set<std::string>& s = seen[info.version];
    for (int l = 1; l <= info.level_count; ++l) {
      const LevelParams& p = info.levels[l].params;
      s.insert(p.predictor == OddPredictor::Butterfly ? "butterfly level" : "midpoint level");
      s.insert(p.odd == OddCoding::AllVector ? "all-vector odd" : "flagged odd");
      if (p.even == EvenUpdate::Scalar) s.insert("scalar even");
      if (p.even == EvenUpdate::Vector) s.insert("vector even");
    }
    QuantizedPyramid q;
    REQUIRE(decode_nmsh_pyramid(b.data(), b.size(), &q) == NmshError::None);
    for (const QuantizedLevel& l : q.levels)
      if (l.params.odd == OddCoding::Flagged)
        for (uint8_t f : l.non_normal)
          if (f) s.insert("flagged odd vector");
    // Version 7's curve predictor: chains that go on through both ends of an edge, one
    // end, and vertices of three non-normal edges (spec section 10.2).
    {
      LevelTopology topo;
      std::string err;
      REQUIRE(build_base_topology(q.base.triangles, uint32_t(q.base.grid.size()), &topo, &err));
      for (const QuantizedLevel& l : q.levels) {
        if (l.params.curve) {
          s.insert("curve level");
          std::vector<uint8_t> count(topo.vertex_count);
          std::vector<uint32_t> other(2 * count.size());
          curve_chains(view_of(topo), l.non_normal.data(), count.data(), other.data());
          for (uint32_t e = 0; e < topo.edge_count(); ++e) {
            if (!l.non_normal[e]) continue;
            const int ends = (count[topo.edge_vertices[e][0]] == 2) + (count[topo.edge_vertices[e][1]] == 2);
            s.insert(ends == 2 ? "chain through both ends" : ends == 1 ? "chain through one end" : "no chain");
          }
          for (uint8_t c : count)
            if (c == 3) s.insert("vertex of three");
        }
        LevelTopology fine;
        refine_topology(topo, &fine);
        topo = std::move(fine);
      }
    }
    BaseFacts facts = base_facts(b, info);
    if (facts.seeds > 1) s.insert("several components");
    if (facts.apex[3] > 0) s.insert("explicit apex");
    if (facts.explicit_seed) s.insert("explicit seed");
    if (facts.apex[1] + facts.apex[2] > 0) s.insert("front-neighbour apex");
    if (facts.front_walks > 0) s.insert("apex along the front");
    if (info.version >= 3) s.insert("predictor mode " + std::to_string(facts.predictor.mode));
    if (facts.predictor.order == coding::BasePredictor::kDegree)
      s.insert("degree order, mode " + std::to_string(facts.predictor.mode));
    if (facts.rim_bits > 0) s.insert("boundary context");
    if (facts.fan_bits > 0) s.insert("fan context");
    // Version 6's compact framing (spec sections 4 and 5).
    const std::vector<wire::ChunkSpan> chunks = wire::list_chunks(b.data(), b.size());
    for (const wire::ChunkSpan& c : chunks) {
      if (c.frame.head == 3) s.insert("two-byte chunk length");
      if (info.version >= wire::kCompactFramingVersion && c.frame.tail == 4) s.insert("CRC-32 chunk");
      const uint8_t t = c.frame.type;
      if (t != wire::kHeaderChunk && t != wire::kBaseChunk && t != wire::kLevelChunk && t != wire::kEndChunk)
        s.insert("unknown chunk");
    }
    if (info.version >= wire::kCompactFramingVersion) {
      if (!(b[chunks[0].payload()] & wire::kHeaderSourceCounts)) s.insert("source counts omitted");
      if (2 * info.levels[0].edges > 3 * info.levels[0].triangles) s.insert("boundary edges");
      for (int l = 1; l <= info.level_count; ++l) {
        const LevelParams& p = info.levels[l].params;
        s.insert(p.tangent_step == p.step ? "one step for both" : "own tangent step");
      }
    }
  }
  for (const char* feature : {"butterfly level", "midpoint level", "all-vector odd", "flagged odd", "scalar even",
                              "vector even", "flagged odd vector", "several components", "explicit apex", "explicit seed",
                              "front-neighbour apex"}) {
    CAPTURE(feature);
    CHECK(seen[2].count(feature) == 1);
  }
  for (const char* feature : {"several components", "front-neighbour apex", "apex along the front", "explicit seed",
                              "predictor mode 0", "predictor mode 1", "predictor mode 2"}) {
    CAPTURE(feature);
    CHECK(seen[3].count(feature) == 1);
  }
  // Versions 2 and 3 never leave the first context; version 4 uses the others.
  for (int v : {2, 3}) CHECK(seen[v].count("boundary context") + seen[v].count("fan context") == 0);
  for (const char* feature : {"several components", "front-neighbour apex", "apex along the front", "explicit seed",
                              "predictor mode 0", "predictor mode 1", "predictor mode 2", "boundary context",
                              "fan context"}) {
    CAPTURE(feature);
    CHECK(seen[4].count(feature) == 1);
  }
  for (int v : {3, 4})
    for (int mode = 0; mode < 3; ++mode) CHECK(seen[v].count("degree order, mode " + std::to_string(mode)) == 0);
  for (const char* feature : {"several components", "degree order, mode 0", "degree order, mode 1",
                              "degree order, mode 2", "boundary context", "fan context"}) {
    CAPTURE(feature);
    CHECK(seen[5].count(feature) == 1);
  }
  for (const char* feature : {"several components", "boundary context", "fan context", "butterfly level",
                              "midpoint level", "all-vector odd", "flagged odd vector", "scalar even", "vector even",
                              "two-byte chunk length", "unknown chunk", "source counts omitted", "boundary edges",
                              "one step for both", "own tangent step", "degree order, mode 1", "degree order, mode 2",
                              "CRC-32 chunk"}) {
    CAPTURE(feature);
    CHECK(seen[6].count(feature) == 1);
  }
  for (const char* feature : {"curve level", "chain through both ends", "chain through one end", "no chain",
                              "vertex of three", "boundary edges", "butterfly level", "midpoint level", "scalar even"}) {
    CAPTURE(feature);
    CHECK(seen[7].count(feature) == 1);
  }
}
