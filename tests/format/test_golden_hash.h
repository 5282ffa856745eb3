// The hash recorded for golden files (corpus/golden/hashes.txt): FNV-1a 64 over the
// decoded mesh, positions as the little-endian bytes of each double (x, y, z per
// vertex, in order) followed by the triangles as little-endian uint32 triples.
#pragma once
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <string>

#include "common/mesh.h"

namespace nmsh::testing {

inline uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

inline uint64_t golden_hash(const Mesh& m) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (const Vec3& p : m.positions)
    for (int d = 0; d < 3; ++d) {
      const double x = p[d];
      uint64_t u;
      std::memcpy(&u, &x, 8);
      uint8_t b[8];
      for (int i = 0; i < 8; ++i) b[i] = uint8_t(u >> (8 * i));
      h = fnv1a(h, b, 8);
    }
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      uint8_t b[4];
      for (int i = 0; i < 4; ++i) b[i] = uint8_t(t[k] >> (8 * i));
      h = fnv1a(h, b, 4);
    }
  return h;
}

inline std::string hex64(uint64_t h) {
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)h);
  return b;
}

}  // namespace nmsh::testing
