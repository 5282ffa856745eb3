// A MAPS-style parameterization of an input mesh R over a coarse base mesh.
//
// Every point of R has a parameter point: a base face and barycentric coordinates in it.
// The base mesh's vertices are input vertices (they lie on R). The map is a bijection
// (no input triangle folds in any chart). The remesher only talks to this interface:
// evaluate (param -> R), invert (R -> param), and planar charts for midpoints/distances.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

struct Vec2 {
  double x = 0, y = 0;
};

// A point of the base domain: base face + barycentric coordinates (sum 1, all >= 0).
struct ParamPoint {
  uint32_t face = 0;
  std::array<double, 3> b{1, 0, 0};
};

// A point of the input surface R: input face + barycentric coordinates.
struct SurfacePoint {
  uint32_t face = 0;
  std::array<double, 3> b{1, 0, 0};
};

// A planar embedding of a few base faces (the hinge map of a face and its three edge
// neighbours, or the conformally flattened star of a base vertex). Value type.
struct Chart {
  std::vector<uint32_t> faces;            // base faces in the chart
  std::vector<std::array<Vec2, 3>> uv;    // planar corners of each face, same order
};

struct SimplifyCheckpoints;

struct ParamOptions {
  int target_base_vertices = 0;   // 0: automatic (stop where the guards stop)
  bool smooth = true;             // relax the parameterization after simplification
  bool verbose = false;
  int smooth_iterations = 10;     // Gauss-Seidel sweeps of the fold-safe relaxation
  double feature_angle_deg = 60;  // dihedral angle that makes an input edge a feature; <= 0: none
  // Rounds of stretch-minimizing relaxation after the smoothing (Yoshizawa et al. 2004:
  // neighbour weights divided by their vertex stretch, moves kept only when they lower
  // Sander's L2 stretch energy without folding); 0: none. Off by default: it lowers the
  // L2 stretch but not the remesher's error, and it raises its non-normal count (it trades
  // conformality for area; measured in README.md).
  int stretch_rounds = 0;
  // No base face larger than this multiple of the mean base face area at the time it is
  // created (simplification guard; MAPS keeps base faces of similar area); <= 0: no limit.
  double max_base_area_ratio = 3;
  // Input triangles stretched more than this multiple of the median stretch keep their
  // vertices in the base (up to max_stretch_retries re-simplifications); <= 0: off.
  double max_stretch = 8;
  int max_stretch_retries = 2;
  // false: a map that folds is not simplified again (build_maps_parameterization fails)
  // and an overstretched one is kept: the encoder's optional second base, whose retry would
  // start over from the full input.
  bool retry_folds = true;
  // The figures only a report reads (nmparam, nmremesh --stats): distortion before and after
  // smoothing and the stretch before it. The stretch after is always measured (the stretch
  // retry uses it); nmenc turns the rest off (4-5 % of igea's parameterization).
  bool diagnostics = true;
  // Optional, shared by copies of these options: an automatic base records its
  // simplification's round-start states here, a target size resumes from them
  // (maps_simplify.h, SimplifyCheckpoints): the encoder's second base size.
  std::shared_ptr<SimplifyCheckpoints> checkpoints;
};

