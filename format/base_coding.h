// Base chunk of format versions 2 to 5 (spec/nmsh-format.md sections 6.2-6.5): the
// base connectivity as a traversal over triangle edges, each new triangle given by its
// apex (a new vertex, the front neighbour of one of the gate's ends, a vertex further
// along the front (version 3), or an explicit index; version 4 adds fan and boundary
// contexts), then the positions with parallelogram rules, in birth order or (version 5)
// most parallelograms first. Written once over the coder, like coefficient_coding.h; the
// coder tells encoder from decoder by C::kEncoding.
//
// The traversal fixes the triangle order, corner rotation and vertex numbering. A base
// in any order is first put into that order with base_traversal_order(); coding such a
// base reproduces it exactly, which the writer checks.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "format/coefficient_coding.h"
#include "format/edge_map.h"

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
inline int64_t floor_div(int64_t a, int64_t b) {  // b > 0
  const int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
}  // namespace detail

// Version 3: the farthest an explicit apex may lie along the front (section 6.3).
inline constexpr int kMaxFrontWalk = 64;

// How base positions are predicted (version 3's Base_Predictor byte; version 2 is
// {2, kBirthGate}). A parallelogram across edge (a, b) of a decoded triangle with apex
// x, damped by `damping` quarters: (a + b) / 2 + damping / 4 * ((a + b) / 2 - x);
// 4 is the full parallelogram a + b - x, 0 the midpoint. Version 5 adds the order in
// which the positions are coded.
struct BasePredictor {
  enum Mode : uint8_t {
    kBirthGate = 0,  // the gate the vertex was born across (degree order: its first parallelogram)
    kMean = 1,       // the mean of every parallelogram of decoded vertices
    kChosen = 2,     // one of those or their mean, chosen per vertex (coded)
  };
  enum Order : uint8_t {
    kTraversal = 0,  // vertex numbers, the connectivity's birth order
    kDegree = 1,     // version 5: the vertex with the most parallelograms next
  };
  uint8_t damping = 2;  // quarters, 0..4
  uint8_t mode = kBirthGate;
  uint8_t order = kTraversal;
  bool operator==(const BasePredictor&) const = default;
};
// The predictors a writer of format `version` may choose from (version 2 has one).
inline std::vector<BasePredictor> base_predictor_candidates(int version) {
  if (version < 3) return {BasePredictor{}};
  std::vector<BasePredictor> out;
  for (uint8_t order = 0; order < (version >= 5 ? 2 : 1); ++order)
    for (uint8_t mode : {BasePredictor::kBirthGate, BasePredictor::kMean, BasePredictor::kChosen})
      for (uint8_t damping : {2, 3, 4}) out.push_back({damping, mode, order});
  return out;
}
inline uint8_t predictor_byte(BasePredictor p) { return uint8_t(p.damping | p.mode << 3 | p.order << 5); }
// Versions 3 and 4 have no order bit: there bits 3-7 are the mode, so the same bytes are valid.
inline bool parse_predictor_byte(uint8_t b, BasePredictor* p, int version) {
  p->damping = b & 7;
  p->mode = (b >> 3) & 3;
  p->order = (b >> 5) & 1;
  return p->damping <= 4 && p->mode <= BasePredictor::kChosen && (b >> 6) == 0 &&
         (p->order == BasePredictor::kTraversal || version >= 5);
}

