// Binarization and context modelling of everything range-coded in a .nmsh stream
// (spec/nmsh-format.md "Entropy coding"). Written once as templates over the coder so
// the encoder and the decoder cannot disagree: a Coder provides
//   int      bit(BitModel& m, int b);        encoder: codes b and returns it;
//                                            decoder: ignores b, returns the decoded bit
//   uint32_t direct(uint32_t v, int n);      n (0..31) equiprobable bits, MSB first
//   void     stream(coding::Stream s);       which statistic the next symbols count toward
//   void     symbol(int64_t v);              encoder: one symbol of the current stream
//                                            (statistics only); decoder: no-op
//   bool     ok() const;                     decoder: false once it read past its data
// The templates assign each coded value back (`x = code(..., x)`), so the decoder's
// arrays must be sized and zeroed beforehand and the encoder passes its own copy.
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "format/bit_model.h"
#include "format/pyramid.h"
#include "format/refine.h"

namespace nmsh::coding {

// Symbol streams, for the encoder's statistics only.
enum class Stream : uint8_t { BaseConnectivity, BasePositions, Flags, OddScalar, OddVector, Even, Count };
inline constexpr int kStreamCount = static_cast<int>(Stream::Count);
const char* stream_name(Stream s);

// Integer kinds, each with its own models.
enum Kind : int {
  kOddScalar,    // odd vertex, normal offset
  kOddNormal,    // odd vertex vector, normal component
  kOddTangent,   // odd vertex vector, tangential components
  kEvenScalar,   // even update along the normal
  kEvenNormal,   // even update vector, normal component
  kEvenTangent,  // even update vector, tangential components
  kBaseIndex,    // base triangle corner, relative to the next new vertex
  kBaseGrid,     // base grid position residual
  kKindCount
};
inline constexpr int kClasses = 4;       // neighbourhood class (see code_level)
inline constexpr int kBuckets = 8;       // activity buckets
inline constexpr int kSignContexts = 3;  // parent sign: none/zero, positive, negative
inline constexpr int kPrefixBins = 33;   // Exp-Golomb prefix bins 0..32
inline constexpr int kFlagContexts = 6;

// Maximum Exp-Golomb order: coefficients are int32 other than INT32_MIN (|v| < 2^31);
// base fields are int64 with |v| < 2^33.
inline constexpr int kMaxOrderCoefficient = 30;
inline constexpr int kMaxOrderBase = 32;
// Base grid components lie in [-kMaxBaseGrid, kMaxBaseGrid].
inline constexpr int64_t kMaxBaseGrid = int64_t(1) << 30;

// Activity bucket: 0, 1, 2, 3-4, 5-8, 9-16, 17-32, 33+.
inline int bucket(uint64_t a) {
  if (a == 0) return 0;
  const int b = 1 + std::bit_width(a - 1);
  return b < kBuckets - 1 ? b : kBuckets - 1;
}

struct IntModels {
  BitModel zero[kClasses][kBuckets];
  BitModel sign[kSignContexts];
  BitModel prefix[kBuckets][kPrefixBins];
  BitModel suffix[kPrefixBins];
};

// All adaptive state of one chunk; every chunk starts from a fresh ChunkModels.
inline constexpr int kBaseCacheSize = 8;  // recently used base vertices (spec "Base chunk")

struct ChunkModels {
  IntModels kinds[kKindCount];
  BitModel flag[kFlagContexts];
  BitModel cache_hit[3];     // per corner
  BitModel cache_pos[3][8];  // per corner, 3-level bit tree (nodes 1..7)
  // Version-2 base traversal (format/base_coding.h).
  BitModel seed_new[3];      // per seed corner
  // A triangle across the gate, per boundary context (version 4; one context before).
  BitModel has_triangle4[3];
  // Per previous apex class x fan context (version 4; fan context 0 before).
  BitModel apex_new4[3][16], apex_via_a4[3][16], apex_via_b4[3][16];
  // Version 3 base: an apex along the front, its direction, the per-vertex predictor.
  BitModel apex_walk[3];        // per previous apex class
  BitModel walk_forward;
  BitModel base_choice[3][4];   // 2, 3, 4+ parallelograms x choice 0..3+
};

inline int sign_context(int64_t v) { return int(v > 0) | int(v < 0) << 1; }  // 0, 1 or 2, branch-free
inline uint64_t magnitude(int64_t v) { return v < 0 ? uint64_t(0) - uint64_t(v) : uint64_t(v); }

// The part of code_int after a set zero flag, out of line: most coefficients are zero.
template <class C>
NMSH_OUT_OF_LINE int64_t code_nonzero(C& c, IntModels& m, int b, int sign_ctx, int64_t v, int max_order, bool* bad) {
  const int negative = c.bit(m.sign[sign_ctx], v < 0);
  const uint64_t mag = magnitude(v);
  const int order = mag ? std::bit_width(mag) - 1 : 0;  // encoder side only
  int k = 0;
  while (c.bit(m.prefix[b][k], k < order)) {
    if (++k > max_order) {
      *bad = true;
      return 0;
    }
  }
  uint64_t r = uint64_t(1) << k;
  if (k >= 1) {
    r |= uint64_t(c.bit(m.suffix[k], int((mag >> (k - 1)) & 1))) << (k - 1);
    const uint32_t low_mask = k >= 2 ? uint32_t((uint64_t(1) << (k - 1)) - 1) : 0;
    r |= c.direct(uint32_t(mag) & low_mask, k - 1);
  }
  return negative ? -int64_t(r) : int64_t(r);
}

// One signed integer: zero flag, sign, Exp-Golomb magnitude (unary order with
// context bins, then the order's top bit modelled and the rest equiprobable).
// Sets *bad (and returns 0) when the decoded order exceeds max_order.
// code_int_hot is the same, forced inline: for the per-edge and per-vertex loops of
// code_level (WASM decode 5-10 % faster); everything else calls code_int, so that the
// base coding's many call sites do not grow the module.
template <class C>
NMSH_HOT_INLINE int64_t code_int_hot(C& c, IntModels& m, int cls, uint64_t activity, int sign_ctx, int64_t v,
                                     int max_order, bool* bad) {
  c.symbol(v);
  const int b = bucket(activity);
  if (!c.bit(m.zero[cls][b], v != 0)) return 0;
  return code_nonzero(c, m, b, sign_ctx, v, max_order, bad);
}
template <class C>
inline int64_t code_int(C& c, IntModels& m, int cls, uint64_t activity, int sign_ctx, int64_t v, int max_order,
                        bool* bad) {
  return code_int_hot(c, m, cls, activity, sign_ctx, v, max_order, bad);
}

// ---- Base chunk ---------------------------------------------------------------

// One base grid point as residuals against `pred`, component by component (activity:
// the previous component's residual). False on an invalid value.
template <class C>
bool code_grid_point(C& c, IntModels& mg, int cls, const int64_t pred[3], IVec3& g) {
  bool bad = false;
  int64_t prev_residual = 0;
  for (int d = 0; d < 3; ++d) {
    const int64_t r = code_int(c, mg, cls, d == 0 ? 0 : magnitude(prev_residual), 0, int64_t(g[d]) - pred[d],
                               kMaxOrderBase, &bad);
    const int64_t x = pred[d] + r;
    if (bad || x < -kMaxBaseGrid || x > kMaxBaseGrid) return false;
    g[d] = int32_t(x);
    prev_residual = r;
  }
  return true;
}

// Connectivity then grid positions (spec "Base chunk"). The encoder passes its
// triangles and grid; the decoder passes `decoded_triangles` (the header's F) and gets
// both vectors filled, grown as the data decodes (nothing is sized from the header's
// counts before the bytes back them). False when a decoded field is invalid (index out
// of range, grid value out of range, order too large) or the decoder ran out of data.
template <class C>
bool code_base(C& c, ChunkModels& M, uint32_t vertex_count, std::vector<Tri>& tris, std::vector<IVec3>& grid,
               size_t decoded_triangles = 0) {
  bool bad = false;
  IntModels& mi = M.kinds[kBaseIndex];
  c.stream(Stream::BaseConnectivity);
  int64_t next_new = 0;  // 1 + the largest index so far
  // Move-to-front cache of the most recently used vertices: consecutive triangles of
  // any locally coherent order share vertices, which then cost a few bits.
  uint32_t cache[kBaseCacheSize];
  int cached = 0;
  const size_t F = C::kEncoding ? tris.size() : decoded_triangles;
  if constexpr (!C::kEncoding) tris.clear();
  for (size_t i = 0; i < F; ++i) {
    if constexpr (!C::kEncoding) tris.push_back(Tri{0, 0, 0});
    Tri& t = tris[i];
    for (int k = 0; k < 3; ++k) {
      int pos = 0;
      while (pos < cached && cache[pos] != t[k]) ++pos;  // encoder side
      const int hit = c.bit(M.cache_hit[k], pos < cached);
      int64_t x;
      if (hit) {
        int node = 1;
        for (int level = 2; level >= 0; --level) node = 2 * node + c.bit(M.cache_pos[k][node], (pos >> level) & 1);
        pos = node - 8;
        if (pos >= cached) return false;
        x = cache[pos];
      } else {
        const int64_t r = code_int(c, mi, k, 0, 0, int64_t(t[k]) - next_new, kMaxOrderBase, &bad);
        x = next_new + r;
        if (bad || x < 0 || x >= int64_t(vertex_count)) return false;
        for (int j = 0; j < cached; ++j)
          if (cache[j] == uint32_t(x)) return false;  // a cached vertex must be coded as a hit
        pos = cached < kBaseCacheSize ? cached++ : kBaseCacheSize - 1;
      }
      for (int j = pos; j > 0; --j) cache[j] = cache[j - 1];
      cache[0] = uint32_t(x);
      t[k] = uint32_t(x);
      if (x >= next_new) next_new = x + 1;
    }
    if (!c.ok()) return false;
  }
  // Every triangle decoded: V <= 3F (header check) vertices are now backed by data.
  if constexpr (!C::kEncoding) grid.assign(vertex_count, IVec3{0, 0, 0});
  // Predictor of vertex v: the other corners of the first triangle using v that have
  // smaller indices (their midpoint, rounded down, or the one), else vertex v-1.
  std::vector<uint32_t> first_use(vertex_count, 0xFFFFFFFFu);
  for (uint32_t t = static_cast<uint32_t>(tris.size()); t-- > 0;)
    for (int k = 3; k-- > 0;) first_use[tris[t][k]] = 3 * t + k;
  IntModels& mg = M.kinds[kBaseGrid];
  c.stream(Stream::BasePositions);
  for (uint32_t v = 0; v < vertex_count; ++v) {
    int64_t pred[3] = {0, 0, 0};
    int candidates = 0;
    uint32_t cand[2] = {0, 0};
    if (first_use[v] != 0xFFFFFFFFu) {
      const Tri& t = tris[first_use[v] / 3];
      const int k = first_use[v] % 3;
      for (int j = 1; j <= 2; ++j) {
        const uint32_t w = t[(k + j) % 3];
        if (w < v) cand[candidates++] = w;
      }
    }
    for (int d = 0; d < 3; ++d) {
      if (candidates == 2) pred[d] = (int64_t(grid[cand[0]][d]) + int64_t(grid[cand[1]][d])) >> 1;
      else if (candidates == 1) pred[d] = grid[cand[0]][d];
      else if (v > 0) pred[d] = grid[v - 1][d];
    }
    if (!code_grid_point(c, mg, candidates, pred, grid[v]) || !c.ok()) return false;
  }
  return true;
}

// ---- Level chunks ---------------------------------------------------------------

// What level k-1 leaves for the contexts of level k, per vertex of level k:
// coef[i] is the normal component of vertex i's coefficient at level k-1 (its odd
// coefficient if i >= prev_vertices, its even update otherwise, 0 without one) and
// flag[i] its non-normal flag (0 for even vertices).
struct ParentView {
  bool present = false;        // false at level 0 (the base has no coefficients)
  uint32_t prev_vertices = 0;  // V of level k-1
  uint32_t prev_edges = 0;     // E of level k-1
  bool prev_even = false;      // level k-1 had even updates
  const int32_t* coef = nullptr;
  const uint8_t* flag = nullptr;
};

// Builds the ParentView arrays that level k (coded in q, coarse counts V, E) leaves
// for level k+1. (code_level can write them itself: its `next` argument.)
void collect_parent(const QuantizedLevel& q, uint32_t V, uint32_t E, std::vector<int32_t>* coef,
                    std::vector<uint8_t>* flag);

// Version 2 context hint of each odd coefficient: the predicted offset (pred.offset)
// in quarter steps, floor(min(4 |offset| / step, 65535)); 0 with step 0. Where the
// butterfly corrects a lot the surface bends, and the residuals are larger.
void offset_hints(const std::vector<double>& offset, double step, std::vector<uint32_t>* hint);
// One hint (the same arithmetic), for loops that compute the offsets themselves.
inline uint32_t offset_hint(double offset, double step) {
  if (!(step > 0)) return 0;
  // fmin(x, 65535) without the libm call (WASM has none): a NaN x also gives 65535.
  const double x = 4.0 * std::fabs(offset) / step;
  return x < 65535.0 ? uint32_t(x) : 65535u;
}

// Where code_level puts what the next level's contexts need (the ParentView arrays
// collect_parent builds, written as the values are coded): coef and flag, V + E entries.
struct ParentOut {
  int32_t* coef = nullptr;
  uint8_t* flag = nullptr;
};

// One level's coefficients (spec "Level chunk"): for each coarse edge e in order its
// flag (Flagged mode) and scalar or vector, then for each coarse vertex its even update.
// `coarse` is the topology of the level being refined.
//
// Contexts of an odd coefficient: its class (0: level 1, no parent; 1: first half
// 2e' of parent edge e'; 2: second half 2e'+1; 3: interior edge of parent triangle t)
// and an activity: 2 x the parent magnitude |c(e')| (halves) or the sum of the three
// magnitudes of t's edges (interior), plus the magnitudes of the already-coded
// same-level neighbours: the sibling 2e' (for 2e'+1) or the two halves sharing the
// interior edge's corner triangle; plus hint[e] when given (version 2, offset_hints).
//
// The edges are visited in order, in two runs: the halves in sibling pairs (one parent
// lookup per pair), then the interior edges by parent triangle (its three edges share
// the parent part of the context, and their first faces are the corner children
// 4t + j, whose two halves sit at fixed corners: format/refine.h). The normal part of
// each coded coefficient is kept in one array, so a neighbour costs one load.
// `next` (optional) receives the next level's ParentView arrays (see ParentOut).
// Topo: LevelTopology or a type with the same members (the decoder's own containers);
// Q likewise QuantizedLevel.
template <class C, class Topo = LevelTopology, class Q = QuantizedLevel>
bool code_level(C& c, ChunkModels& M, const Topo& coarse, const ParentView& P, Q& q, const uint32_t* hint = nullptr,
                ParentOut next = {}) {
  bool bad = false;
  const uint32_t V = coarse.vertex_count, E = coarse.edge_count();
  const bool flagged = q.params.odd == OddCoding::Flagged;
  std::vector<int32_t> own_coef;
  std::vector<uint8_t> own_flag;
  if (!next.coef) {
    own_coef.resize(size_t(V) + E);
    own_flag.resize(size_t(V) + E);
    next = {own_coef.data(), own_flag.data()};
  }
  int32_t* normal_part = next.coef + V;  // signed normal component of edge e's coefficient
  uint8_t* nn_out = next.flag + V;
  // One edge: flag, then its scalar or vector; records its normal part and flag.
  auto code_edge = [&](uint32_t e, int cls, uint64_t act, int sctx, int fctx) NMSH_HOT_INLINE_LAMBDA {
    if (hint) act += hint[e];
    int nn = 1;
    if (flagged) {
      c.stream(Stream::Flags);
      c.symbol(q.non_normal[e] != 0);
      nn = c.bit(M.flag[fctx], q.non_normal[e] != 0);
      q.non_normal[e] = uint8_t(nn);
    }
    int32_t normal;
    if (!nn) {
      c.stream(Stream::OddScalar);
      normal = q.odd_scalar[e] =
          int32_t(code_int_hot(c, M.kinds[kOddScalar], cls, act, sctx, q.odd_scalar[e], kMaxOrderCoefficient, &bad));
    } else {
      c.stream(Stream::OddVector);
      IVec3& x = q.odd_vector[e];
      x[0] = int32_t(code_int_hot(c, M.kinds[kOddNormal], cls, act, sctx, x[0], kMaxOrderCoefficient, &bad));
      x[1] = int32_t(code_int_hot(c, M.kinds[kOddTangent], 0, magnitude(x[0]), 0, x[1], kMaxOrderCoefficient, &bad));
      x[2] = int32_t(code_int_hot(c, M.kinds[kOddTangent], 1, magnitude(x[1]), 0, x[2], kMaxOrderCoefficient, &bad));
      normal = x[0];
    }
    normal_part[e] = normal;
    nn_out[e] = uint8_t(nn);
    return !bad && c.ok();
  };
  if (!P.present) {
    for (uint32_t e = 0; e < E; ++e)
      if (!code_edge(e, 0, 0, 0, 0)) return false;
  } else {
    // Halves of parent edge e' = e >> 1, in pairs: they share the parent vertex.
    const uint32_t halves = 2 * P.prev_edges;
    for (uint32_t e = 0; e < halves; e += 2) {
      const uint32_t p = P.prev_vertices + (e >> 1);
      const int32_t pc = P.coef[p];
      const uint64_t parent_act = 2 * magnitude(pc);
      const int sctx = sign_context(pc), fctx = 1 + P.flag[p];
      if (!code_edge(e, 1, parent_act, sctx, fctx)) return false;
      if (!code_edge(e + 1, 2, parent_act + magnitude(normal_part[e]), sctx, fctx)) return false;
    }
    // Interior edges 2E' + 3t + j of parent triangle t; e's first face is 4t + j, whose
    // halves are at corners (0, 2), (0, 1), (1, 2) for j = 0, 1, 2.
    static constexpr uint8_t kHalf[3][2] = {{0, 2}, {0, 1}, {1, 2}};
    const uint32_t parents = (E - halves) / 3;
    const Tri* T = coarse.triangles.data();
    const auto* FE = coarse.face_edges.data();
    for (uint32_t t = 0; t < parents; ++t) {
      const Tri& centre = T[4 * size_t(t) + 3];
      uint64_t parent_act = 0;
      int64_t sum = 0;
      int flags = 0;
      for (int j = 0; j < 3; ++j) {
        parent_act += magnitude(P.coef[centre[j]]);
        sum += P.coef[centre[j]];
        flags += P.flag[centre[j]];
      }
      const int sctx = sign_context(sum), fctx = 3 + std::min(flags, 2);
      for (uint32_t j = 0; j < 3; ++j) {
        const auto& fe = FE[4 * size_t(t) + j];
        const uint64_t act =
            parent_act + magnitude(normal_part[fe[kHalf[j][0]]]) + magnitude(normal_part[fe[kHalf[j][1]]]);
        if (!code_edge(halves + 3 * t + j, 3, act, sctx, fctx)) return false;
      }
    }
  }
  // Even vertices: their normal parts for the next level's contexts (0 without updates).
  std::fill(next.flag, next.flag + V, uint8_t(0));
  if (q.params.even == EvenUpdate::None) {
    std::fill(next.coef, next.coef + V, 0);
    return true;
  }
  c.stream(Stream::Even);
  const bool vector = q.params.even == EvenUpdate::Vector;
  // Version 2 (hint given): the summed magnitudes of the normal coefficients of the
  // vertex's new odd neighbours (all decoded by now) join the even update's activity
  // (q50: even bits -13..-17 % on rocker-arm, bunny, armadillo; their mean helped less).
  std::vector<uint64_t> around;
  if (hint) {
    around.assign(V, 0);
    for (uint32_t e = 0; e < E; ++e) {
      const uint64_t m = magnitude(normal_part[e]);
      for (uint32_t v : coarse.edge_vertices[e]) around[v] += m;
    }
  }
  for (uint32_t i = 0; i < V; ++i) {
    int cls = 0, sctx = 0;
    uint64_t act = 0;
    if (P.present && (i >= P.prev_vertices || P.prev_even)) {
      cls = i >= P.prev_vertices ? 1 : 2;
      act = magnitude(P.coef[i]);
      sctx = sign_context(P.coef[i]);
    }
    if (!around.empty()) act += around[i];
    if (!vector) {
      q.even_scalar[i] =
          int32_t(code_int_hot(c, M.kinds[kEvenScalar], cls, act, sctx, q.even_scalar[i], kMaxOrderCoefficient, &bad));
      next.coef[i] = q.even_scalar[i];
    } else {
      IVec3& x = q.even_vector[i];
      x[0] = int32_t(code_int_hot(c, M.kinds[kEvenNormal], cls, act, sctx, x[0], kMaxOrderCoefficient, &bad));
      x[1] = int32_t(code_int_hot(c, M.kinds[kEvenTangent], 0, magnitude(x[0]), 0, x[1], kMaxOrderCoefficient, &bad));
      x[2] = int32_t(code_int_hot(c, M.kinds[kEvenTangent], 1, magnitude(x[1]), 0, x[2], kMaxOrderCoefficient, &bad));
      next.coef[i] = x[0];
    }
    if (bad || !c.ok()) return false;
  }
  return true;
}

}  // namespace nmsh::coding