struct ParamStats {
  size_t base_vertices = 0, base_faces = 0;
  size_t folds = 0;               // input triangles with inverted orientation in their chart
  size_t unmapped_vertices = 0;
  double distortion_median = 0, distortion_max = 0;          // after smoothing
  double distortion_median_before = 0, distortion_max_before = 0;
  double seconds = 0;
  // Added by the MAPS implementation (distortion = sigma_max/sigma_min of the linear map
  // from each input triangle to its image in a hinge chart; 1 is conformal).
  double distortion_p95 = 0, distortion_p95_before = 0;
  size_t no_chart_triangles = 0;  // input triangles whose vertices fit in no chart at all
  size_t fan_chart_triangles = 0; // ... in no hinge chart (they use a fan around a base vertex)
  size_t feature_edges = 0;       // input edges treated as features (kept on base edges)
  int rounds = 0;                 // simplification rounds
  double simplify_seconds = 0, smooth_seconds = 0, index_seconds = 0;
  // Stretch as the remesher sees it (param_stretch.h: parameter domain in face units, every
  // base face the same area). l2: Sander's L2 stretch; linf: per-triangle largest singular
  // value of parameter -> surface (remesh edge length relative to the average), median /
  // p99 by surface area and max; area: 3D area / parameter area (area-weighted median /
  // p99, max over rho and 1/rho); area_over4: fraction of the surface with area > 4.
  // "_before": right after simplification.
  double stretch_l2 = 0, stretch_linf_median = 0, stretch_linf_p99 = 0, stretch_linf_max = 0;
  double area_median = 0, area_p99 = 0, area_max = 0, area_over4 = 0;
  double stretch_l2_before = 0, stretch_linf_p99_before = 0, area_p99_before = 0, area_over4_before = 0;
  double stretch_seconds = 0;
  int fold_retries = 0;              // simplifications redone to keep vertices around folds
  size_t kept_for_folds = 0;         // input vertices kept in the base for that
};

class Parameterization {
 public:
  virtual ~Parameterization() = default;

  virtual const Mesh& input() const = 0;
  virtual const Mesh& base() const = 0;
  // Input vertex index of each base vertex.
  virtual const std::vector<uint32_t>& base_vertex_origin() const = 0;
  // Parameter point of each input vertex.
  virtual const std::vector<ParamPoint>& vertex_params() const = 0;

  // Parameter point -> point on R (input face + barycentrics) and its position.
  // False only if p is invalid (face out of range). Thread-safe.
  virtual bool evaluate(const ParamPoint& p, SurfacePoint* on_input, Vec3* position) const = 0;

  // Point on R -> parameter point. Thread-safe.
  virtual bool invert(const SurfacePoint& s, ParamPoint* p) const = 0;

  // A chart that contains all `n` points: the hinge chart of one of their faces when it
  // covers them all, else the star of a base vertex shared by all their faces.
  // Points on a face's edge or corner count as inside every face that shares it.
  // False when no such chart exists.
  virtual bool chart_for(const ParamPoint* pts, int n, Chart* chart) const = 0;

  // A chart holding the triangle with parameter corners pts (CCW) and their positions q,
  // chosen the way an input triangle's image is: around a base vertex at one of its
  // corners, the fan opening CCW like the triangle (a chart_for chart may reach the other
  // corners around the wrong side of it). Default: chart_for.
  virtual bool triangle_chart(const ParamPoint pts[3], Chart* chart, Vec2 q[3]) const {
    if (!chart_for(pts, 3, chart)) return false;
    for (int k = 0; k < 3; ++k)
      if (!to_plane(*chart, pts[k], &q[k])) return false;
    return true;
  }

  // Plane position of p in `chart`; false if p's face (or a face sharing its edge/corner
  // when p lies on one) is not in the chart.
  virtual bool to_plane(const Chart& chart, const ParamPoint& p, Vec2* q) const = 0;
  // Parameter point at plane position q; false if q is outside every face of the chart.
  virtual bool from_plane(const Chart& chart, Vec2 q, ParamPoint* p) const = 0;

  // Convenience on top of the above: midpoint and distance in a common chart.
  bool midpoint(const ParamPoint& a, const ParamPoint& b, ParamPoint* mid, double* dist) const;

  virtual const ParamStats& stats() const = 0;
};

// Build the MAPS parameterization of `input` (validated: manifold, oriented, possibly with
// boundaries and several components). Returns nullptr with a one-line `error` when the
// algorithm cannot proceed (says why).
std::unique_ptr<Parameterization> build_maps_parameterization(const Mesh& input, const ParamOptions& opt,
                                                              std::string& error);

}  // namespace nmsh
