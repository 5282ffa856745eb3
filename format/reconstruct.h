// Normative reconstruction (spec/nmsh-format.md "Reconstruction"): quantized
// coefficients -> positions. The encoder runs this same code in its closed loop, so
// decoder and encoder agree bit for bit. IEEE double, no FMA contraction
// (-ffp-contract=off), the evaluation order exactly as written.
#pragma once
#include <vector>

#include "common/mesh.h"
#include "format/pyramid.h"
#include "format/refine.h"

namespace nmsh {

// Geometry of one level: position and normal-line direction of every vertex.
// A vertex's normal-line direction is fixed when it is created.
struct LevelGeometry {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
};

// Prediction of the next level's odd vertices from a level's final positions:
// per edge e, the midpoint, the unit normal bisecting the dihedral angle of its
// triangles, and the unit tangent along the edge (orthogonal to the normal).
struct OddPrediction {
  std::vector<Vec3> point, normal, tangent;  // point, tangent: only with frames (predict_odd)
  std::vector<double> offset;  // predicted normal offset, added to the coded one (0: midpoint)
  bool frames = false;         // point and tangent are filled
  // Scratch reused from level to level: unit normal per triangle, the corner opposite
  // each edge in its first and second triangle (kNoFace on a boundary).
  std::vector<Vec3> face_normal;
  std::vector<std::array<uint32_t, 2>> opposite;
};

// Base positions (origin + grid * step, per component) and base vertex normals
// (normalized sum of incident triangles' cross products, in triangle order).
void reconstruct_base(const QuantizedBase& base, const LevelTopology& topo, LevelGeometry* geom);

// frames = false computes only the normals and offsets (what a decoder needs before it
// reads the coefficients); apply_level then forms the midpoint and, only for vector
// coefficients, the tangent, with the same arithmetic.
void predict_odd(const LevelTopology& topo, const std::vector<Vec3>& positions, OddPredictor predictor,
                 OddPrediction* pred, bool frames = true);

// Frames: the edge frame of an odd vertex is (n, t, n x t); the even frame of a vertex
// with normal-line direction n is (n, t, n x t) with t = unit(n x axis), axis the
// coordinate axis of smallest |n_k| (lowest k on ties).
Vec3 even_tangent(const Vec3& n);

// Apply one level: fine positions/normals from the coarse geometry, the prediction
// made from it, and the level's quantized coefficients. Sizes must already match
// (the decoder validates them before calling). fine_normals = false leaves
// fine->normals empty (the decoder's last level: no level follows that would use them).
void apply_level(const LevelTopology& coarse, const LevelGeometry& coarse_geom, const OddPrediction& pred,
                 const QuantizedLevel& q, LevelGeometry* fine, bool fine_normals = true);

// Convenience: reconstruct every level of a complete pyramid (levels 0..L).
bool reconstruct_pyramid(const QuantizedPyramid& p, std::vector<Mesh>* levels, std::string* error);

}  // namespace nmsh
