// The base grid step that puts a mesh's flat parts on the grid. Where a mesh is its own
// base (nmenc's input-as-base candidate), its surface error is the quantization error of
// its vertices across their faces, and on CAD meshes that error swings by 4 dB within a 2 %
// change of the step (rotor_small near 500 cells per side: 68.5 to 72.6 dB at equal bytes),
// as planes at regular offsets fall on or between grid planes.
#pragma once
#include "common/mesh.h"
#include "common/vec3.h"

namespace nmsh {

// Of the steps in [step (1 - window), step], the one whose grid (from `origin`) moves the
// vertices least across their faces relative to the step's own nominal error: the smallest
// area-weighted mean of (displacement . face normal)^2 / step^2. `step` itself on a tie
// (smooth meshes, where every step's relative error is about the same). `candidates` >= 1.
double aligned_grid_step(const Mesh& mesh, const Vec3& origin, double step, double window = 0.03,
                         int candidates = 24);

}  // namespace nmsh
