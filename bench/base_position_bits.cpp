// Base position bits per vertex when each input mesh is coded as its own base mesh: the
// best of the writer's nine predictors in birth order (format version 4) and in the degree
// order (version 5), from the range coder's cost model (-log2 of each modelled bit, direct
// bits at 1). Positions on a grid of the bounding-box diagonal / DIV (default 4096).
//
// Not built by CMake; by hand, after a build:
//   g++ -O2 -std=c++20 -I. bench/base_position_bits.cpp build/libnmsh_common.a \
//       build/libnmsh_decoder.a -o /tmp/base_position_bits && /tmp/base_position_bits MESH...
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "codec/remesh/coder_cost.h"
#include "common/mesh_io.h"
#include "format/base_coding.h"

using namespace nmsh;

int main(int argc, char** argv) {
  const double cells = std::getenv("DIV") ? std::atof(std::getenv("DIV")) : 4096;
  double total[2] = {0, 0};
  std::printf("%-28s %8s %8s %8s %8s %8s\n", "mesh", "V", "conn", "birth", "degree", "change");
  for (int i = 1; i < argc; ++i) {
    Mesh m;
    std::string err;
    std::vector<Tri> tris;
    std::vector<uint32_t> order;
    if (!read_mesh(argv[i], m, err) || m.positions.size() < 3 ||
        !coding::base_traversal_order(m.triangles, uint32_t(m.positions.size()), &tris, &order, 5))
      continue;  // not a manifold base: the encoder repairs it first
    Vec3 lo = m.positions[0], hi = lo;
    for (const Vec3& p : m.positions) lo = vmin(lo, p), hi = vmax(hi, p);
    const double step = norm(hi - lo) > 0 ? norm(hi - lo) / cells : 1;
    std::vector<IVec3> grid;
    for (uint32_t v : order) {
      const Vec3 g = (m.positions[v] - lo) / step;
      grid.push_back({int32_t(std::lround(g.x)), int32_t(std::lround(g.y)), int32_t(std::lround(g.z))});
    }
    coding::ChunkModels models;
    CostingCoder conn;
    std::vector<coding::VertexBirth> births;
    std::vector<uint32_t> same;
    coding::code_base_connectivity(conn, models, uint32_t(grid.size()), tris, &same, &births, 5);
    const coding::Parallelograms pg(tris, grid.size());
    double best[2] = {1e300, 1e300};
    for (uint8_t order_kind = 0; order_kind <= 1; ++order_kind)
      for (uint8_t mode = 0; mode <= coding::BasePredictor::kChosen; ++mode)
        for (uint8_t damping = 2; damping <= 4; ++damping) {
          coding::ChunkModels M = models;
          CostingCoder c;
          std::vector<IVec3> g = grid;
          coding::code_base_positions(c, M, tris, births, {damping, mode, order_kind}, g, &pg);
          best[order_kind] = std::min(best[order_kind], c.bits);
        }
    total[0] += best[0];
    total[1] += std::min(best[0], best[1]);
    const std::string path = argv[i];
    const double V = double(grid.size());
    std::printf("%-28s %8zu %8.2f %8.2f %8.2f %+7.1f%%\n", path.substr(path.find_last_of('/') + 1).c_str(),
                grid.size(), conn.bits / V, best[0] / V, best[1] / V, 100 * (best[1] / best[0] - 1));
  }
  std::printf("total position bytes: birth order %.0f, the writer's choice of both %.0f (%+.2f %%)\n", total[0] / 8,
              total[1] / 8, 100 * (total[1] / total[0] - 1));
}
