// The bound on the variational fit's moves (RemeshOptions::bound_fit_moves). The fit moves
// a vertex along its normal line to the least-squares optimum; near a feature the level
// cannot resolve (a small boss, a thin rib) that is far off the surface, and the maximum
// error grows where the mean falls (a printer bed: a cluster of vertices 0.3-0.8 mm out,
// 14x Draco's Hausdorff distance). Each move is bounded by how far the input stands off
// the interpolating level around the vertex: the largest distance of the input vertices
// whose closest point on that level lies on one of the vertex's triangles. A vertex then
// never leaves the surface by more than the interpolating mesh already missed there.
#pragma once
#include <vector>

#include "common/mesh.h"
#include "format/refine.h"

namespace nmsh {

// `fine`: the level's topology; vertex i of the interpolating level at origin[i] +
// dir[i] * c0[i], of the fit at origin[i] + dir[i] * (*c)[i]. Clamps every (*c)[i] - c0[i]
// to [-reach_i, reach_i] (reach_i above, from `input`'s vertices).
void bound_fit_moves(const Mesh& input, const LevelTopology& fine, const std::vector<Vec3>& origin,
                     const std::vector<Vec3>& dir, const std::vector<double>& c0, int threads, std::vector<double>* c);

}  // namespace nmsh
