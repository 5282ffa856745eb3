// One mesh-reader fuzz input: parses it from an exact-size heap copy (any read past the
// end is an ASan error) and checks what mesh_io.h promises of a successful read: every
// index in range, every coordinate finite; of a failed one: a one-line error naming
// the file. Shared by the libFuzzer targets (fuzz_read_mesh.cpp) and the corpus replay
// test (tests/format/test_fuzz_replay.cpp).
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "common/mesh_io.h"

namespace nmsh::fuzz {

#define NMSH_FUZZ_READ_CHECK(cond)                                                   \
  do {                                                                               \
    if (!(cond)) {                                                                   \
      std::fprintf(stderr, "fuzz_read: invariant failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                  \
    }                                                                                \
  } while (0)

inline void fuzz_read(MeshFormat fmt, const uint8_t* data, size_t size) {
  std::unique_ptr<uint8_t[]> exact(new uint8_t[size ? size : 1]);
  if (size) std::memcpy(exact.get(), data, size);
  Mesh m;
  std::string error;
  if (read_mesh_from_memory("input", fmt, exact.get(), size, m, error)) {
    for (const Vec3& p : m.positions) NMSH_FUZZ_READ_CHECK(is_finite(p));
    for (const Tri& t : m.triangles)
      for (int k = 0; k < 3; ++k) NMSH_FUZZ_READ_CHECK(t[k] < m.positions.size());
  } else {
    NMSH_FUZZ_READ_CHECK(error.rfind("input: ", 0) == 0);
    NMSH_FUZZ_READ_CHECK(error.find('\n') == std::string::npos);
  }
}

}  // namespace nmsh::fuzz
