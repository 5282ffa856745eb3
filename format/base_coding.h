// Base chunk of format version 2 (spec/nmsh-format.md section 6.2): the base
// connectivity as a traversal over triangle edges, each new triangle given by its apex
// (a new vertex, the front neighbour of one of the gate's ends, or an explicit index),
// then the positions with the parallelogram rule. Written once over the coder, like
// coefficient_coding.h; the coder tells encoder from decoder by C::kEncoding.
//
// The traversal fixes the triangle order, corner rotation and vertex numbering. A base
// in any order is first put into that order with base_traversal_order(); coding such a
// base reproduces it exactly, which the writer checks.
#pragma once
#include <unordered_map>

#include "format/coefficient_coding.h"

namespace nmsh::coding {

inline constexpr uint32_t kNoVertex = 0xFFFFFFFFu;

// How a vertex entered the traversal: across a gate a -> b whose triangle has apex x,
// or as corner k of a seed triangle (seed_corners = k earlier corners).
struct VertexBirth {
  bool across = false;
  uint32_t a = kNoVertex, b = kNoVertex, x = kNoVertex;  // across: gate ends and apex
  int seed_corners = 0;                                  // seed: earlier corners (0..2)
};

namespace detail {
inline uint64_t edge_key(uint32_t a, uint32_t b) { return uint64_t(a) << 32 | b; }
}  // namespace detail

// Connectivity. Encoder: `tris` holds the input (any order) on entry; decoder: F is
// `decoded_triangles`, and every array grows as triangles decode. Both sides: `tris`
// holds the triangles in traversal order and numbering on exit, `new_to_old` the input
// vertex of each traversal vertex (encoder; decoder: identity), `births` how each
// vertex was introduced. False on invalid data (decoder) or input the traversal cannot
// describe (non-manifold, unused vertices).
template <class C>
bool code_base_connectivity(C& c, ChunkModels& M, uint32_t V, std::vector<Tri>& tris,
                            std::vector<uint32_t>* new_to_old, std::vector<VertexBirth>* births,
                            size_t decoded_triangles = 0) {
  constexpr bool enc = C::kEncoding;
  const size_t F = enc ? tris.size() : decoded_triangles;
  c.stream(Stream::BaseConnectivity);
  // Encoder only: the input, its directed edges, and which input triangles are coded.
  std::vector<Tri> in;
  std::unordered_map<uint64_t, uint32_t> input_edge;
  std::vector<uint8_t> input_done;
  std::vector<uint32_t> old_to_new;
  size_t seed_scan = 0;
  if constexpr (enc) {
    in = tris;
    input_edge.reserve(3 * F);
    for (uint32_t t = 0; t < F; ++t)
      for (int k = 0; k < 3; ++k) {
        if (in[t][k] >= V) return false;
        if (!input_edge.emplace(detail::edge_key(in[t][k], in[t][(k + 1) % 3]), t).second) return false;
      }
    input_done.assign(F, 0);
    old_to_new.assign(V, kNoVertex);
  }
  new_to_old->clear();
  births->clear();
  // Gates: the directed edges of coded triangles; open while the triangle across is
  // not coded (and not known to be absent).
  struct Gate {
    uint32_t from, to, apex;
    uint8_t open;
  };
  std::vector<Gate> gates;
  std::vector<uint32_t> queue;
  std::unordered_map<uint64_t, uint32_t> gate_of;
  std::vector<std::vector<uint32_t>> in_gates, out_gates;  // per vertex, grown as vertices appear
  std::vector<Tri> out;
  if constexpr (enc) {  // trusted counts: reserve; the decoder grows with what decodes
    gates.reserve(3 * F);
    queue.reserve(3 * F);
    gate_of.reserve(3 * F);
    out.reserve(F);
    in_gates.reserve(V);
    out_gates.reserve(V);
  }
  uint32_t seen = 0;

  auto add_triangle = [&](const Tri& t) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return false;
    for (int k = 0; k < 3; ++k)
      if (gate_of.count(detail::edge_key(t[k], t[(k + 1) % 3]))) return false;  // edge used twice
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = t[k], v = t[(k + 1) % 3], g = static_cast<uint32_t>(gates.size());
      gates.push_back({u, v, t[(k + 2) % 3], 1});
      gate_of.emplace(detail::edge_key(u, v), g);
      auto opposite = gate_of.find(detail::edge_key(v, u));
      if (opposite != gate_of.end()) {
        gates[opposite->second].open = 0;
        gates[g].open = 0;
      } else {
        queue.push_back(g);
        in_gates[v].push_back(g);
        out_gates[u].push_back(g);
      }
    }
    out.push_back(t);
    return true;
  };
  // The most recent open gate of a list (closed ones are dropped from its end).
  auto last_open = [&](std::vector<uint32_t>& list) -> uint32_t {
    while (!list.empty() && !gates[list.back()].open) list.pop_back();
    return list.empty() ? kNoVertex : list.back();
  };
  auto new_vertex = [&](uint32_t old, const VertexBirth& birth) {
    if constexpr (enc) {
      old_to_new[old] = seen;
      new_to_old->push_back(old);
    } else {
      new_to_old->push_back(seen);
    }
    births->push_back(birth);
    in_gates.emplace_back();
    out_gates.emplace_back();
    return seen++;
  };
  auto explicit_index = [&](uint32_t id) -> uint32_t {
    const int n = std::bit_width(seen - 1);
    return c.direct(id, n);
  };

  size_t head = 0;
  int prev = 0;  // previous apex symbol class: 0 new, 1 via a, 2 other
  while (out.size() < F) {
    if (!c.ok()) return false;
    if (head == queue.size()) {
      // Seed: the first input triangle not yet coded, corners as stored.
      Tri t{0, 0, 0};
      if constexpr (enc) {
        while (seed_scan < F && input_done[seed_scan]) ++seed_scan;
        if (seed_scan == F) return false;
        input_done[seed_scan] = 1;
      }
      for (int k = 0; k < 3; ++k) {
        const uint32_t old = enc ? in[seed_scan][k] : 0;
        const bool is_new = enc && old_to_new[old] == kNoVertex;
        if (c.bit(M.seed_new[k], is_new)) {
          if (seen >= V) return false;
          VertexBirth b;
          b.seed_corners = k;
          t[k] = new_vertex(old, b);
        } else {
          if (seen == 0) return false;
          t[k] = explicit_index(enc ? old_to_new[old] : 0);
          if (t[k] >= seen) return false;
        }
      }
      if (!add_triangle(t)) return false;
      continue;
    }
    const uint32_t g = queue[head++];
    if (!gates[g].open) continue;
    const uint32_t a = gates[g].from, b = gates[g].to;
    uint32_t across_t = 0;
    bool has = false;
    if constexpr (enc) {
      auto it = input_edge.find(detail::edge_key((*new_to_old)[b], (*new_to_old)[a]));
      has = it != input_edge.end();
      if (has) {
        across_t = it->second;
        if (input_done[across_t]) return false;  // would have closed the gate
      }
    }
    if (!c.bit(M.has_triangle, has)) {
      gates[g].open = 0;  // a boundary edge
      continue;
    }
    const uint32_t ga = last_open(in_gates[a]), gb = last_open(out_gates[b]);
    const uint32_t ca = ga == kNoVertex ? kNoVertex : gates[ga].from;
    const uint32_t cb = gb == kNoVertex ? kNoVertex : gates[gb].to;
    uint32_t y_old = 0, y = kNoVertex;
    int symbol = 0;  // 0 new, 1 ca, 2 cb, 3 explicit
    if constexpr (enc) {
      input_done[across_t] = 1;
      const Tri& t = in[across_t];
      for (int k = 0; k < 3; ++k)
        if (t[k] != (*new_to_old)[a] && t[k] != (*new_to_old)[b]) y_old = t[k];
      y = old_to_new[y_old];
      symbol = y == kNoVertex ? 0 : y == ca ? 1 : y == cb ? 2 : 3;
    }
    if (c.bit(M.apex_new[prev], symbol == 0)) {
      if (seen >= V) return false;
      VertexBirth birth;
      birth.across = true;
      birth.a = a;
      birth.b = b;
      birth.x = gates[g].apex;
      y = new_vertex(y_old, birth);
      symbol = 0;
    } else if (ca != kNoVertex && c.bit(M.apex_via_a[prev], symbol == 1)) {
      y = ca;
      symbol = 1;
    } else if (cb != kNoVertex && cb != ca && c.bit(M.apex_via_b[prev], symbol == 2)) {
      y = cb;
      symbol = 2;
    } else {
      if (seen == 0) return false;
      y = explicit_index(enc ? y : 0);
      if (y >= seen) return false;
      symbol = 3;
    }
    c.symbol(symbol);
    prev = symbol == 0 ? 0 : symbol == 3 ? 2 : 1;
    if (!add_triangle(Tri{b, a, y})) return false;
  }
  if (seen != V) return false;  // a vertex in no triangle
  tris = std::move(out);
  return c.ok();
}

