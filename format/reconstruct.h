// Normative reconstruction (spec/nmsh-format.md "Reconstruction"): quantized
// coefficients -> positions. The encoder runs this same code in its closed loop, so
// decoder and encoder agree bit for bit. IEEE double, no FMA contraction
// (-ffp-contract=off), the evaluation order exactly as written.
#pragma once
#include <memory>
#include <new>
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

// Scratch storage whose elements are all written before they are read, so it is not
// zeroed when it grows (std::vector's resize zeroes: a memset of each level's new size).
// A copy starts empty. T must be trivially copyable and destructible.
template <class T>
class ScratchArray {
 public:
  ScratchArray() = default;
  ScratchArray(const ScratchArray&) {}
  ScratchArray& operator=(const ScratchArray&) { return *this; }
  // At least n elements; the contents are unspecified.
  T* get(size_t n) {
    if (n > capacity_) {
      data_.reset();
      data_.reset(static_cast<T*>(::operator new(n * sizeof(T))));
      capacity_ = n;
    }
    return data_.get();
  }
  T* data() const { return data_.get(); }

 private:
  struct Free {
    void operator()(T* p) const { ::operator delete(p); }
  };
  std::unique_ptr<T, Free> data_;
  size_t capacity_ = 0;
};

// Prediction of the next level's odd vertices from a level's final positions:
// per edge e, the midpoint, the unit normal bisecting the dihedral angle of its
// triangles, and the unit tangent along the edge (orthogonal to the normal).
struct OddPrediction {
  std::vector<Vec3> point, normal, tangent;  // point, tangent: only with frames (predict_odd)
  std::vector<double> offset;  // predicted normal offset, added to the coded one (0: midpoint)
  bool frames = false;         // point and tangent are filled
  // Scratch reused from level to level: unit normal per triangle; per corner-edge 3t+k
  // the corner across edge k of t (kNoFace on a boundary); per edge its local indices in
  // its two triangles (k0 | k1 << 2). The butterfly's stencil comes from these rows.
  ScratchArray<Vec3> face_normal;
  ScratchArray<uint32_t> across;
  ScratchArray<uint8_t> edge_local;
  // Version 2 context hints (coding::offset_hints), filled only when predict_odd is given
  // the step: E entries.
  ScratchArray<uint32_t> hint;
};

// Base positions (origin + grid * step, per component) and base vertex normals
// (normalized sum of incident triangles' cross products, in triangle order).
void reconstruct_base(const QuantizedBase& base, const LevelTopology& topo, LevelGeometry* geom);

// frames = false computes only the normals and offsets (what a decoder needs before it
// reads the coefficients); apply_level then forms the midpoint and, only for vector
// coefficients, the tangent, with the same arithmetic. With hint_step, pred->hint gets
// coding::offset_hints(pred->offset, *hint_step) from the same loop.
void predict_odd(const LevelTopology& topo, const std::vector<Vec3>& positions, OddPredictor predictor,
                 OddPrediction* pred, bool frames = true, const double* hint_step = nullptr);
// The same normals and offsets (E each) into arrays the caller sized, and with hint
// non-null the E context hints of `step`; `scratch` lends its face-normal and corner
// tables. What the decoder calls, with its own containers (format/flat_array.h). With
// `across` and `edge_local` given (the tables corner_tables would make, as
// refine_topology can make them for the next level), the butterfly reads those.
void predict_odd(const TopologyView& topo, const Vec3* positions, OddPredictor predictor, Vec3* normal,
                 double* offset, uint32_t* hint, double step, OddPrediction* scratch,
                 const uint32_t* across = nullptr, const uint8_t* edge_local = nullptr);

// Frames: the edge frame of an odd vertex is (n, t, n x t); the even frame of a vertex
// with normal-line direction n is (n, t, n x t) with t = unit(n x axis), axis the
// coordinate axis of smallest |n_k| (lowest k on ties).
Vec3 even_tangent(const Vec3& n);

// Apply one level: fine positions/normals from the coarse geometry, the prediction
// made from it, and the level's quantized coefficients. Sizes must already match
// (the decoder validates them before calling). fine_normals = false leaves
// fine->normals empty (the decoder's last level: no level follows that would use them).
// Returns whether every fine position is finite (the decoder's NonFinite check).
bool apply_level(const LevelTopology& coarse, const LevelGeometry& coarse_geom, const OddPrediction& pred,
                 const QuantizedLevel& q, LevelGeometry* fine, bool fine_normals = true);