// Connectivity. Encoder: `tris` holds the input (any order) on entry; decoder: F is
// `decoded_triangles`, and every array grows as triangles decode. Both sides: `tris`
// holds the triangles in traversal order and numbering on exit, `new_to_old` the input
// vertex of each traversal vertex (encoder; decoder: identity), `births` how each
// vertex was introduced. False on invalid data (decoder) or input the traversal cannot
// describe (non-manifold, unused vertices). Version 2 takes gates first in, first out;
// version 3 last in, first out (the traversal spirals, and its front neighbours predict
// more apexes: 0.6-0.9 bits per vertex less) and finds explicit apexes along the front.
template <class C>
bool code_base_connectivity(C& c, ChunkModels& M, uint32_t V, std::vector<Tri>& tris,
                            std::vector<uint32_t>* new_to_old, std::vector<VertexBirth>* births, int version,
                            size_t decoded_triangles = 0) {
  constexpr bool enc = C::kEncoding;
  const bool lifo = version >= 3;
  const size_t F = enc ? tris.size() : decoded_triangles;
  c.stream(Stream::BaseConnectivity);
  // Encoder only: the input, its directed edges, and which input triangles are coded.
  std::vector<Tri> in;
  EdgeMap input_edge;
  std::vector<uint8_t> input_done;
  std::vector<uint32_t> old_to_new;
  size_t seed_scan = 0;
  if constexpr (enc) {
    in = tris;
    input_edge.reserve(3 * F);
    for (uint32_t t = 0; t < F; ++t)
      for (int k = 0; k < 3; ++k) {
        if (in[t][k] >= V) return false;
        if (!input_edge.insert(detail::edge_key(in[t][k], in[t][(k + 1) % 3]), t)) return false;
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
  EdgeMap gate_of;
  // Per vertex, the open gates into and out of it as stacks linked through the gates
  // (most recent first; closed ones are unlinked when met): flat arrays, no per-vertex
  // allocation. Grown as vertices appear.
  std::vector<uint32_t> in_top, out_top, in_next, out_next;
  // Version 4: triangles decoded around each vertex, and its boundary edges found so far:
  // a vertex's fan closes when its count nears the valence (mostly 6), which the apex
  // contexts see (as Edgebreaker's valence coders do).
  const bool valence_ctx = version >= 4;
  std::vector<uint8_t> fan, rim;
  std::vector<Tri> out;
  if constexpr (enc) {  // trusted counts: reserve; the decoder grows with what decodes
    gates.reserve(3 * F);
    queue.reserve(3 * F);
    gate_of.reserve(3 * F);
    out.reserve(F);
    in_top.reserve(V);
    out_top.reserve(V);
    in_next.reserve(3 * F);
    out_next.reserve(3 * F);
  }
  uint32_t seen = 0;

  auto add_triangle = [&](const Tri& t) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return false;
    for (int k = 0; k < 3; ++k)
      if (gate_of.contains(detail::edge_key(t[k], t[(k + 1) % 3]))) return false;  // edge used twice
    if (valence_ctx)
      for (int k = 0; k < 3; ++k) fan[t[k]] = uint8_t(std::min(fan[t[k]] + 1, 255));
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = t[k], v = t[(k + 1) % 3], g = static_cast<uint32_t>(gates.size());
      gates.push_back({u, v, t[(k + 2) % 3], 1});
      in_next.push_back(kNoVertex);
      out_next.push_back(kNoVertex);
      gate_of.insert(detail::edge_key(u, v), g);
      const uint32_t opposite = gate_of.find(detail::edge_key(v, u));
      if (opposite != EdgeMap::kAbsent) {
        gates[opposite].open = 0;
        gates[g].open = 0;
      } else {
        queue.push_back(g);
        in_next[g] = in_top[v];
        in_top[v] = g;
        out_next[g] = out_top[u];
        out_top[u] = g;
      }
    }
    out.push_back(t);
    return true;
  };
  // The most recent open gate into (out of) vertex u; closed ones are unlinked.
  auto last_open_in = [&](uint32_t u) -> uint32_t {
    uint32_t& top = in_top[u];
    while (top != kNoVertex && !gates[top].open) top = in_next[top];
    return top;
  };
  auto last_open_out = [&](uint32_t u) -> uint32_t {
    uint32_t& top = out_top[u];
    while (top != kNoVertex && !gates[top].open) top = out_next[top];
    return top;
  };
  auto new_vertex = [&](uint32_t old, const VertexBirth& birth) {
    if constexpr (enc) {
      old_to_new[old] = seen;
      new_to_old->push_back(old);
    } else {
      new_to_old->push_back(seen);
    }
    births->push_back(birth);
    if (valence_ctx) {
      fan.push_back(0);
      rim.push_back(0);
    }
    in_top.push_back(kNoVertex);
    out_top.push_back(kNoVertex);
    return seen++;
  };
  auto explicit_index = [&](uint32_t id) -> uint32_t {
    const int n = std::bit_width(seen - 1);
    return c.direct(id, n);
  };
  // Version 3: the vertex `steps` steps along the front from u, backwards (through the
  // last open gate into each vertex) or forwards (out of it); kNoVertex if the front ends.
  auto front_walk = [&](uint32_t u, bool forward, int steps) {
    for (int s = 0; s < steps && u != kNoVertex; ++s) {
      const uint32_t gu = forward ? last_open_out(u) : last_open_in(u);
      u = gu == kNoVertex ? kNoVertex : forward ? gates[gu].to : gates[gu].from;
    }
    return u;
  };

  size_t head = 0;
  int prev = 0;  // previous apex symbol class: 0 new, 1 via a, 2 other
  while (out.size() < F) {
    if (!c.ok()) return false;
    if (lifo ? queue.empty() : head == queue.size()) {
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
    uint32_t g;
    if (lifo) {
      g = queue.back();
      queue.pop_back();
    } else {
      g = queue[head++];
    }
    if (!gates[g].open) continue;
    const uint32_t a = gates[g].from, b = gates[g].to;
    uint32_t across_t = 0;
    bool has = false;
    if constexpr (enc) {
      const uint32_t across = input_edge.find(detail::edge_key((*new_to_old)[b], (*new_to_old)[a]));
      has = across != EdgeMap::kAbsent;
      if (has) {
        across_t = across;
        if (input_done[across_t]) return false;  // would have closed the gate
      }
    }
    // Version 4 contexts: boundary edges already at the gate's ends (0, 1, 2+), and the
    // fan sizes of its ends (3-, 4, 5, 6+ triangles each).
    const int rim_ctx = valence_ctx ? std::min(rim[a] + rim[b], 2) : 0;
    const int fan_ctx = valence_ctx ? 4 * std::clamp(fan[a] - 3, 0, 3) + std::clamp(fan[b] - 3, 0, 3) : 0;
    if (!c.bit(M.has_triangle4[rim_ctx], has)) {
      gates[g].open = 0;  // a boundary edge
      if (valence_ctx) {
        rim[a] = uint8_t(std::min(rim[a] + 1, 255));
        rim[b] = uint8_t(std::min(rim[b] + 1, 255));
      }
      continue;
    }
    const uint32_t ga = last_open_in(a), gb = last_open_out(b);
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
    if (c.bit(M.apex_new4[prev][fan_ctx], symbol == 0)) {
      if (seen >= V) return false;
      VertexBirth birth;
      birth.across = true;
      birth.a = a;
      birth.b = b;
      birth.x = gates[g].apex;
      y = new_vertex(y_old, birth);
      symbol = 0;
    } else if (ca != kNoVertex && c.bit(M.apex_via_a4[prev][fan_ctx], symbol == 1)) {
      y = ca;
      symbol = 1;
    } else if (cb != kNoVertex && cb != ca && c.bit(M.apex_via_b4[prev][fan_ctx], symbol == 2)) {
      y = cb;
      symbol = 2;
    } else {
      if (seen == 0) return false;
      // Version 3: the apex is mostly a few steps along the front from a (backwards) or
      // b (forwards); the encoder codes the shorter walk, at least 2 steps (1 is ca, cb).
      int walk = 0;
      bool forward = false;
      if constexpr (enc) {
        if (lifo) {
          uint32_t u[2] = {ca, cb};  // one step along each direction
          for (int s = 2; s <= kMaxFrontWalk && !walk; ++s)
            for (const bool fw : {false, true}) {
              u[fw] = front_walk(u[fw], fw, 1);
              if (!walk && u[fw] == y && u[fw] != kNoVertex) {
                walk = s;
                forward = fw;
              }
            }
        }
      }
      if (lifo && c.bit(M.apex_walk[prev], walk != 0)) {
        forward = c.bit(M.walk_forward, forward);
        bool bad = false;
        const int64_t s = 2 + code_int(c, M.kinds[kBaseIndex], forward, 0, 0, walk - 2, kMaxOrderBase, &bad);
        if (bad || s < 2 || s > kMaxFrontWalk) return false;
        y = front_walk(forward ? b : a, forward, int(s));
        if (y == kNoVertex) return false;
      } else {
        y = explicit_index(enc ? y : 0);
        if (y >= seen) return false;
      }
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

// The parallelograms that predict vertex v from decoded vertices (all < v): for each
// triangle (v, a, b) of `tris` in order whose edge b -> a is in a triangle with apex x,
// a, b, x < v. Flat arrays: each vertex's corners, and the directed edges in an EdgeMap
// (no scan of a high-valence vertex's fan, which would make a fan of n triangles cost n^2).
struct Parallelograms {
  const std::vector<Tri>& tris;
  std::vector<uint32_t> first;   // per vertex: its corners in `corner`
  std::vector<uint32_t> corner;  // 3 t + k of each vertex's corners, by triangle
  std::vector<uint32_t> across;  // per corner 3 t + k: the apex across its opposite edge, or kNoVertex

  Parallelograms(const std::vector<Tri>& t, size_t V)
      : tris(t), first(V + 1, 0), corner(3 * t.size()), across(3 * t.size(), kNoVertex) {
    for (const Tri& f : tris)
      for (uint32_t v : f) ++first[v + 1];
    for (size_t v = 0; v < V; ++v) first[v + 1] += first[v];
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    EdgeMap edge_apex;  // directed edge -> apex (a manifold has each directed edge once)
    edge_apex.reserve(3 * tris.size());
    for (uint32_t f = 0; f < tris.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        corner[fill[tris[f][k]]++] = 3 * f + k;
        edge_apex.insert(detail::edge_key(tris[f][k], tris[f][(k + 1) % 3]), tris[f][(k + 2) % 3]);
      }
    for (uint32_t f = 0; f < tris.size(); ++f)
      for (int k = 0; k < 3; ++k)  // corner k's opposite edge a -> b; the twin b -> a
        across[3 * f + k] = edge_apex.find(detail::edge_key(tris[f][(k + 2) % 3], tris[f][(k + 1) % 3]));
  }
  // Calls f(a, b, x) for each parallelogram of v, in triangle order.
  template <class F>
  void each(uint32_t v, F&& f) const {
    for (uint32_t i = first[v]; i < first[v + 1]; ++i) {
      const Tri& t = tris[corner[i] / 3];
      const int k = int(corner[i] % 3);
      const uint32_t a = t[(k + 1) % 3], b = t[(k + 2) % 3], x = across[corner[i]];
      if (a < v && b < v && x < v) f(a, b, x);  // kNoVertex (a boundary edge) is never < v
    }
  }
};

// 8 x the damped parallelogram across (a, b) with apex x, per component.
inline void parallelogram8(const std::vector<IVec3>& g, uint32_t a, uint32_t b, uint32_t x, int damping,
                           int64_t out[3]) {
  for (int d = 0; d < 3; ++d)
    out[d] = (4 + damping) * (int64_t(g[a][d]) + int64_t(g[b][d])) - 2 * damping * int64_t(g[x][d]);
}

// Encoder: a stand-in for a residual's cost, to choose among candidate predictions.
inline double residual_cost(const IVec3& g, const int64_t pred[3]) {
  double bits = 0;
  for (int d = 0; d < 3; ++d) bits += std::log2(1.0 + double(magnitude(int64_t(g[d]) - pred[d])));
  return bits;
}

// Modes 1 and 2 over the parallelograms `cand` (8 x each, `sum` their sum): their mean, or
// in mode 2 with two or more, the mean or one of them, coded in unary (choice 0 the
// mean, i >= 1 parallelogram i; each bit "this one"; the encoder picks the cheapest).
template <class C>
void mean_or_chosen(C& c, ChunkModels& M, const std::vector<std::array<int64_t, 3>>& cand, const int64_t sum[3],
                    uint8_t mode, const IVec3& g, int64_t pred[3]) {
  const int n = int(cand.size());
  for (int d = 0; d < 3; ++d) pred[d] = detail::floor_div(sum[d], 8 * int64_t(n));
  if (mode != BasePredictor::kChosen || n < 2) return;
  int choice = 0;
  if constexpr (C::kEncoding) {
    double best = residual_cost(g, pred);
    for (int i = 0; i < n; ++i) {
      int64_t q[3];
      for (int d = 0; d < 3; ++d) q[d] = cand[i][d] >> 3;
      const double cost = residual_cost(g, q);
      if (cost < best) best = cost, choice = i + 1;
    }
  }
  int i = 0;
  while (i < n && !c.bit(M.base_choice[std::min(n, 4) - 2][std::min(i, 3)], choice == i)) ++i;
  if (i > 0)
    for (int d = 0; d < 3; ++d) pred[d] = cand[i - 1][d] >> 3;
}

// Encoder only: a coder may move grid point g before it is coded, given its prediction
// (codec/remesh/base_grid_choice.h: a cheaper point within the quantization's freedom).
// The decoder's coders have no `choose`, and nothing changes for them.
template <class C>
inline void choose_grid_point(C& c, IntModels& mg, int cls, uint32_t v, const int64_t pred[3], IVec3& g) {
  if constexpr (requires { c.choose(mg, cls, v, pred, g); }) c.choose(mg, cls, v, pred, g);
}

// Version 5: positions in an order derived from the connectivity alone, so that a vertex
// is coded when the most parallelograms predict it (as Draco's max-prediction-degree
// traversal; the traversal's birth order gives most vertices one). count[v] = how many
// of v's parallelograms are complete (a triangle (v, a, b) whose twin across b -> a has
// all three corners coded); the next vertex is the most recently raised one with two or
// more, else with one (Draco's two priorities; three measured no better); with none, the
// uncoded corners of the first triangle that has one, like a seed. Linear: every
// parallelogram raises one count once.
template <class C>
bool code_base_positions_by_degree(C& c, ChunkModels& M, const std::vector<Tri>& tris, BasePredictor p,
                                   std::vector<IVec3>& grid, const Parallelograms* pg = nullptr) {
  IntModels& mg = M.kinds[kBaseGrid];
  c.stream(Stream::BasePositions);
  const size_t V = grid.size();
  std::unique_ptr<Parallelograms> own;
  if (!pg) pg = (own = std::make_unique<Parallelograms>(tris, V)).get();
  constexpr int cap = 2;
  std::vector<uint8_t> coded(V, 0), done(tris.size(), 0), count(V, 0);
  std::vector<uint32_t> stack[cap];
  size_t next_tri = 0;
  uint32_t last = kNoVertex;
  std::vector<std::array<int64_t, 3>> cand;
  auto mark = [&](uint32_t u) {
    coded[u] = 1;
    last = u;
    for (uint32_t i = pg->first[u]; i < pg->first[u + 1]; ++i) {
      const uint32_t f = pg->corner[i] / 3;
      if (++done[f] != 3) continue;
      for (int k = 0; k < 3; ++k) {  // f is complete: a parallelogram for each apex across its edges
        const uint32_t y = pg->across[3 * f + k];
        if (y == kNoVertex || coded[y]) continue;
        if (count[y] < 255) ++count[y];
        stack[std::min<int>(count[y], cap) - 1].push_back(y);
      }
    }
  };
  auto code = [&](uint32_t v, int cls, const int64_t pred[3]) {
    choose_grid_point(c, mg, cls, v, pred, grid[v]);
    if (!code_grid_point(c, mg, cls, pred, grid[v]) || !c.ok()) return false;
    mark(v);
    return true;
  };
  for (size_t n_coded = 0; n_coded < V;) {
    uint32_t v = kNoVertex;
    for (int b = cap - 1; b >= 0 && v == kNoVertex; --b)
      while (!stack[b].empty()) {
        const uint32_t y = stack[b].back();
        stack[b].pop_back();
        if (!coded[y]) {  // on the one-parallelogram stack only while its count is 1
          v = y;
          break;
        }
      }
    if (v == kNoVertex) {  // a new component (or part): the first triangle not fully coded
      while (next_tri < tris.size() && done[next_tri] == 3) ++next_tri;
      if (next_tri == tris.size()) return false;  // unreachable: every vertex is in a triangle
      const Tri& t = tris[next_tri];
      for (int k = 0; k < 3; ++k) {
        if (coded[t[k]]) continue;
        int64_t pred[3] = {0, 0, 0};
        int known = 0;
        uint32_t ks[2];
        for (int j = 0; j < 3; ++j)
          if (coded[t[j]] && known < 2) ks[known++] = t[j];
        for (int d = 0; d < 3; ++d) {
          if (known == 2) pred[d] = (int64_t(grid[ks[0]][d]) + int64_t(grid[ks[1]][d])) >> 1;
          else if (known == 1) pred[d] = grid[ks[0]][d];
          else if (last != kNoVertex) pred[d] = grid[last][d];
        }
        if (!code(t[k], known, pred)) return false;
        ++n_coded;
      }
      continue;
    }
    cand.clear();
    int64_t sum[3] = {0, 0, 0};
    for (uint32_t i = pg->first[v]; i < pg->first[v + 1]; ++i) {
      const Tri& t = tris[pg->corner[i] / 3];
      const int k = int(pg->corner[i] % 3);
      const uint32_t a = t[(k + 1) % 3], b = t[(k + 2) % 3], x = pg->across[pg->corner[i]];
      if (x == kNoVertex || !coded[a] || !coded[b] || !coded[x]) continue;
      std::array<int64_t, 3> q;
      parallelogram8(grid, a, b, x, p.damping, q.data());
      for (int d = 0; d < 3; ++d) sum[d] += q[d];
      cand.push_back(q);
    }
    int64_t pred[3];
    if (p.mode == BasePredictor::kBirthGate)
      for (int d = 0; d < 3; ++d) pred[d] = cand[0][d] >> 3;
    else
      mean_or_chosen(c, M, cand, sum, p.mode, grid[v], pred);
    if (!code(v, 3, pred)) return false;  // class by count measured no better
    ++n_coded;
  }
  return true;
}

// Positions in traversal order. A vertex born across a gate: residuals against the
// parallelogram rule of `p` (version 2: across its birth gate, damping 2); a seed
// corner: the midpoint of the two earlier seed corners, the one, or the previous vertex.
// `pg` (optional): the parallelograms of `tris`, when the caller codes several times.
template <class C>
bool code_base_positions(C& c, ChunkModels& M, const std::vector<Tri>& tris, const std::vector<VertexBirth>& births,
                         BasePredictor p, std::vector<IVec3>& grid, const Parallelograms* pg = nullptr) {
  if (p.order == BasePredictor::kDegree) return code_base_positions_by_degree(c, M, tris, p, grid, pg);
  IntModels& mg = M.kinds[kBaseGrid];
  c.stream(Stream::BasePositions);
  // Seed corners: the seed triangle of each seed vertex, found in triangle order.
  std::vector<uint32_t> seed_of(grid.size(), kNoVertex);
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (seed_of[tris[t][k]] == kNoVertex) seed_of[tris[t][k]] = 3 * t + k;
  std::unique_ptr<Parallelograms> own;
  if (p.mode != BasePredictor::kBirthGate && !pg) pg = (own = std::make_unique<Parallelograms>(tris, grid.size())).get();
  std::vector<std::array<int64_t, 3>> cand;  // kChosen: 8 x each parallelogram
  for (uint32_t v = 0; v < grid.size(); ++v) {
    const VertexBirth& bv = births[v];
    int64_t pred[3] = {0, 0, 0};
    if (bv.across && p.mode == BasePredictor::kBirthGate) {
      // Version 2 (damping 2): a base mesh is coarse, its dihedral angles large, and the
      // full parallelogram overshoots (base positions at q60: bunny 668 -> 649 bytes).
      parallelogram8(grid, bv.a, bv.b, bv.x, p.damping, pred);
      for (int d = 0; d < 3; ++d) pred[d] >>= 3;
    } else if (bv.across) {
      // The birth gate's triangle is decoded, so v has at least one parallelogram.
      cand.clear();
      int64_t sum[3] = {0, 0, 0};
      pg->each(v, [&](uint32_t a, uint32_t b, uint32_t x) {
        std::array<int64_t, 3> q;
        parallelogram8(grid, a, b, x, p.damping, q.data());
        for (int d = 0; d < 3; ++d) sum[d] += q[d];
        cand.push_back(q);
      });
      mean_or_chosen(c, M, cand, sum, p.mode, grid[v], pred);
    } else {
      const Tri& t = tris[seed_of[v] / 3];
      for (int d = 0; d < 3; ++d) {
        if (bv.seed_corners == 2) pred[d] = (int64_t(grid[t[0]][d]) + int64_t(grid[t[1]][d])) >> 1;
        else if (bv.seed_corners == 1) pred[d] = grid[t[0]][d];
        else if (v > 0) pred[d] = grid[v - 1][d];
      }
    }
    const int cls = bv.across ? 3 : bv.seed_corners;
    choose_grid_point(c, mg, cls, v, pred, grid[v]);
    if (!code_grid_point(c, mg, cls, pred, grid[v]) || !c.ok()) return false;
  }
  return true;
}

// The whole base chunk payload of version 2 or 3 after its fixed fields (version 2:
// `p` is {2, kBirthGate}). The decoder passes `decoded_triangles` (the header's F) and
// gets `tris` and `grid` filled.
template <class C>
bool code_base_traversal(C& c, ChunkModels& M, uint32_t V, std::vector<Tri>& tris, std::vector<IVec3>& grid,
                         std::vector<uint32_t>* new_to_old, int version, BasePredictor p,
                         size_t decoded_triangles = 0) {
  std::vector<VertexBirth> births;
  if (!code_base_connectivity(c, M, V, tris, new_to_old, &births, version, decoded_triangles)) return false;
  // Every vertex appeared in a decoded triangle: V is now backed by data.
  if constexpr (!C::kEncoding) grid.assign(V, IVec3{0, 0, 0});
  return code_base_positions(c, M, tris, births, p, grid);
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

// The base in the traversal order of format `version` (2 or 3; version 1 codes any
// order): triangles (renumbered) and, for each new vertex, its index in the input.
// False if the base is not an oriented manifold with every vertex used.
inline bool base_traversal_order(const std::vector<Tri>& tris, uint32_t V, std::vector<Tri>* ordered,
                                 std::vector<uint32_t>* new_to_old, int version) {
  OrderOnlyCoder c;
  ChunkModels M;
  *ordered = tris;
  std::vector<VertexBirth> births;
  return code_base_connectivity(c, M, V, *ordered, new_to_old, &births, version);
}

}  // namespace nmsh::coding