// Positions in traversal order: residuals against (3(a + b) - 2x) >> 2 across a gate, else the
// seed rule (midpoint of the two earlier seed corners, the one, or the previous vertex).
template <class C>
bool code_base_positions(C& c, ChunkModels& M, const std::vector<Tri>& tris, const std::vector<VertexBirth>& births,
                         std::vector<IVec3>& grid) {
  IntModels& mg = M.kinds[kBaseGrid];
  c.stream(Stream::BasePositions);
  // Seed corners: the seed triangle of each seed vertex, found in triangle order.
  std::vector<uint32_t> seed_of(grid.size(), kNoVertex);
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (seed_of[tris[t][k]] == kNoVertex) seed_of[tris[t][k]] = 3 * t + k;
  for (uint32_t v = 0; v < grid.size(); ++v) {
    const VertexBirth& bv = births[v];
    int64_t pred[3] = {0, 0, 0};
    for (int d = 0; d < 3; ++d) {
      if (bv.across) {
        // Half-way between the midpoint of a, b and the parallelogram a + b - x: a base
        // mesh is coarse, its dihedral angles large, and the full parallelogram
        // overshoots (base positions at q60: bunny 668 -> 649 bytes, armadillo 1,285
        // -> 1,238, spot 306 -> 298, rocker-arm 390 -> 384; the midpoint alone is between).
        pred[d] = (3 * (int64_t(grid[bv.a][d]) + int64_t(grid[bv.b][d])) - 2 * int64_t(grid[bv.x][d])) >> 2;
      } else {
        const Tri& t = tris[seed_of[v] / 3];
        if (bv.seed_corners == 2) pred[d] = (int64_t(grid[t[0]][d]) + int64_t(grid[t[1]][d])) >> 1;
        else if (bv.seed_corners == 1) pred[d] = grid[t[0]][d];
        else if (v > 0) pred[d] = grid[v - 1][d];
      }
    }
    if (!code_grid_point(c, mg, bv.across ? 3 : bv.seed_corners, pred, grid[v]) || !c.ok()) return false;
  }
  return true;
}

