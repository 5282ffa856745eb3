// The quantized normal-mesh pyramid: exactly what a .nmsh stream carries.
// Both the encoder (codec/encode) and the decoder (format/) speak this structure;
// format/reconstruct.h turns it into meshes with the normative arithmetic.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

// How the even (old) vertices of a level move: not at all (INM), along their normal
// line (VNM), or by a 3-vector in their even frame (VVM).
enum class EvenUpdate : uint8_t { None = 0, Scalar = 1, Vector = 2 };
// How the odd (new) vertices are coded: a flag per vertex choosing a scalar along the
// normal line or a 3-vector in the edge frame (INM, VNM), or always a 3-vector (VVM).
enum class OddCoding : uint8_t { Flagged = 0, AllVector = 1 };
// Where an odd vertex's normal offset is counted from: the edge midpoint, or the normal
// component of the butterfly point (format version 2), which is much closer to the
// surface wherever it is smooth, so the coded offsets are smaller.
enum class OddPredictor : uint8_t { Midpoint = 0, Butterfly = 1 };

struct LevelParams {
  double step = 0;          // quantization step of normal components (model units)
  double tangent_step = 0;  // quantization step of tangential components
  EvenUpdate even = EvenUpdate::None;
  OddCoding odd = OddCoding::Flagged;
  OddPredictor predictor = OddPredictor::Midpoint;
  // Format version 7, flagged levels only: a non-normal odd vertex on a chain of
  // non-normal edges is predicted by the curve stencil of its chain (format/reconstruct.h,
  // curve_chains), not by the midpoint and the butterfly's normal offset. Boundary and
  // crease vertices, which the encoder places on their curve, make these chains.
  bool curve = false;
};

using IVec3 = std::array<int32_t, 3>;

struct QuantizedLevel {
  LevelParams params;
  // Per odd vertex (canonical order, format/refine.h):
  std::vector<uint8_t> non_normal;  // 1: vector coefficient (always 1 under AllVector)
  std::vector<int32_t> odd_scalar;  // normal offset in steps; 0 where non_normal
  std::vector<IVec3> odd_vector;    // (normal, tangent1, tangent2) in steps; 0 where normal
  // Per even vertex (all vertices of the coarser level), present per params.even:
  std::vector<int32_t> even_scalar;
  std::vector<IVec3> even_vector;
};

struct QuantizedBase {
  Vec3 origin;                 // position of grid index (0,0,0)
  double step = 0;             // grid spacing of base positions
  std::vector<IVec3> grid;     // quantized positions: origin + grid * step
  std::vector<Tri> triangles;
};

struct QuantizedPyramid {
  QuantizedBase base;
  std::vector<QuantizedLevel> levels;  // levels[0] refines the base into level 1
};

}  // namespace nmsh
