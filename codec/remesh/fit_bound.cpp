#include "codec/remesh/fit_bound.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "common/parallel.h"

namespace nmsh {

size_t bound_fit_moves(const Mesh& input, const TriangleBVH& input_bvh, const LevelTopology& fine,
                       const FitLines& lines, double slack, int threads, std::vector<double>* c,
                       std::vector<uint8_t>* leave) {
  const size_t FV = fine.vertex_count;
  Mesh S;
  S.positions.assign(lines.interp.begin(), lines.interp.begin() + FV);
  S.triangles = fine.triangles;
  const TriangleBVH level(S);
  const size_t NI = input.positions.size();
  std::vector<std::pair<uint32_t, double>> foot(NI);
  parallel_for(NI, threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const TriangleBVH::Closest q = level.closest_point(input.positions[k]);
      foot[k] = {q.face, q.face == UINT32_MAX ? 0.0 : std::sqrt(q.dist2)};
    }
  });
  std::vector<double> reach(FV, 0.0);
  for (const auto& [f, d] : foot)
    if (f != UINT32_MAX)
      for (uint32_t v : S.triangles[f]) reach[v] = std::max(reach[v], d);
  leave->assign(FV, 0);
  std::atomic<size_t> left{0};
  parallel_for(FV, threads, [&](size_t b, size_t e) {
    size_t n = 0;
    for (size_t i = b; i < e; ++i) {
      const double m = (*c)[i] - lines.c0[i];
      if (std::fabs(m) > reach[i]) (*c)[i] = lines.c0[i] + std::copysign(reach[i], m);
      if (!lines.off_line[i]) continue;
      const Vec3 p = lines.origin[i] + lines.dir[i] * (*c)[i];
      const double lim = reach[i] + slack;
      if (input_bvh.closest_point(p).dist2 > lim * lim) (*leave)[i] = 1, ++n;
    }
    left += n;
  });
  return left;
}

}  // namespace nmsh