// A level's coefficients as pointers (QuantizedLevel's arrays, or the decoder's own).
struct CoefficientView {
  LevelParams params;
  const uint8_t* non_normal;
  const int32_t* odd_scalar;
  const IVec3* odd_vector;
  const int32_t* even_scalar;  // read only with params.even == Scalar
  const IVec3* even_vector;    // read only with params.even == Vector
  // With params.curve: curve_chains of non_normal (V and 2 V entries); else unread.
  const uint8_t* chain_count = nullptr;
  const uint32_t* chain_other = nullptr;
};

// Version 7's curve predictor (LevelParams::curve): the chains of non-normal edges. Per
// coarse vertex v, count[v] = how many edges e with non_normal[e] = 1 meet v (0, 1, 2, or
// 3 for three and more) and other[2 v], other[2 v + 1] = the far ends of the first two in
// edge order. An odd vertex whose edge (a, b) continues through a (count[a] == 2) and / or
// through b is predicted from those far ends as well (apply_level_range).
void curve_chains(const TopologyView& coarse, const uint8_t* non_normal, uint8_t* count, uint32_t* other);

// The curve stencil of non-normal edge (a, b) from curve_chains' count and other: the
// 4-point rule's offset from the midpoint ((a + b) - (a' + b')) / 16 when the chain goes
// on through both ends (a' beyond a, b' beyond b), the quadratic's (2a - a' - b) / 8 or
// (2b - b' - a) / 8 through one; with t the edge's unit tangent, its part normal to t
// (the odd vertex stays in the plane normal to the edge). False, o untouched: neither.
inline bool curve_stencil(const Vec3* P, const uint8_t* count, const uint32_t* other, uint32_t a, uint32_t b,
                          const Vec3& t, Vec3* o) {
  const bool ha = count[a] == 2, hb = count[b] == 2;
  if (!(ha | hb)) return false;
  const uint32_t* oa = other + 2 * size_t(a);
  const uint32_t* ob = other + 2 * size_t(b);
  const Vec3& A = P[a];
  const Vec3& B = P[b];
  Vec3 k;
  if (ha & hb) k = ((A + B) - (P[oa[0] == b ? oa[1] : oa[0]] + P[ob[0] == a ? ob[1] : ob[0]])) * 0.0625;
  else if (ha) k = ((A + A) - (P[oa[0] == b ? oa[1] : oa[0]] + B)) * 0.125;
  else k = ((B + B) - (P[ob[0] == a ? ob[1] : ob[0]] + A)) * 0.125;
  *o = k - t * dot(k, t);
  return true;
}
// The same positions (V + E) from the coarse positions and normals, the prediction's
// normals and offsets (E), and point / tangent (E each, or null: formed here). Returns
// whether every position is finite.
// With fine_positions32 non-null, also writes them minus origin32, rounded to float, there
// (3 (V + E)), while each is at hand (the WASM viewer's vertex buffers).
bool apply_level(const TopologyView& coarse, const Vec3* positions, const Vec3* normals, const Vec3* odd_normal,
                 const double* odd_offset, const Vec3* point, const Vec3* tangent, const CoefficientView& q,
                 Vec3* fine_positions, float* fine_positions32 = nullptr, const Vec3& origin32 = {});

// The same over the fine vertices [begin, end) only (even vertices first, then the odd
// vertex V + e of each edge e): the stream decoder's threads each take a range.
bool apply_level_range(const TopologyView& coarse, const Vec3* positions, const Vec3* normals,
                       const Vec3* odd_normal, const double* odd_offset, const Vec3* point, const Vec3* tangent,
                       const CoefficientView& q, Vec3* fine_positions, float* fine_positions32,
                       const Vec3& origin32, size_t begin, size_t end);

// predict_odd's passes, for a decoder that runs each over ranges on two threads:
// the unit normal of triangles [begin, end) into FN; the butterfly's corner tables where
// *across / *edge_local are null (from `scratch`; one pass over all edges, allocates);
// and the normals, offsets and hints (hint may be null) of edges [begin, end) from FN.
void face_normals(const TopologyView& topo, const Vec3* positions, Vec3* FN, size_t begin, size_t end);
void prediction_corner_tables(const TopologyView& topo, OddPrediction* scratch, const uint32_t** across,
                              const uint8_t** edge_local);
void predict_edges(const TopologyView& topo, const Vec3* positions, OddPredictor predictor, const Vec3* FN,
                   const uint32_t* across, const uint8_t* edge_local, Vec3* normal, double* offset, uint32_t* hint,
                   double step, uint32_t begin, uint32_t end);

// x, y, z of n positions minus origin, rounded to float.
void to_float(const Vec3* positions, size_t n, float* out, const Vec3& origin);

// Convenience: reconstruct every level of a complete pyramid (levels 0..L).
bool reconstruct_pyramid(const QuantizedPyramid& p, std::vector<Mesh>* levels, std::string* error);

}  // namespace nmsh
