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
#include <unordered_set>
#include <vector>

#include "codec/param/parameterization.h"
#include "common/mesh.h"

namespace nmsh {

struct SimplifyCheckpoints;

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
  // Not owned. With no target and no kept vertices: filled with round-start states (cleared
  // first). With a target and no kept vertices: the last state of the same input and
  // rounds options with at least target_vertices left is resumed from (the same result).
  SimplifyCheckpoints* checkpoints = nullptr;
  // The options the rounds depend on (all but the target, threads, verbosity, checkpoints).
  bool same_rounds(const SimplifyOptions& o) const {
    return feature_angle_deg == o.feature_angle_deg && min_feature_chain == o.min_feature_chain &&
           max_valence == o.max_valence && max_normal_change_deg == o.max_normal_change_deg &&
           min_triangle_quality == o.min_triangle_quality && min_constraint_angle_deg == o.min_constraint_angle_deg &&
           max_surface_deviation_deg == o.max_surface_deviation_deg && max_area_ratio == o.max_area_ratio &&
           keep == o.keep;
  }
};

// Round-start states of an automatic simplification, from which a later one with a target
// base size resumes instead of starting over (SimplifyOptions::checkpoints). A run with
// target T goes through the same rounds as the automatic one while more than T vertices
// are left, so resuming at the last round start with at least T vertices gives exactly
// the result of running from scratch. A state is a ladder rung: taken at a round start
// with at most a quarter of the input's vertices left, and at most 1/kRungRatio of the
// previous rung's; the last kRungs are kept (each about 40 bytes per input vertex).
struct SimplifyCheckpoints {
  static constexpr double kRungRatio = 1.5;
  static constexpr size_t kRungs = 4;
  struct State {
    size_t alive = 0;
    uint32_t round = 0;
    size_t faces = 0;                              // face slots (alive or not) so far
    std::vector<uint32_t> face_ids;                // alive faces, ascending ...
    std::vector<Tri> face_tris;                    // ... their corners ...
    std::vector<uint32_t> pts_start, pts;          // ... and the points they carry
    std::vector<uint32_t> vf_start, vf;            // vertex -> alive faces, in order
    std::vector<uint32_t> pt_face, stamp;
    std::vector<std::array<double, 3>> pt_bary;
    std::vector<uint8_t> vertex_alive, settled;
    // A copy keeps the set's buckets and node order, so later inserts, erases and the
    // extraction's iteration go as in the run it was taken from.
    std::unordered_set<uint64_t> features;
  };
  // > 0: targets to come are at least this many times the automatic base, so when the
  // automatic run ends only the last two states with that many vertices are kept (a base
  // that keeps vertices for folds is larger still; a state too small is never resumed).
  double min_target_ratio = 0;
  size_t vertices = 0, triangles = 0;  // of the input recorded ...
  SimplifyOptions options;             // ... and its options
  std::vector<State> states;           // alive counts decreasing
  // Drops every state but the one a run with this target resumes from (all if none fits).
  void keep_for(size_t target);
  size_t bytes() const;
};

struct SimplifyResult {
  Mesh base;                          // positions = input positions of the surviving vertices
  std::vector<uint32_t> origin;       // base vertex -> input vertex
  std::vector<ParamPoint> params;     // input vertex -> base face + barycentrics
  std::vector<uint8_t> constrained;   // input vertex on a boundary or feature line (or locked)
  std::vector<std::array<uint32_t, 2>> base_feature_edges;  // base vertex pairs, ascending
  size_t feature_edges = 0;           // input feature edges kept after the chain filter
  int rounds = 0;
  int resumed_round = -1;             // the checkpoint's round it resumed at; -1: from scratch
};

// Simplify a validated manifold mesh. False with a one-line `error` only when the input
// cannot be processed (empty, non-manifold vertex fan).
bool maps_simplify(const Mesh& input, const SimplifyOptions& opt, SimplifyResult& out, std::string& error);

}  // namespace nmsh
