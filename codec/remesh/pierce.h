// Piercing (paper §4): shoot each edge's normal line at the input surface and keep the
// nearest hit whose parameter lies in the aperture around the edge's parametric
// midpoint (or, with foot_reach > 0, in the aperture around the foot of the predicted
// point on R and within foot_reach apertures of the midpoint); otherwise place a
// non-normal vertex at R(parametric midpoint).
#pragma once
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/param/parameterization.h"
#include "codec/remesh/feature_curves.h"
#include "format/reconstruct.h"
#include "common/parallel.h"

namespace nmsh {

struct PierceResult {
  std::vector<uint8_t> normal;      // 1: accepted pierce point
  std::vector<ParamPoint> param;    // parameter of the new vertex
  std::vector<Vec3> point;          // its position on R
  std::vector<double> t;            // normal: signed distance along the line from the prediction
  std::vector<ParamPoint> mid;      // the edge's parametric midpoint (no_chart edges: the param)
  // The vertex of a boundary or crease edge, placed on its curve: kInPlane where the curve
  // crosses the edge's normal plane (untangle_level may revert it like a pierce point, to
  // kAtMidpoint), kAtMidpoint where no crossing was found; 0 for the other edges.
  enum : uint8_t { kInPlane = 1, kAtMidpoint = 2 };
  std::vector<uint8_t> on_curve;
  size_t no_chart = 0;
  size_t curve_edges = 0;  // boundary and crease edges (not pierced)
};

// Parameter area of triangle (a, b, c) in a chart holding all three (positive when it is
// oriented like the base faces); false when no chart holds them.
bool param_area(const Parameterization& param, const ParamPoint& a, const ParamPoint& b, const ParamPoint& c,
                Chart* scratch, double* area);

// Keeps the pierced parameterization fold-free and undegenerate by construction. Every
// triangle of the refined level (fine, parameters FU: the coarse vertices' then one per
// edge) must keep a parameter area of at least min_area_fraction of its nominal area
// (`nominal`: its root base face's parameter area / 4^level). The accepted pierce points
// of a triangle that does not fall back to their parametric midpoints (non-normal
// vertices), until none fails. Since the midpoint children of a triangle have a quarter
// of its area each, a level whose triangles all hold the bound passes it on with every
// odd vertex at its midpoint, so by induction from the base (area = nominal) no level of
// the pyramid folds in the parameter domain (up to charts that go different ways around a
// base vertex: the vertices of triangles left folded are flagged in *stuck, if given).
// Returns the number of pierce points reverted.
size_t untangle_level(const Parameterization& param, const LevelTopology& fine, uint32_t coarse_vertices,
                      const std::vector<double>& nominal, double min_area_fraction, int threads,
                      std::vector<ParamPoint>* FU, PierceResult* pr, std::vector<uint8_t>* stuck = nullptr);

// Boundary edges, and (with `curves` that hold creases) edges whose parametric midpoint
// lies on a base edge and on a crease of the input, are not pierced: their vertex stays on
// the curve, where it crosses the plane through the predicted point normal to
// pred.tangent (given `curves`; else, or when the walk finds no crossing, at the midpoint).
void pierce_level(const Parameterization& param, const TriangleBVH& bvh, const LevelTopology& topo,
                  const std::vector<ParamPoint>& vertex_params, const OddPrediction& pred, double aperture,
                  double foot_reach, int threads, PierceResult* out, const FeatureCurves* curves = nullptr);

}  // namespace nmsh

