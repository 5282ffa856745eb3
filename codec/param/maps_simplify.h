// MAPS simplification (Lee et al. 1998): rounds of independent sets of half-edge collapses
// that turn the input into a coarse base mesh, carrying every input vertex along as
// (base face, barycentrics) through conformal flattening of each removed vertex's 1-ring.
//
// Topology never changes (link condition, valence guards); boundary loops stay loops and
// boundary vertices only slide along the boundary. Feature edges (dihedral angle above a
// threshold, in chains) are treated like boundary: a feature vertex is removed only by a
// collapse along its feature line, with each side flattened to a half disk, so feature
// points stay on base edges. Feature corners and endpoints are never removed.
#pragma once
#include <string>
#include <vector>

#include "codec/param/parameterization.h"
#include "common/mesh.h"

namespace nmsh {

struct SimplifyOptions {
  int target_vertices = 0;               // 0: stop where the guards stop
  double feature_angle_deg = 60;         // dihedral angle that makes an edge a feature; <= 0: none
  int min_feature_chain = 4;             // shorter feature chains are noise, ignored
  int max_valence = 12;                  // bound on the removed vertex and on the result
  double max_normal_change_deg = 50;     // new face vs. the face it replaces
  double min_triangle_quality = 0.15;    // 4*sqrt(3)*area / sum of squared edges, of new faces
  double min_constraint_angle_deg = 120; // boundary/feature vertex kept if its lines turn more
  double max_surface_deviation_deg = 70; // input vertex normal vs. the base face it maps to
  // A new base face may not exceed this multiple of the mean face area of the current
  // mesh (MAPS keeps base triangles of similar area: the remesher refines every face
  // alike, so one large face is undersampled); <= 0: no limit.
  double max_area_ratio = 3;
  // Input vertices that stay in the base mesh (size = input vertices, or empty for none).
  // build_maps_parameterization keeps the vertices around a fold here and simplifies again.
  std::vector<uint8_t> keep;
  // Worker threads (0: every core, within the process's ThreadLimit); the result is the
  // same for any count.
  int threads = 0;
  bool verbose = false;
};

struct SimplifyResult {
  Mesh base;                          // positions = input positions of the surviving vertices
  std::vector<uint32_t> origin;       // base vertex -> input vertex
  std::vector<ParamPoint> params;     // input vertex -> base face + barycentrics
  std::vector<uint8_t> constrained;   // input vertex on a boundary or feature line (or locked)
  std::vector<std::array<uint32_t, 2>> base_feature_edges;  // base vertex pairs
  size_t feature_edges = 0;           // input feature edges kept after the chain filter
  int rounds = 0;
};

// Simplify a validated manifold mesh. False with a one-line `error` only when the input
// cannot be processed (empty, non-manifold vertex fan).
bool maps_simplify(const Mesh& input, const SimplifyOptions& opt, SimplifyResult& out, std::string& error);

}  // namespace nmsh
