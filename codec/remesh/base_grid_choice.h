// Base grid points chosen for their cost (encoder only; the bitstream is unchanged). A
// vertex's surface error is its displacement across its faces: along the surface it
// moves the mesh little. So rounding each coordinate is not the only faithful grid point:
// of the points within the normal tolerance of every incident face (and of a boundary
// vertex's rim) and within the tangential slack, the one whose residual against the
// decoder's prediction codes in the fewest bits is taken, vertex by vertex in coding
// order, with the adaptive models as the range coder leaves them.
#pragma once
#include <vector>

#include "common/mesh.h"
#include "format/base_coding.h"
#include "format/pyramid.h"

namespace nmsh {

struct BaseGridFreedom {
  double normal = 2.0;   // |displacement . face normal| <= normal / 2 steps
  double tangent = 3.0;  // |displacement| <= tangent / 2 steps; <= 1: plain rounding
};

// `base`: the mesh in coding order (its positions are the exact ones, its triangles
// those of `q`); `q`: origin, step, triangles and the rounded grid, replaced by the
// chosen one, if it prices below rounding under the predictor the writer would choose.
void choose_base_grid(const Mesh& base, int format_version,
                      const BaseGridFreedom& freedom, QuantizedBase* q);

}  // namespace nmsh
