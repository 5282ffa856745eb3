// Piercing (paper §4): shoot each edge's normal line at the input surface and keep the
// nearest hit whose parameter lies in the aperture around the edge's parametric
// midpoint (or, with foot_reach > 0, in the aperture around the foot of the predicted
// point on R and within foot_reach apertures of the midpoint); otherwise place a
// non-normal vertex at R(parametric midpoint).
#pragma once
#include <vector>

#include "codec/geometry/bvh.h"
#include "codec/param/parameterization.h"
#include "format/reconstruct.h"
#include "common/parallel.h"

namespace nmsh {

struct PierceResult {
  std::vector<uint8_t> normal;      // 1: accepted pierce point
  std::vector<ParamPoint> param;    // parameter of the new vertex
  std::vector<Vec3> point;          // its position on R
  std::vector<double> t;            // normal: signed distance along the line from the prediction
  size_t no_chart = 0;
};

void pierce_level(const Parameterization& param, const TriangleBVH& bvh, const LevelTopology& topo,
                  const std::vector<ParamPoint>& vertex_params, const OddPrediction& pred, double aperture,
                  double foot_reach,
                  int threads, PierceResult* out);

}  // namespace nmsh

