// Normal remesher (paper §3-4): turns a parameterized input into a quantized
// normal-mesh pyramid, level by level, in closed loop with the decoder's own
// reconstruction (format/reconstruct.h), so quantization error never accumulates.
//
//   INM  interpolating normal mesh: odd vertices are the pierce points (§2.1)
//   VNM  variational normal mesh: least squares along fixed normal lines (Eq. 2)
//   VVM  unconstrained variational mesh: 3-vector offsets everywhere (the error floor)
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/param/parameterization.h"
#include "codec/remesh/base_grid_choice.h"
#include "format/pyramid.h"

namespace nmsh {

enum class RemeshMethod { INM, VNM, VVM };
const char* method_name(RemeshMethod m);
bool parse_method(const std::string& s, RemeshMethod* m);

struct RemeshOptions {
  RemeshMethod method = RemeshMethod::VNM;
  int levels = 0;           // 0: automatic (finest level about as many triangles as the input)
  double aperture = 0.2;    // accepted pierce points lie within aperture x edge length
                            // (parametric) of the parametric midpoint
  // ... or within the aperture around the foot of the predicted point on R, and within
  // foot_reach x aperture of the midpoint (0: off). After a VNM solve the vertices no
  // longer interpolate R and the lines land next to the midpoint's surface point (horse
  // VNM: non-normals 1.15 % -> 0.93 %, RMS unchanged).
  double foot_reach = 1.5;
  // Every remesh triangle keeps a parameter area of at least this fraction of its nominal
  // area (its base face's / 4^level): pierce points that would fold or squash the
  // parameter domain fall back to the parametric midpoint (pierce.h, untangle_level).
  double min_param_area = 0.25;
  // VNM fits the symmetric closest-point (Metro) energy instead of the paper's
  // |R(p(sample)) - S(sample)|^2: a distorted parameter domain then cannot pull vertices
  // off R (cow -q 95, 5 levels: 73.5 -> 78.2 dB; elephant-with-holes 64.7 -> 70.9 dB;
  // fandisk -q 60: 0.6 dB worse at equal bytes). false: the paper's energy.
  bool closest_point_fit = true;
  // VNM: bound each vertex's move along its line by how far the input stands off the
  // interpolating level around it (fit_bound.h), so a vertex never leaves the surface by
  // more than the interpolating mesh already missed there; a vertex whose line missed the
  // surface and stays off it goes back to its interpolating point (a vector).
  bool bound_fit_moves = true;
  // Creases: input edges with a dihedral angle above this (the parameterization's
  // ParamOptions::feature_angle_deg, which keeps them on base edges). An odd vertex of an
  // edge that runs along such a base edge is placed on the crease, R(parametric midpoint),
  // as a boundary edge's is, so every level keeps the crease sharp instead of letting a
  // pierce point round it (fandisk, 5 levels at one step: 74.8 -> 84.5 dB, Hausdorff
  // 0.42 -> 0.17 % of the diagonal, fewer bytes). <= 0: off.
  double crease_angle_deg = 60;
  // Quantization steps in model units. step <= 0: 1e-7 of the bounding-box diagonal
  // (near lossless: for remeshing studies). level_steps overrides per level.
  double step = 0;
  std::vector<double> level_steps;
  double tangent_step_factor = 1.0;  // tangential step = factor x normal step
  double rounding_offset = 0.5;      // quantizer dead zone: 0.5 plain rounding
  int vnm_levels = 0;                // VNM only on the finest N levels, INM below (0: all)
  OddPredictor predictor = OddPredictor::Butterfly;  // what coded normal offsets count from
  bool adaptive_predictor = true;  // butterfly: per level, fall back to the midpoint if cheaper
  int format_version = 5;          // the stream's: fixes the base's traversal order
  double base_step = 0;              // base grid step; <= 0: same as the level-1 step
  // The base is the final surface (the input as its own base): no refinement levels (the
  // stream is the quantized base, in the input's own connectivity), and the base step,
  // up to 3 % coarser, that puts its flat parts on the grid (codec/remesh/grid_alignment.h).
  bool base_only = false;
  BaseGridFreedom base_freedom;  // base_only: grid points chosen for their bits (base_grid_choice.h)
  int max_quadrature_side = 12;      // quadrature: m x m sub-triangles per triangle,
  int min_quadrature_side = 2;       // m from the input/remesh triangle-count ratio
  int threads = 0;  // 0: every core; the output does not depend on it
  bool verbose = false;
  std::function<void(int level, int levels)> on_level;  // called as each level starts (progress)
};

struct RemeshLevelStats {
  int level = 0;
  size_t vertices = 0, triangles = 0;
  size_t non_normal = 0;        // odd vertices with a 3-vector coefficient
  size_t no_chart = 0;          // odd vertices whose edge had no common chart (placed by closest point)
  size_t untangled = 0;         // pierce points moved back to the midpoint to keep the domain unfolded
  size_t on_curve = 0, curve_edges = 0;  // of the boundary and crease edges, those placed in their normal plane
  size_t on_line = 0;  // VNM level: missed or reverted pierce points started on their normal line
  size_t left_line = 0;  // of those, put back off their line by the fit's bound (fit_bound.h)
  size_t quadrature_skipped = 0;  // remesh triangles the quadrature could not map
  int cg_iterations = 0;
  double seconds = 0;
};

struct RemeshResult {
  QuantizedPyramid pyramid;
  std::vector<Mesh> levels;                       // decoded meshes, level 0 (base) .. L
  std::vector<std::vector<uint8_t>> vertex_kind;  // per level: 0 even/base, 1 normal odd, 2 non-normal odd
  std::vector<RemeshLevelStats> stats;            // stats[l-1] for level l
  std::vector<ParamPoint> finest_params;          // parameter point of each finest-level vertex
  double seconds = 0;
};

// Automatic level count: the smallest L with base_triangles * 4^L >= input_triangles.
int auto_levels(size_t base_triangles, size_t input_triangles);

// `bvh` must be built over param.input(). False with a one-line message on failure.
bool remesh(const Parameterization& param, const TriangleBVH& bvh, const RemeshOptions& opt, RemeshResult* out,
            std::string* error);

}  // namespace nmsh