// The whole version-2 base chunk payload after its fixed fields. The decoder passes
// `decoded_triangles` (the header's F) and gets `tris` and `grid` filled.
template <class C>
bool code_base_v2(C& c, ChunkModels& M, uint32_t V, std::vector<Tri>& tris, std::vector<IVec3>& grid,
                  std::vector<uint32_t>* new_to_old, size_t decoded_triangles = 0) {
  std::vector<VertexBirth> births;
  if (!code_base_connectivity(c, M, V, tris, new_to_old, &births, decoded_triangles)) return false;
  // Every vertex appeared in a decoded triangle: V is now backed by data.
  if constexpr (!C::kEncoding) grid.assign(V, IVec3{0, 0, 0});
  return code_base_positions(c, M, tris, births, grid);
}

// A coder that codes nothing: runs the encoder side of the traversal to find the order.
struct OrderOnlyCoder {
  static constexpr bool kEncoding = true;
  int bit(BitModel&, int b) { return b; }
  uint32_t direct(uint32_t v, int) { return v; }
  void stream(Stream) {}
  void symbol(int64_t) {}
  bool ok() const { return true; }
};

// The base in version-2 traversal order: triangles (renumbered) and, for each new
// vertex, its index in the input. False if the base is not an oriented manifold with
// every vertex used.
inline bool base_traversal_order(const std::vector<Tri>& tris, uint32_t V, std::vector<Tri>* ordered,
                                 std::vector<uint32_t>* new_to_old) {
  OrderOnlyCoder c;
  ChunkModels M;
  *ordered = tris;
  std::vector<VertexBirth> births;
  return code_base_connectivity(c, M, V, *ordered, new_to_old, &births);
}

}  // namespace nmsh::coding
