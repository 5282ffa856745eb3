// Validation of input meshes (see validate.h); the repairs themselves are in repair.cpp.
// Without repair, every problem is an error naming the input's vertex and face numbers.
#include "codec/mesh/validate.h"

#include <algorithm>
#include <cmath>
#include <new>

#include "codec/mesh/topology.h"

namespace nmsh {
namespace {

bool fail(std::string& error, const std::string& name, const std::string& msg) {
  error = name + ": " + msg;
  return false;
}

std::string vertex_list(const Tri& t) {
  return std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " + std::to_string(t[2]);
}

std::string describe(const Mesh& m, const TopologyIssue& is) {
  switch (is.kind) {
    case TopologyIssue::DuplicateFace:
      return "duplicate faces " + std::to_string(is.f) + " and " + std::to_string(is.g) + " (same vertices " +
             vertex_list(m.triangles[is.g]) + ")";
    case TopologyIssue::NonManifoldEdge:
      return "non-manifold edge between vertices " + std::to_string(is.a) + " and " + std::to_string(is.b) + " (" +
             std::to_string(is.count) + " faces)";
    case TopologyIssue::NonManifoldVertex:
      return "non-manifold vertex " + std::to_string(is.a) + " (its faces form " + std::to_string(is.count) +
             " separate fans)";
    case TopologyIssue::InconsistentOrientation:
      return "inconsistent orientation: faces " + std::to_string(is.f) + " and " + std::to_string(is.g) +
             " both use the edge from vertex " + std::to_string(is.a) + " to " + std::to_string(is.b) +
             " in the same direction (flipped face?)";
  }
  return "topology error";
}

}  // namespace

size_t connected_components(const Mesh& mesh, std::vector<uint32_t>& vertex_component) {
  const size_t nv = mesh.positions.size();
  UnionFind uf(nv);
  for (const Tri& t : mesh.triangles)
    for (int i = 0; i < 3; ++i)
      if (t[i] < nv && t[(i + 1) % 3] < nv) uf.unite(t[i], t[(i + 1) % 3]);
  // Ids in order of each component's smallest vertex; an unreferenced vertex is its own
  // component.
  vertex_component.assign(nv, UINT32_MAX);
  size_t count = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    const uint32_t r = uf.find(v);
    if (vertex_component[r] == UINT32_MAX) vertex_component[r] = uint32_t(count++);
    vertex_component[v] = vertex_component[r];
  }
  return count;
}

namespace {

bool validate_impl(const std::string& name, Mesh& mesh, const ValidationOptions& opt, ValidationReport& report,
                   std::string& error) {
  if (mesh.positions.empty() || mesh.triangles.empty())
    return fail(error, name, "empty mesh (" + std::to_string(mesh.positions.size()) + " vertices, " +
                                 std::to_string(mesh.triangles.size()) + " triangles)");
  if (mesh.positions.size() >= UINT32_MAX || mesh.triangles.size() >= UINT32_MAX / 3)
    return fail(error, name, "mesh too large");
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    if (!is_finite(mesh.positions[v]))
      return fail(error, name, "vertex " + std::to_string(v) + " has a non-finite coordinate (" +
                                   (std::isnan(mesh.positions[v].x + mesh.positions[v].y + mesh.positions[v].z) ? "NaN"
                                                                                                              : "Inf") +
                                   ")");
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    for (uint32_t v : mesh.triangles[f])
      if (v >= mesh.positions.size())
        return fail(error, name, "face " + std::to_string(f) + " references vertex " + std::to_string(v) +
                                     " out of range (" + std::to_string(mesh.positions.size()) + " vertices)");

  // A mesh that needs no repair (the usual case) is checked once, at the cost of the strict
  // check: the repair runs only when a cheap scan or the topology check finds something.
  bool repaired = false;
  auto repair = [&]() {
    std::string why;
    if (!repair_mesh(mesh, report.counts, why)) return fail(error, name, why);
    report.repairs = repair_lines(report.counts);
    repaired = true;
    return true;
  };
  if (opt.repair) {
    if (needs_vertex_or_face_repair(mesh) && !repair()) return false;
  } else {
    for (size_t f = 0; f < mesh.triangles.size(); ++f) {
      const Tri& t = mesh.triangles[f];
      if (repeats_vertex(t))
        return fail(error, name, "degenerate face " + std::to_string(f) + " (repeated vertex index: " +
                                     vertex_list(t) + ")");
      if (zero_area(mesh, t))
        return fail(error, name, "degenerate face " + std::to_string(f) + " (zero area, vertices " + vertex_list(t) +
                                     ")");
    }
  }

  EdgeTable table;
  build_edge_table(mesh, table);
  std::vector<TopologyIssue> issues;
  find_topology_issues(mesh, table, issues);
  if (!issues.empty() && opt.repair && !repaired) {
    if (!repair()) return false;
    build_edge_table(mesh, table);
    find_topology_issues(mesh, table, issues);
  }
  if (!issues.empty()) {
    // Issues come grouped by kind in the documented order; report the first and a count.
    const TopologyIssue& first = issues[0];
    size_t same = 0;
    for (const TopologyIssue& is : issues) same += is.kind == first.kind;
    // With repair this cannot happen (repair_mesh guarantees a manifold, oriented result);
    // should it, refuse rather than pass a broken mesh on.
    return fail(error, name, (opt.repair ? "repair left a topology problem (internal error): " : "") +
                                 describe(mesh, first) + (same > 1 ? " (and " + std::to_string(same - 1) + " more)" : ""));
  }
  const TopologyStats s = topology_stats(mesh, table);
  report.components = s.components;
  report.boundary_loops = s.boundary_loops;
  report.euler_characteristic = s.euler_characteristic;
  report.genus = s.genus;
  return true;
}

}  // namespace

bool validate_mesh(const std::string& name, Mesh& mesh, const ValidationOptions& opt, ValidationReport& report,
                   std::string& error) {
  report = ValidationReport{};
  try {
    return validate_impl(name, mesh, opt, report, error);
  } catch (const std::bad_alloc&) {
    return fail(error, name, "out of memory during validation");
  }
}

}  // namespace nmsh
