// Edge table and topology checks on an indexed triangle mesh (flat arrays, sort-based,
// O(F log F)). Used by validation; also usable by any stage that needs edge adjacency.
// All functions assume indices are in range and no triangle repeats a vertex.
#pragma once
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

// Key of the undirected edge {a, b}: the same for (a, b) and (b, a).
inline uint64_t undirected_edge_key(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
}

// Union-find over 0..n-1 with path halving; a set's root is its smallest member.
struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) { parent[x] = parent[parent[x]]; x = parent[x]; }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a); b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The 3F directed half-edges grouped by undirected edge. Half-edge h = 3*t + i runs from
// triangles[t][i] to triangles[t][(i+1)%3]. Undirected edge e owns the half-edges
// half_edges[edge_begin[e] .. edge_begin[e+1]); 1 = boundary, 2 = interior, >2 = non-manifold.
struct EdgeTable {
  std::vector<uint32_t> half_edges;
  std::vector<uint32_t> edge_begin;  // size num_edges() + 1
  size_t num_edges() const { return edge_begin.empty() ? 0 : edge_begin.size() - 1; }
  uint32_t faces_of(size_t e) const { return edge_begin[e + 1] - edge_begin[e]; }
};

void build_edge_table(const Mesh& m, EdgeTable& table);

inline uint32_t half_edge_from(const Mesh& m, uint32_t h) { return m.triangles[h / 3][h % 3]; }
inline uint32_t half_edge_to(const Mesh& m, uint32_t h) { return m.triangles[h / 3][(h % 3 + 1) % 3]; }

// Faces sorted by their sorted vertex triple, then index: faces with one vertex set
// (duplicates, in either orientation) are adjacent, the first-listed first.
struct FaceKey {
  Tri v;  // sorted vertices
  uint32_t f;
};
std::vector<FaceKey> faces_by_vertex_set(const Mesh& m);

struct TopologyIssue {
  enum Kind { DuplicateFace = 0, NonManifoldEdge = 1, NonManifoldVertex = 2, InconsistentOrientation = 3 };
  Kind kind;
  uint32_t a = 0, b = 0;  // vertices: the edge (a, b), or the vertex a
  uint32_t f = 0, g = 0;  // faces involved (duplicate pair, or the two same-direction faces)
  uint32_t count = 0;     // faces on a non-manifold edge, fans at a non-manifold vertex
};

// Every duplicate face (same vertex set), non-manifold edge, non-manifold vertex (star not
// one fan) and inconsistently oriented interior edge, in that kind order.
void find_topology_issues(const Mesh& m, const EdgeTable& table, std::vector<TopologyIssue>& issues);

struct TopologyStats {
  size_t used_vertices = 0, edges = 0, faces = 0;
  size_t components = 0;  // components that have at least one face
  size_t boundary_loops = 0;
  int euler_characteristic = 0;  // over referenced vertices
  int genus = 0;                 // sum over components of (2 - chi_c - loops_c) / 2
};

// Requires a mesh without topology issues (manifold, oriented).
TopologyStats topology_stats(const Mesh& m, const EdgeTable& table);

}  // namespace nmsh
