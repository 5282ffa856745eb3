// The least-squares problem of the paper's Eq. (2) on one level: minimize
//   || R o p - S ||^2  over the remesh S = sum_i phi_i x_i (piecewise-linear hats),
// with R o p evaluated by midpoint quadrature on every remesh triangle (m x m
// sub-triangles, the parameter point of each sample interpolated in a common chart).
// VNM restricts x_i = origin_i + c_i * dir_i (normal lines); VVM frees x_i.
// The mass matrix lives on the mesh's vertices and edges (flat arrays); the SPD system
// is solved by Eigen's Jacobi-preconditioned conjugate gradients, with checked
// convergence (a sparse LDL^T factorization when it fails), which converges fast
// because a mass matrix is well conditioned.
#pragma once
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/param/parameterization.h"
#include "format/refine.h"

namespace nmsh {

struct SolveStats {
  size_t skipped_triangles = 0;  // no common chart for a triangle's corners
  int iterations = 0;             // CG iterations (the most of any right-hand side)
  int unconverged = 0;            // right-hand sides CG did not converge on (1000 iterations)
  int factorizations = 0;         // ... solved again by sparse LDL^T
  double solve_seconds = 0;       // the linear solve (not the quadrature)
};

// With `closest` (the BVH of R), the fit is the symmetric closest-point energy instead of
// R(p(sample)): see assemble() in the .cpp.
// VNM. `c` holds the initial coefficients on entry (also the weak regularization
// target for vertices the quadrature does not see) and the solution on exit. Vertices
// with fixed[i] != 0 (when `fixed` is given) keep their c: the others are solved with
// them as boundary conditions.
void solve_normal_lines(const Parameterization& param, const LevelTopology& topo, const std::vector<ParamPoint>& U,
                        const std::vector<Vec3>& origin, const std::vector<Vec3>& dir, int quad_side, int threads,
                        std::vector<double>* c, SolveStats* stats, const std::vector<uint8_t>* fixed = nullptr,
                        const TriangleBVH* closest = nullptr);

// VVM: free 3-vector offsets `c` from `origin` (initial values on entry).
void solve_free(const Parameterization& param, const LevelTopology& topo, const std::vector<ParamPoint>& U,
                const std::vector<Vec3>& origin, int quad_side, int threads, std::vector<Vec3>* c,
                SolveStats* stats);

}  // namespace nmsh
