// Base grid points chosen for their cost (encoder only; the bitstream is unchanged). A
// vertex's surface error is its displacement across its faces: along the surface it
// moves the mesh little. So rounding each coordinate is not the only faithful grid point:
// of the points within the normal tolerance of the surface and within the tangential
// slack, the one whose residual against the decoder's prediction codes in the fewest bits
// (plus its error at the rate-distortion slope) is taken, vertex by vertex in coding
// order, with the adaptive models as the range coder leaves them. Within the tolerance
// means both ways: the point across every incident face (and a boundary vertex's rim)
// and off the input's fan, and the input vertex across and off the fan the point makes
// with its neighbours as placed so far (where the surface bends, a point slid along one
// face leaves the input vertex off its new fan: that is the Hausdorff distance). A vertex
// with no such point takes the grid point nearest the surface.
#pragma once
#include <vector>

#include "common/mesh.h"
#include "format/base_coding.h"
#include "format/pyramid.h"

namespace nmsh {

struct BaseGridFreedom {
  // Every distance above <= normal / 2 steps: 1 is rounding's bound on each coordinate
  // (the first version, 2 and across the faces alone, coded files 0-0.6 % smaller with
  // 1.25-1.37x this one's Hausdorff distance at equal PSNR: bench/base_grid_choice.cpp).
  double normal = 1.0;
  double tangent = 3.0;  // |displacement| <= tangent / 2 steps; <= 1: plain rounding
};

// `base`: the mesh in coding order (its positions are the exact ones, its triangles
// those of `q`); `q`: origin, step, triangles and the rounded grid, replaced by the
// chosen one, if it prices below rounding under the predictor the writer would choose.
void choose_base_grid(const Mesh& base, int format_version,
                      const BaseGridFreedom& freedom, QuantizedBase* q);

}  // namespace nmsh
