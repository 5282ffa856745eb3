// Sort-based edge table, manifoldness / orientation checks and Euler numbers.
#include "codec/mesh/topology.h"

#include <algorithm>
#include <numeric>

namespace nmsh {
void build_edge_table(const Mesh& m, EdgeTable& table) {
  const size_t nh = m.triangles.size() * 3;
  struct Rec { uint64_t key; uint32_t h; };
  std::vector<Rec> recs(nh);
  for (uint32_t h = 0; h < nh; ++h) recs[h] = {undirected_edge_key(half_edge_from(m, h), half_edge_to(m, h)), h};
  // (key, h) order makes the table, and so every message, deterministic.
  std::sort(recs.begin(), recs.end(), [](const Rec& x, const Rec& y) { return x.key != y.key ? x.key < y.key : x.h < y.h; });
  table.half_edges.resize(nh);
  table.edge_begin.clear();
  table.edge_begin.reserve(nh / 2 + 2);
  for (size_t i = 0; i < nh; ++i) {
    if (i == 0 || recs[i].key != recs[i - 1].key) table.edge_begin.push_back(uint32_t(i));
    table.half_edges[i] = recs[i].h;
  }
  table.edge_begin.push_back(uint32_t(nh));
}

std::vector<FaceKey> faces_by_vertex_set(const Mesh& m) {
  std::vector<FaceKey> keys(m.triangles.size());
  for (uint32_t f = 0; f < keys.size(); ++f) {
    Tri t = m.triangles[f];
    std::sort(t.begin(), t.end());
    keys[f] = {t, f};
  }
  std::sort(keys.begin(), keys.end(), [](const FaceKey& x, const FaceKey& y) { return x.v != y.v ? x.v < y.v : x.f < y.f; });
  return keys;
}

void find_topology_issues(const Mesh& m, const EdgeTable& table, std::vector<TopologyIssue>& issues) {
  issues.clear();
  const size_t nf = m.triangles.size();

  // Duplicate faces: equal sorted vertex triples (either orientation).
  {
    const std::vector<FaceKey> keys = faces_by_vertex_set(m);
    for (size_t i = 1; i < nf; ++i)
      if (keys[i].v == keys[i - 1].v)
        issues.push_back({TopologyIssue::DuplicateFace, keys[i].v[0], keys[i].v[1], keys[i - 1].f, keys[i].f, 2});
  }

  // Non-manifold edges.
  for (size_t e = 0; e < table.num_edges(); ++e) {
    const uint32_t n = table.faces_of(e);
    if (n > 2) {
      const uint32_t h = table.half_edges[table.edge_begin[e]];
      uint32_t a = half_edge_from(m, h), b = half_edge_to(m, h);
      issues.push_back({TopologyIssue::NonManifoldEdge, std::min(a, b), std::max(a, b), h / 3, 0, n});
    }
  }

  // Non-manifold vertices: corners (3t+i) of one vertex are joined across each manifold
  // interior edge; the number of resulting sets at a vertex is the number of fans.
  {
    UnionFind uf(nf * 3);
    for (size_t e = 0; e < table.num_edges(); ++e) {
      if (table.faces_of(e) != 2) continue;
      const uint32_t h1 = table.half_edges[table.edge_begin[e]], h2 = table.half_edges[table.edge_begin[e] + 1];
      const uint32_t t1 = h1 / 3, t2 = h2 / 3;
      for (uint32_t i = 0; i < 3; ++i)
        for (uint32_t j = 0; j < 3; ++j) {
          const uint32_t v = m.triangles[t1][i];
          if (v == m.triangles[t2][j] && (v == half_edge_from(m, h1) || v == half_edge_to(m, h1)))
            uf.unite(3 * t1 + i, 3 * t2 + j);
        }
    }
    std::vector<uint32_t> fans(m.positions.size(), 0);
    for (uint32_t c = 0; c < nf * 3; ++c)
      if (uf.find(c) == c) ++fans[m.triangles[c / 3][c % 3]];
    for (uint32_t v = 0; v < fans.size(); ++v)
      if (fans[v] > 1) issues.push_back({TopologyIssue::NonManifoldVertex, v, v, 0, 0, fans[v]});
  }

  // Orientation: the two half-edges of an interior edge must run in opposite directions.
  for (size_t e = 0; e < table.num_edges(); ++e) {
    if (table.faces_of(e) != 2) continue;
    const uint32_t h1 = table.half_edges[table.edge_begin[e]], h2 = table.half_edges[table.edge_begin[e] + 1];
    if (half_edge_from(m, h1) == half_edge_from(m, h2))
      issues.push_back({TopologyIssue::InconsistentOrientation, half_edge_from(m, h1), half_edge_to(m, h1), h1 / 3,
                        h2 / 3, 2});
  }
}

TopologyStats topology_stats(const Mesh& m, const EdgeTable& table) {
  TopologyStats s;
  const size_t nv = m.positions.size();
  UnionFind uf(nv);
  std::vector<uint8_t> used(nv, 0);
  for (const Tri& t : m.triangles) {
    used[t[0]] = used[t[1]] = used[t[2]] = 1;
    uf.unite(t[0], t[1]);
    uf.unite(t[1], t[2]);
  }
  // Dense component ids over referenced vertices.
  std::vector<uint32_t> comp(nv, UINT32_MAX);
  for (uint32_t v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    const uint32_t r = uf.find(v);
    if (comp[r] == UINT32_MAX) comp[r] = uint32_t(s.components++);
    comp[v] = comp[r];
  }
  std::vector<int64_t> chi(s.components, 0), loops(s.components, 0);
  for (uint32_t v = 0; v < nv; ++v)
    if (used[v]) { ++chi[comp[v]]; ++s.used_vertices; }
  for (const Tri& t : m.triangles) ++chi[comp[t[0]]];
  s.faces = m.triangles.size();
  s.edges = table.num_edges();
  // Boundary: on a manifold oriented mesh each boundary vertex has exactly one outgoing
  // boundary half-edge, so the boundary is a set of disjoint cycles.
  std::vector<uint32_t> next(nv, UINT32_MAX);
  for (size_t e = 0; e < table.num_edges(); ++e) {
    const uint32_t a = half_edge_from(m, table.half_edges[table.edge_begin[e]]);
    --chi[comp[a]];
    if (table.faces_of(e) == 1) next[a] = half_edge_to(m, table.half_edges[table.edge_begin[e]]);
  }
  std::vector<uint8_t> seen(nv, 0);
  for (uint32_t v = 0; v < nv; ++v) {
    if (next[v] == UINT32_MAX || seen[v]) continue;
    for (uint32_t w = v; w != UINT32_MAX && !seen[w]; w = next[w]) seen[w] = 1;
    ++s.boundary_loops;
    ++loops[comp[v]];
  }
  int64_t total_chi = 0, genus = 0;
  for (size_t c = 0; c < s.components; ++c) {
    total_chi += chi[c];
    genus += (2 - chi[c] - loops[c]) / 2;
  }
  s.euler_characteristic = int(total_chi);
  s.genus = int(genus);
  return s;
}

}  // namespace nmsh
