#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/refine.h"

#include <algorithm>

#include "format/edge_map.h"

namespace nmsh {

bool build_base_topology(const std::vector<Tri>& triangles, uint32_t vertex_count, LevelTopology* out,
                         std::string* error) {
  const size_t F = triangles.size();
  for (size_t t = 0; t < F; ++t) {
    const Tri& f = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (f[k] >= vertex_count) {
        *error = "base triangle " + std::to_string(t) + " has vertex index " + std::to_string(f[k]) +
                 " out of range (" + std::to_string(vertex_count) + " vertices)";
        return false;
      }
    }
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) {
      *error = "base triangle " + std::to_string(t) + " repeats a vertex";
      return false;
    }
  }
  // Group the 3F directed face-edges by undirected key (one EdgeMap lookup each; a sort
  // was the largest part of decoding a big base): group_of[face_edge] = the first
  // face-edge with its key.
  std::vector<uint32_t> group_of(3 * F);
  std::vector<uint8_t> uses(3 * F, 0);
  {
    coding::EdgeMap first_use;
    first_use.reserve(3 * F);
    for (uint32_t fe = 0; fe < 3 * F; ++fe) {
      const uint32_t a = triangles[fe / 3][fe % 3], b = triangles[fe / 3][(fe % 3 + 1) % 3];
      const uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      uint32_t g = first_use.find(key);
      if (g == coding::EdgeMap::kAbsent) first_use.insert(key, g = fe);
      group_of[fe] = g;
      auto edge = [&] { return "base edge (" + std::to_string(std::min(a, b)) + ", " + std::to_string(std::max(a, b)) + ")"; };
      if (++uses[g] > 2) {
        *error = edge() + " is shared by more than two triangles";
        return false;
      }
      if (uses[g] == 2 && triangles[g / 3][g % 3] == a) {
        *error = edge() + " is used twice in the same direction";
        return false;
      }
    }
  }
  LevelTopology& L = *out;
  L.vertex_count = vertex_count;
  L.triangles = triangles;
  L.edge_vertices.clear();
  L.edge_faces.clear();
  L.face_edges.assign(F, {0, 0, 0});
  std::vector<uint32_t> edge_of_group(3 * F, kNoFace);
  for (uint32_t fe = 0; fe < 3 * F; ++fe) {
    const uint32_t t = fe / 3, k = fe % 3;
    uint32_t& e = edge_of_group[group_of[fe]];
    if (e == kNoFace) {
      e = static_cast<uint32_t>(L.edge_vertices.size());
      L.edge_vertices.push_back({triangles[t][k], triangles[t][(k + 1) % 3]});
      L.edge_faces.push_back({t, kNoFace});
    } else {
      L.edge_faces[e][1] = t;
    }
    L.face_edges[t][k] = e;
  }
  return true;
}

void refine_topology(const LevelTopology& c, LevelTopology* out) {
  const uint32_t E = c.edge_count();
  const size_t F = c.triangles.size();
  LevelTopology& f = *out;
  f.vertex_count = c.vertex_count + E;
  resize_for_overwrite(f.triangles, size_t(4) * F);
  resize_for_overwrite(f.face_edges, size_t(4) * F);
  resize_for_overwrite(f.edge_vertices, size_t(2) * E + size_t(3) * F);
  resize_for_overwrite(f.edge_faces, size_t(2) * E + size_t(3) * F);
  refine_topology(view_of(c), f.triangles.data(), f.face_edges.data(), f.edge_vertices.data(), f.edge_faces.data());
}

void refine_topology(const TopologyView& c, Tri* fine_triangles, std::array<uint32_t, 3>* fine_face_edges,
                     std::array<uint32_t, 2>* fine_edge_vertices, std::array<uint32_t, 2>* fine_edge_faces,
                     const uint8_t* coarse_local, uint32_t* fine_across, uint8_t* fine_local) {
  refine_topology_range(c, fine_triangles, fine_face_edges, fine_edge_vertices, fine_edge_faces, coarse_local,
                        fine_across, fine_local, 0, c.triangle_count + c.edge_count);
}

