// The bound on the variational fit's moves (RemeshOptions::bound_fit_moves). The fit moves
// a vertex along its normal line to the least-squares optimum; near a feature the level
// cannot resolve (a small boss, a thin rib) that is far off the surface, and the maximum
// error grows where the mean falls (a printer bed: a cluster of vertices 0.3-0.8 mm out,
// 14x Draco's Hausdorff distance). Each move is bounded by how far the input stands off
// the interpolating level around the vertex: the largest distance of the input vertices
// whose closest point on that level lies on one of the vertex's triangles. A vertex then
// never leaves the surface by more than the interpolating mesh already missed there.
//
// A vertex whose normal line missed the surface starts on the line at the point nearest
// its interpolating position, which may be far off the surface (a line grazing a curved
// flank: 0.2 % of the diagonal on a rotational CAD part, 32x Draco's Hausdorff distance at
// 94 dB). Such a vertex keeps its line only if its fitted point lies within its reach (plus
// half a quantization step) of the input; otherwise it leaves its line and goes back to
// its interpolating position, coded as a vector.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/geometry/bvh.h"
#include "common/mesh.h"
#include "format/refine.h"

namespace nmsh {

struct FitLines {
  const std::vector<Vec3>& origin;  // vertex i of the fit at origin[i] + dir[i] * c[i]
  const std::vector<Vec3>& dir;
  const std::vector<double>& c0;    // the start on the line
  const std::vector<Vec3>& interp;  // the interpolating level's vertex (on its line unless off_line)
  const std::vector<uint8_t>& off_line;  // the line does not pass through interp[i]
};

// `fine`: the level's topology, `input_bvh` the input's. Clamps every (*c)[i] - c0[i] to
// [-reach_i, reach_i] (reach_i above, from `input`'s vertices on the interpolating level
// `interp`). Sets (*leave)[i] = 1 for each off-line vertex whose clamped point lies farther
// than reach_i + slack from the input (0 for every other vertex); returns their count.
size_t bound_fit_moves(const Mesh& input, const TriangleBVH& input_bvh, const LevelTopology& fine,
                       const FitLines& lines, double slack, int threads, std::vector<double>* c,
                       std::vector<uint8_t>* leave);

}  // namespace nmsh
