// TriangleBVH::intersect_line time on a real mesh, with a checksum of every hit (face, t,
// barycentrics), so two builds of the BVH code can be compared for identical answers as
// well as speed. Queries: lines through area samples of the mesh, pushed off the surface by
// up to 0.1 % of the diagonal, along the (jittered) face normal, within +-2 % of the
// diagonal (as the remesher's piercing casts them). One thread.
//   g++ -O3 -ffp-contract=off -std=c++20 -I. bench/perf14/line_queries.cpp codec/geometry/bvh.cpp \
//       codec/geometry/sampling.cpp build/libnmsh_common.a -ltbb -o /tmp/line_queries
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/geometry/sampling.h"
#include "common/mesh_io.h"
#include "common/parallel.h"

int main(int argc, char** argv) {
  if (argc < 2) return 1;
  nmsh::Mesh m;
  std::string err;
  if (!nmsh::read_mesh(argv[1], m, err)) return 1;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const nmsh::ThreadLimit limit(1);
  const double diag = nmsh::bounding_box(m.positions).diagonal();
  std::vector<nmsh::Vec3> q;
  std::vector<uint32_t> face;
  nmsh::sample_surface(m, 300000, 5, q, &face);
  nmsh::Rng rng(9);
  std::vector<nmsh::Vec3> dir(q.size());
  for (size_t i = 0; i < q.size(); ++i) {
    const nmsh::Tri& t = m.triangles[face[i]];
    const nmsh::Vec3 n = nmsh::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
    const nmsh::Vec3 j{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
    dir[i] = n / std::max(nmsh::norm(n), 1e-300) + j * 0.3;
    q[i] = q[i] + j * (0.002 * diag);
  }
  const nmsh::TriangleBVH bvh(m);
  std::vector<nmsh::TriangleBVH::LineHit> hits;
  double best = 1e9;
  uint64_t h = 0;
  size_t total = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    h = 0xcbf29ce484222325ULL;
    total = 0;
    for (size_t i = 0; i < q.size(); ++i) {
      const double reach = 0.02 * diag / nmsh::norm(dir[i]);
      bvh.intersect_line(q[i], dir[i], -reach, reach, hits);
      total += hits.size();
      for (const auto& x : hits) {  // the fields, not the padding
        const auto mix = [&](const void* p, size_t n) {
          for (size_t k = 0; k < n; ++k) h = (h ^ static_cast<const unsigned char*>(p)[k]) * 0x100000001b3ULL;
        };
        mix(&x.face, sizeof x.face);
        mix(&x.t, sizeof x.t);
        mix(x.b, sizeof x.b);
      }
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("%s: %zu lines, %zu hits: %.3f s (%016llx)\n", argv[1], q.size(), total, best,
              static_cast<unsigned long long>(h));
  return 0;
}
