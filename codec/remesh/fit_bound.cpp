#include "codec/remesh/fit_bound.h"

#include <algorithm>
#include <cmath>

#include "codec/geometry/bvh.h"
#include "common/parallel.h"

namespace nmsh {

void bound_fit_moves(const Mesh& input, const LevelTopology& fine, const std::vector<Vec3>& origin,
                     const std::vector<Vec3>& dir, const std::vector<double>& c0, int threads, std::vector<double>* c) {
  const size_t FV = fine.vertex_count;
  Mesh S;
  S.positions.resize(FV);
  for (size_t i = 0; i < FV; ++i) S.positions[i] = origin[i] + dir[i] * c0[i];
  S.triangles = fine.triangles;
  const TriangleBVH remesh(S);
  const size_t NI = input.positions.size();
  std::vector<std::pair<uint32_t, double>> foot(NI);
  parallel_for(NI, threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const TriangleBVH::Closest q = remesh.closest_point(input.positions[k]);
      foot[k] = {q.face, q.face == UINT32_MAX ? 0.0 : std::sqrt(q.dist2)};
    }
  });
  std::vector<double> reach(FV, 0.0);
  for (const auto& [f, d] : foot)
    if (f != UINT32_MAX)
      for (uint32_t v : S.triangles[f]) reach[v] = std::max(reach[v], d);
  for (size_t i = 0; i < FV; ++i) {
    const double m = (*c)[i] - c0[i];
    if (std::fabs(m) > reach[i]) (*c)[i] = c0[i] + std::copysign(reach[i], m);
  }
}

}  // namespace nmsh