void refine_topology_range(const TopologyView& c, Tri* fine_triangles, std::array<uint32_t, 3>* fine_face_edges,
                           std::array<uint32_t, 2>* fine_edge_vertices, std::array<uint32_t, 2>* fine_edge_faces,
                           const uint8_t* coarse_local, uint32_t* fine_across, uint8_t* fine_local, size_t begin,
                           size_t end) {
  const uint32_t V = c.vertex_count, E = c.edge_count;
  const size_t F = c.triangle_count;
  // Work item i < F is coarse triangle i, F + e coarse edge e.
  const uint32_t tb = uint32_t(std::min(begin, F)), te = uint32_t(std::min(end, F));
  const uint32_t eb = uint32_t(std::max(begin, F) - F), ee = uint32_t(std::max(end, F) - F);
  struct {
    Tri* triangles;
    std::array<uint32_t, 3>* face_edges;
    std::array<uint32_t, 2>* edge_vertices;
    std::array<uint32_t, 2>* edge_faces;
  } f{fine_triangles, fine_face_edges, fine_edge_vertices, fine_edge_faces};

  // Half of coarse edge e that touches vertex x.
  auto half = [&](uint32_t e, uint32_t x) { return 2 * e + uint32_t(c.edge_vertices[e][0] != x); };

  for (uint32_t t = tb; t < te; ++t) {
    const Tri& tri = c.triangles[t];
    const uint32_t a = tri[0], b = tri[1], cc = tri[2];
    const uint32_t e0 = c.face_edges[t][0], e1 = c.face_edges[t][1], e2 = c.face_edges[t][2];
    const uint32_t m0 = V + e0, m1 = V + e1, m2 = V + e2;
    const uint32_t i0 = 2 * E + 3 * t, i1 = i0 + 1, i2 = i0 + 2;
    f.edge_vertices[i0] = {m0, m2};
    f.edge_vertices[i1] = {m1, m0};
    f.edge_vertices[i2] = {m2, m1};

    const uint32_t t0 = 4 * t, t1 = t0 + 1, t2 = t0 + 2, t3 = t0 + 3;
    f.triangles[t0] = {a, m0, m2};
    f.triangles[t1] = {m0, b, m1};
    f.triangles[t2] = {m2, m1, cc};
    f.triangles[t3] = {m0, m1, m2};
    f.face_edges[t0] = {half(e0, a), i0, half(e2, a)};
    f.face_edges[t1] = {half(e0, b), half(e1, b), i1};
    f.face_edges[t2] = {i2, half(e1, cc), half(e2, cc)};
    f.face_edges[t3] = {i1, i2, i0};
    // Interior edges: the corner child first, then the centre child (spec order).
    f.edge_faces[i0] = {t0, t3};
    f.edge_faces[i1] = {t1, t3};
    f.edge_faces[i2] = {t2, t3};
    if (coarse_local) {
      // Across the half of edge k at its first corner (k) and at its second (k + 1): in
      // the other triangle t' of the edge (which runs it the other way, from its corner
      // k' to k' + 1) the odd vertex of t''s other edge at that corner, k' + 1 or k' + 2.
      uint32_t at_first[3], at_second[3];
      for (int k = 0; k < 3; ++k) {
        const uint32_t e = c.face_edges[t][k];
        const uint32_t g0 = c.edge_faces[e][0], g1 = c.edge_faces[e][1];
        const uint32_t other = g0 == t ? g1 : g0;
        if (other == kNoFace) {
          at_first[k] = at_second[k] = kNoFace;
          continue;
        }
        const uint32_t kk = g0 == t ? uint32_t(coarse_local[e] >> 2) : uint32_t(coarse_local[e] & 3);
        const auto& ofe = c.face_edges[other];
        at_first[k] = V + ofe[kk == 2 ? 0 : kk + 1];
        at_second[k] = V + ofe[kk == 0 ? 2 : kk - 1];
      }
      // Child j holds the half of edge j at local edge j and that of edge j - 1 at j - 1
      // (both at corner j); the interior edges face the centre child and vice versa.
      uint32_t* A = fine_across + 12 * size_t(t);
      A[0] = at_first[0], A[1] = m1, A[2] = at_second[2];          // (a, m0, m2)
      A[3] = at_second[0], A[4] = at_first[1], A[5] = m2;         // (m0, b, m1)
      A[6] = m0, A[7] = at_second[1], A[8] = at_first[2];         // (m2, m1, c)
      A[9] = b, A[10] = cc, A[11] = a;                            // (m0, m1, m2)
      fine_local[i0] = 1 | 2 << 2;  // i0: local 1 of t0, 2 of t3
      fine_local[i1] = 2 | 0 << 2;  // i1: local 2 of t1, 0 of t3
      fine_local[i2] = 0 | 1 << 2;  // i2: local 0 of t2, 1 of t3
    }
  }
  // A half of edge e has e's local indices in the corresponding children.
  if (coarse_local)
    for (uint32_t e = eb; e < ee; ++e) fine_local[2 * e] = fine_local[2 * e + 1] = coarse_local[e];
  // Halves of coarse edge e: their vertices, and their faces, in the order fixed by the
  // spec: the corner children of the coarse edge's faces in the coarse edge's face order
  // (corner k of coarse triangle t is in its child 4t + k).
  // Corner of x in tri (x is one of them), without branches.
  auto corner = [](const Tri& tri, uint32_t x) { return uint32_t(tri[1] == x) | uint32_t(tri[2] == x) << 1; };
  for (uint32_t e = eb; e < ee; ++e) {
    const uint32_t a = c.edge_vertices[e][0], b = c.edge_vertices[e][1];
    f.edge_vertices[2 * e] = {a, V + e};
    f.edge_vertices[2 * e + 1] = {V + e, b};
    const uint32_t t0 = c.edge_faces[e][0], t1 = c.edge_faces[e][1];
    const Tri& tri0 = c.triangles[t0];
    auto& h0 = f.edge_faces[2 * e];
    auto& h1 = f.edge_faces[2 * e + 1];
    h0[0] = 4 * t0 + corner(tri0, a);
    h1[0] = 4 * t0 + corner(tri0, b);
    if (t1 == kNoFace) {
      h0[1] = h1[1] = kNoFace;
    } else {
      const Tri& tri1 = c.triangles[t1];
      h0[1] = 4 * t1 + corner(tri1, a);
      h1[1] = 4 * t1 + corner(tri1, b);
    }
  }
}

LevelCounts level_counts(uint64_t v, uint64_t e, uint64_t t, int levels) {
  const uint64_t kMax = UINT64_MAX / 8;
  for (int l = 0; l < levels; ++l) {
    if (v > kMax || e > kMax || t > kMax) return {UINT64_MAX, UINT64_MAX, UINT64_MAX};
    const uint64_t nv = v + e, ne = 2 * e + 3 * t, nt = 4 * t;
    v = nv;
    e = ne;
    t = nt;
  }
  return {v, e, t};
}

}  // namespace nmsh
