// EdgeMap (format/edge_map.h): the base traversal's directed-edge lookups, checked against
// std::map over many edges (growth from empty, as the decoder grows it, and reserved).
#include <doctest/doctest.h>

#include <map>
#include <random>

#include "format/edge_map.h"

using nmsh::coding::EdgeMap;

TEST_CASE("EdgeMap finds what was inserted, refuses duplicates, and reports absent keys") {
  for (const bool reserved : {false, true}) {
    CAPTURE(reserved);
    EdgeMap m;
    if (reserved) m.reserve(30000);
    std::map<uint64_t, uint32_t> ref;
    std::mt19937 rng(7);
    std::uniform_int_distribution<uint32_t> vertex(0, 5000);  // many repeats: duplicates
    for (uint32_t i = 0; i < 30000; ++i) {
      const uint64_t key = uint64_t(vertex(rng)) << 32 | vertex(rng);
      const bool fresh = ref.emplace(key, i).second;
      CHECK(m.insert(key, i) == fresh);
    }
    for (const auto& [key, value] : ref) CHECK(m.find(key) == value);  // first insert kept
    CHECK(m.find(uint64_t(6000) << 32 | 1) == EdgeMap::kAbsent);
    CHECK_FALSE(m.contains(uint64_t(1) << 32 | 6000));
    // The largest vertex numbers a base may have (below 2^31).
    const uint64_t top = uint64_t(0x7FFFFFFF) << 32 | 0x7FFFFFFE;
    CHECK(m.insert(top, 9));
    CHECK(m.find(top) == 9);
  }
  EdgeMap empty;
  CHECK(empty.find(0) == EdgeMap::kAbsent);
}
