// OpenMesh against the encoder's flat arrays, on the work the encoder side does with
// connectivity: build it from an indexed triangle list, then a one-ring pass (valence
// and neighbour centroid of every vertex, as in smoothing) and an edge pass (every
// interior edge's two opposite vertices, as in butterfly prediction and piercing).
// Issue 13 asks for this measurement before OpenMesh is used or dropped.
//
// Not built by CMake (OpenMesh is not a dependency of the project); by hand:
//   g++ -O2 -std=c++20 -I. bench/openmesh_vs_flat.cpp build/libnmsh_mesh.a build/libnmsh_common.a \
//       -lOpenMeshCore -o /tmp/openmesh_vs_flat && /tmp/openmesh_vs_flat MESH [MESH ...]
#include <malloc.h>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "codec/mesh/topology.h"
#include "common/mesh_io.h"

namespace {

using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
size_t heap_bytes() {  // small blocks + mmapped large blocks
  const struct mallinfo2 mi = mallinfo2();
  return mi.uordblks + mi.hblkhd;
}

struct Result {
  double build = 0, ring = 0, edges = 0;
  size_t bytes = 0;
  double checksum = 0;
};

// Flat: the edge table of codec/mesh/topology.h plus a CSR vertex -> neighbours array.
Result flat(const nmsh::Mesh& m) {
  Result r;
  const size_t h0 = heap_bytes();
  auto t0 = Clock::now();
  nmsh::EdgeTable table;
  nmsh::build_edge_table(m, table);
  const size_t V = m.positions.size();
  std::vector<uint32_t> begin(V + 1, 0), nbr(2 * table.num_edges());
  for (size_t e = 0; e < table.num_edges(); ++e) {
    const uint32_t h = table.half_edges[table.edge_begin[e]];
    ++begin[nmsh::half_edge_from(m, h) + 1];
    ++begin[nmsh::half_edge_to(m, h) + 1];
  }
  for (size_t v = 0; v < V; ++v) begin[v + 1] += begin[v];
  std::vector<uint32_t> fill(begin.begin(), begin.end() - 1);
  for (size_t e = 0; e < table.num_edges(); ++e) {
    const uint32_t h = table.half_edges[table.edge_begin[e]];
    const uint32_t a = nmsh::half_edge_from(m, h), b = nmsh::half_edge_to(m, h);
    nbr[fill[a]++] = b;
    nbr[fill[b]++] = a;
  }
  fill = {};
  r.build = since(t0);
  r.bytes = heap_bytes() - h0;
  t0 = Clock::now();
  for (size_t v = 0; v < V; ++v) {
    nmsh::Vec3 c{};
    for (uint32_t k = begin[v]; k < begin[v + 1]; ++k) c += m.positions[nbr[k]];
    const double n = begin[v + 1] - begin[v];
    if (n > 0) r.checksum += c.x / n + n;
  }
  r.ring = since(t0);
  t0 = Clock::now();
  for (size_t e = 0; e < table.num_edges(); ++e) {
    if (table.faces_of(e) != 2) continue;
    const uint32_t h0e = table.half_edges[table.edge_begin[e]], h1e = table.half_edges[table.edge_begin[e] + 1];
    const uint32_t o0 = m.triangles[h0e / 3][(h0e % 3 + 2) % 3], o1 = m.triangles[h1e / 3][(h1e % 3 + 2) % 3];
    r.checksum += m.positions[o0].y + m.positions[o1].y;
  }
  r.edges = since(t0);
  return r;
}

Result openmesh(const nmsh::Mesh& m) {
  Result r;
  const size_t h0 = heap_bytes();
  auto t0 = Clock::now();
  OMesh om;
  om.reserve(m.positions.size(), 3 * m.positions.size(), m.triangles.size());
  std::vector<OMesh::VertexHandle> vh;
  vh.reserve(m.positions.size());
  for (const nmsh::Vec3& p : m.positions) vh.push_back(om.add_vertex(OMesh::Point(p.x, p.y, p.z)));
  for (const nmsh::Tri& t : m.triangles) om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
  r.build = since(t0);
  r.bytes = heap_bytes() - h0;
  t0 = Clock::now();
  for (OMesh::VertexHandle v : om.vertices()) {
    OMesh::Point c(0, 0, 0);
    double n = 0;
    for (OMesh::VertexHandle w : om.vv_range(v)) {
      c += om.point(w);
      ++n;
    }
    if (n > 0) r.checksum += c[0] / n + n;
  }
  r.ring = since(t0);
  t0 = Clock::now();
  for (OMesh::EdgeHandle e : om.edges()) {
    if (om.is_boundary(e)) continue;
    const auto h0e = om.halfedge_handle(e, 0), h1e = om.halfedge_handle(e, 1);
    const auto o0 = om.to_vertex_handle(om.next_halfedge_handle(h0e));
    const auto o1 = om.to_vertex_handle(om.next_halfedge_handle(h1e));
    r.checksum += om.point(o0)[1] + om.point(o1)[1];
  }
  r.edges = since(t0);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("| mesh | V | structure | build s | one-ring s | edge pass s | bytes/vertex |\n|---|---|---|---|---|---|---|\n");
  for (int i = 1; i < argc; ++i) {
    nmsh::Mesh m;
    std::string err;
    if (!nmsh::read_mesh(argv[i], m, err)) {
      std::fprintf(stderr, "openmesh_vs_flat: error: %s\n", err.c_str());
      return 1;
    }
    const Result a = flat(m), b = openmesh(m);
    const double V = m.positions.size();
    std::printf("| %s | %zu | flat arrays | %.3f | %.3f | %.3f | %.0f |\n", argv[i], m.positions.size(), a.build, a.ring,
                a.edges, a.bytes / V);
    std::printf("| %s | %zu | OpenMesh TriMesh | %.3f | %.3f | %.3f | %.0f |\n", argv[i], m.positions.size(), b.build,
                b.ring, b.edges, b.bytes / V);
    if (std::abs(a.checksum - b.checksum) > 1e-6 * std::abs(a.checksum))
      std::fprintf(stderr, "openmesh_vs_flat: checksums differ (%.9g vs %.9g)\n", a.checksum, b.checksum);
  }
  return 0;
}
