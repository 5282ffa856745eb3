// Connectivity of the semi-regular pyramid and its canonical vertex order (normative,
// spec/nmsh-format.md "Canonical order"). Everything here follows from the base
// triangles alone, so encoder and decoder number every vertex the same way.
//
// Level l has vertices 0..V-1, triangles, and edges numbered 0..E-1. Refining:
//  - even vertices keep their numbers; the odd vertex of coarse edge e is V + e;
//  - coarse triangle t = (a,b,c) with odd vertices m0 (edge a-b), m1 (b-c), m2 (c-a)
//    becomes 4t+0 = (a,m0,m2), 4t+1 = (m0,b,m1), 4t+2 = (m2,m1,c), 4t+3 = (m0,m1,m2);
//  - fine edges: 2e and 2e+1 are the halves of coarse edge e at its first and second
//    endpoint, 2E + 3t + j the interior edges of t (j=0: m0-m2, j=1: m1-m0, j=2: m2-m1).
// Base edges are numbered by first use, scanning triangles in order and each
// triangle's edges corner 0->1, 1->2, 2->0; an edge's first endpoint is where it was
// first used from.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

inline constexpr uint32_t kNoFace = 0xFFFFFFFFu;

// Resizes a vector whose every element the caller then overwrites: when it has to grow,
// the old contents are dropped instead of copied into the new buffer (the decoder's
// arrays grow fourfold per level; the copies were most of the WASM time in std::vector).
template <class T>
void resize_for_overwrite(std::vector<T>& v, size_t n) {
  if (n > v.capacity()) v.clear();
  v.resize(n);
}

struct LevelTopology {
  uint32_t vertex_count = 0;
  std::vector<Tri> triangles;
  std::vector<std::array<uint32_t, 2>> edge_vertices;  // (first, second) endpoint
  std::vector<std::array<uint32_t, 2>> edge_faces;     // first user, other (kNoFace on a boundary)
  std::vector<std::array<uint32_t, 3>> face_edges;     // edge of corner k -> k+1

  uint32_t edge_count() const { return static_cast<uint32_t>(edge_vertices.size()); }
};

// The arrays of one level's topology as pointers: a LevelTopology's, or the decoder's
// own containers (format/flat_array.h), so that both run the same refinement code.
struct TopologyView {
  uint32_t vertex_count = 0, edge_count = 0;
  size_t triangle_count = 0;
  const Tri* triangles = nullptr;
  const std::array<uint32_t, 2>* edge_vertices = nullptr;
  const std::array<uint32_t, 2>* edge_faces = nullptr;
  const std::array<uint32_t, 3>* face_edges = nullptr;
};
inline TopologyView view_of(const LevelTopology& t) {
  return {t.vertex_count,         t.edge_count(),        t.triangles.size(), t.triangles.data(),
          t.edge_vertices.data(), t.edge_faces.data(), t.face_edges.data()};
}

// Topology of the base mesh. False with a message when a triangle has an index out of
// range or a repeated index, an edge has more than two triangles, or two triangles use
// an edge in the same direction (the base must be an oriented manifold, possibly with
// boundary). O(F log F).
bool build_base_topology(const std::vector<Tri>& triangles, uint32_t vertex_count, LevelTopology* out,
                         std::string* error);

// One 1-to-4 refinement. Linear time, no searching.
void refine_topology(const LevelTopology& coarse, LevelTopology* fine);
// The same into arrays the caller sized: 4F triangles and face edges, 2E + 3F edge
// vertices and edge faces (fine vertex count V + E).
// With coarse_local (the coarse level's edge_local table of format/reconstruct.h's
// OddPrediction: edge e's local index in its first and second face, k0 | k1 << 2), also
// the fine level's corner tables, which the butterfly prediction of the next level reads:
// fine_across (per fine corner-edge 3f + k, the corner across edge k of f, kNoFace on a
// boundary; 12F entries) and fine_local (2E + 3F), found from the structure of the
// refinement instead of a pass over the fine edges.
void refine_topology(const TopologyView& coarse, Tri* triangles, std::array<uint32_t, 3>* face_edges,
                     std::array<uint32_t, 2>* edge_vertices, std::array<uint32_t, 2>* edge_faces,
                     const uint8_t* coarse_local = nullptr, uint32_t* fine_across = nullptr,
                     uint8_t* fine_local = nullptr);

// The same for the work items [begin, end) only: item t < F is coarse triangle t (its four
// children, interior edges and corner tables), item F + e coarse edge e (its halves).
// Disjoint ranges write disjoint elements (the stream decoder's threads each take some).
void refine_topology_range(const TopologyView& coarse, Tri* triangles, std::array<uint32_t, 3>* face_edges,
                           std::array<uint32_t, 2>* edge_vertices, std::array<uint32_t, 2>* edge_faces,
                           const uint8_t* coarse_local, uint32_t* fine_across, uint8_t* fine_local, size_t begin,
                           size_t end);

// Vertex and triangle counts after `levels` refinements of a base, computed without
// building anything (used to validate headers before allocating). Saturates at UINT64_MAX.
struct LevelCounts {
  uint64_t vertices, edges, triangles;
};
LevelCounts level_counts(uint64_t vertices, uint64_t edges, uint64_t triangles, int levels);

}  // namespace nmsh
