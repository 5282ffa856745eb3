// Fold-safe relaxation of a parameterization over a base mesh: each free input vertex moves
// toward the mean-value-weighted average (weights from the input's 3D geometry) of its
// neighbours, in a hinge chart that holds its whole 1-ring. A move is kept only if no
// incident triangle ends up folded (or, on a folded 1-ring, if it unfolds some), so the
// relaxation never creates folds and repairs existing ones when it can.
#pragma once
#include <vector>

#include "codec/param/base_charts.h"
#include "common/mesh.h"

namespace nmsh {

struct SmoothingReport {
  int sweeps = 0;
  size_t moves = 0;  // accepted vertex moves, all sweeps
};

// `fixed`: per input vertex, 1 if it must not move (base vertices, boundary, features).
// A sweep moves blocks of 256 consecutive vertices colour class by colour class (no two
// blocks of a class hold movable vertices that share a triangle), a class's blocks on
// `threads` workers (0: every core within the process's ThreadLimit), each block in index
// order: the same result for any thread count. A mesh of fewer than `min_blocks` blocks is
// one block (the index-order sweep on one core: under 16k vertices it takes milliseconds).
constexpr uint32_t kSmoothingMinBlocks = 64;
SmoothingReport smooth_parameterization(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed,
                                        int sweeps, std::vector<ParamPoint>& params, int threads = 0,
                                        uint32_t min_blocks = kSmoothingMinBlocks);

// Stretch-minimizing relaxation (Yoshizawa, Belyaev, Seidel 2004) measured in face units
// (param_stretch.h): `rounds` times, divide each neighbour's weight by its vertex's L2
// stretch, then `sweeps` Gauss-Seidel sweeps (colour order, as above) toward the reweighted average, a move (halved
// up to 3 times) kept only if no incident triangle folds and the Sander L2 energy of the
// incident triangles drops. Spreads out regions the simplification compressed.
SmoothingReport minimize_stretch(const Mesh& input, const BaseCharts& charts, const std::vector<uint8_t>& fixed,
                                 int rounds, int sweeps, std::vector<ParamPoint>& params, int threads = 0,
                                 uint32_t min_blocks = kSmoothingMinBlocks);

}  // namespace nmsh
