// TriangleBVH build and closest-point query time on a real mesh, with a checksum of every
// answer (face, point, distance) so that two builds of the BVH code can be compared for
// identical results as well as speed. Queries: area samples of the mesh itself pushed off
// the surface by up to 0.1 % of the diagonal (as the remesher's quadrature points and the
// distance's samples are), unbounded (the remesher) and bounded by the previous answer
// (the distance's Morton-ordered chunks). Queries run on one thread (the time is the code's,
// not the pool's); the build on THREADS workers (default every core).
//
// Not built by CMake; by hand, after a build:
//   g++ -O2 -std=c++20 -I. bench/bvh_queries.cpp build/libnmsh_geometry.a build/libnmsh_common.a \
//       -ltbb -o /tmp/bvh_queries && /tmp/bvh_queries MESH [REPEATS [THREADS]]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/geometry/sampling.h"
#include "common/mesh_io.h"
#include "common/parallel.h"

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

uint64_t mix(uint64_t h, const void* p, size_t n) {  // FNV-1a over the bytes
  const auto* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ULL;
  return h;
}

uint64_t mix(uint64_t h, const nmsh::TriangleBVH::Closest& c) {
  h = mix(h, &c.face, sizeof c.face);
  h = mix(h, &c.point, sizeof c.point);
  h = mix(h, c.b, sizeof c.b);
  return mix(h, &c.dist2, sizeof c.dist2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bvh_queries MESH [REPEATS]\n");
    return 1;
  }
  nmsh::Mesh m;
  std::string err;
  if (!nmsh::read_mesh(argv[1], m, err)) {
    std::fprintf(stderr, "bvh_queries: error: %s\n", err.c_str());
    return 1;
  }
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const nmsh::ThreadLimit limit(argc > 3 ? std::atoi(argv[3]) : 0);
  const double diag = nmsh::bounding_box(m.positions).diagonal();
  std::vector<nmsh::Vec3> q;
  nmsh::sample_surface(m, 500000, 7, q);
  nmsh::sort_morton(q);
  nmsh::Rng rng(3);
  for (nmsh::Vec3& p : q)
    p = p + nmsh::Vec3{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5} * (0.002 * diag);
  double best_build = 1e9, best_free = 1e9, best_bound = 1e9;
  uint64_t h_free = 0, h_bound = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    nmsh::TriangleBVH bvh(m);
    best_build = std::min(best_build, since(t0));
    t0 = Clock::now();
    uint64_t h = 0xcbf29ce484222325ULL;
    for (const nmsh::Vec3& p : q) h = mix(h, bvh.closest_point(p));
    best_free = std::min(best_free, since(t0));
    h_free = h;
    t0 = Clock::now();
    h = 0xcbf29ce484222325ULL;
    nmsh::Vec3 prev = q[0];
    for (const nmsh::Vec3& p : q) {
      nmsh::TriangleBVH::Closest c = bvh.closest_point(p, nmsh::norm2(p - prev) * (1 + 1e-9));
      if (c.face == UINT32_MAX) c = bvh.closest_point(p);
      prev = c.point;
      h = mix(h, c);
    }
    best_bound = std::min(best_bound, since(t0));
    h_bound = h;
  }
  std::printf("%s: %zu triangles, %zu queries: build %.3f s, unbounded %.3f s (%016llx), bounded %.3f s (%016llx)\n",
              argv[1], m.triangles.size(), q.size(), best_build, best_free, static_cast<unsigned long long>(h_free),
              best_bound, static_cast<unsigned long long>(h_bound));
  return 0;
}
