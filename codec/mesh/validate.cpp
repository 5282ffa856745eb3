// Validation and safe repair of input meshes (see validate.h).
//
// Repair order, each step reported with counts:
//  1. drop faces that repeat a vertex index;
//  2. drop unreferenced vertices;
//  3. merge vertices with exactly equal positions, and drop the faces that the merge
//     collapses (a face with two merged corners had zero area: this is the edge collapse
//     of a zero-length edge). A merged group is kept only if the merged mesh has no new
//     topology problem at it; otherwise that group is split again and the mesh re-checked;
//  4. remaining zero-area faces (three distinct collinear points) are fixed by flipping
//     their longest edge, which splits the neighbour at the middle point and leaves the
//     surface unchanged. Dropping them instead would open a hole in a closed mesh, so we
//     flip, and reject the mesh when no valid flip exists.
// Vertex and face numbers in messages are those of the input, not of the repaired mesh.
#include "codec/mesh/validate.h"

#include <algorithm>
#include <new>
#include <numeric>
#include <unordered_map>

#include "codec/mesh/topology.h"

namespace nmsh {
namespace {

bool fail(std::string& error, const std::string& name, const std::string& msg) {
  error = name + ": " + msg;
  return false;
}

bool repeats_vertex(const Tri& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

bool zero_area(const Mesh& m, const Tri& t) {
  // Exact test: only faces whose corners are exactly collinear or coincident.
  const Vec3 n = cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
  return n.x == 0 && n.y == 0 && n.z == 0;
}

// The mesh under repair plus, for messages, the input number of every vertex and face.
struct Work {
  Mesh& m;
  std::vector<uint32_t> vorig, forig;
};

// Keep the faces for which keep(t) holds; returns how many were dropped.
template <typename Keep>
size_t filter_faces(Work& w, Keep keep) {
  size_t out = 0;
  for (size_t f = 0; f < w.m.triangles.size(); ++f) {
    if (!keep(w.m.triangles[f])) continue;
    w.m.triangles[out] = w.m.triangles[f];
    w.forig[out] = w.forig[f];
    ++out;
  }
  const size_t dropped = w.m.triangles.size() - out;
  w.m.triangles.resize(out);
  w.forig.resize(out);
  return dropped;
}

size_t drop_unreferenced(Work& w) {
  const size_t nv = w.m.positions.size();
  std::vector<uint32_t> remap(nv, UINT32_MAX);
  for (const Tri& t : w.m.triangles)
    for (uint32_t v : t) remap[v] = 0;
  uint32_t next = 0;
  for (size_t v = 0; v < nv; ++v) {
    if (remap[v] == UINT32_MAX) continue;
    remap[v] = next;
    w.m.positions[next] = w.m.positions[v];
    w.vorig[next] = w.vorig[v];
    ++next;
  }
  w.m.positions.resize(next);
  w.vorig.resize(next);
  for (Tri& t : w.m.triangles)
    for (uint32_t& v : t) v = remap[v];
  return nv - next;
}

std::string vertex_list(const Work& w, const Tri& t) {
  return std::to_string(w.vorig[t[0]]) + ", " + std::to_string(w.vorig[t[1]]) + ", " + std::to_string(w.vorig[t[2]]);
}

std::string describe(const Work& w, const TopologyIssue& is) {
  const Mesh& m = w.m;
  switch (is.kind) {
    case TopologyIssue::DuplicateFace:
      return "duplicate faces " + std::to_string(w.forig[is.f]) + " and " + std::to_string(w.forig[is.g]) +
             " (same vertices " + vertex_list(w, m.triangles[is.g]) + ")";
    case TopologyIssue::NonManifoldEdge:
      return "non-manifold edge between vertices " + std::to_string(w.vorig[is.a]) + " and " +
             std::to_string(w.vorig[is.b]) + " (" + std::to_string(is.count) + " faces)";
    case TopologyIssue::NonManifoldVertex:
      return "non-manifold vertex " + std::to_string(w.vorig[is.a]) + " (its faces form " + std::to_string(is.count) +
             " separate fans)";
    case TopologyIssue::InconsistentOrientation:
      return "inconsistent orientation: faces " + std::to_string(w.forig[is.f]) + " and " +
             std::to_string(w.forig[is.g]) + " both use the edge from vertex " + std::to_string(w.vorig[is.a]) +
             " to " + std::to_string(w.vorig[is.b]) + " in the same direction (flipped face?)";
  }
  return "topology error";
}

// Step 3: merge exactly equal positions where that keeps the mesh valid.
void merge_duplicates(Work& w, std::vector<std::string>& repairs) {
  Mesh& m = w.m;
  const uint32_t nv = uint32_t(m.positions.size());
  std::vector<uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&](uint32_t a, uint32_t b) {
    const Vec3 &p = m.positions[a], &q = m.positions[b];
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    if (p.z != q.z) return p.z < q.z;
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  // rep[v]: smallest vertex with v's position; group_next links the members of a group.
  std::vector<uint32_t> rep(nv);
  std::iota(rep.begin(), rep.end(), 0u);
  std::vector<uint32_t> groups;  // representatives of groups with more than one member
  for (uint32_t i = 1; i < nv; ++i) {
    if (m.positions[order[i]] == m.positions[order[i - 1]]) {
      rep[order[i]] = rep[order[i - 1]];
      if (groups.empty() || groups.back() != rep[order[i]]) groups.push_back(rep[order[i]]);
    }
  }
  if (groups.empty()) return;
  std::vector<uint8_t> merged(nv, 0);  // per representative: group currently merged
  for (uint32_t g : groups) merged[g] = 1;
  auto effective = [&](uint32_t v) { return merged[rep[v]] ? rep[v] : v; };

  const std::vector<Tri> original = m.triangles;
  const std::vector<uint32_t> original_forig = w.forig;
  Mesh trial;
  trial.positions = m.positions;
  EdgeTable table;
  std::vector<TopologyIssue> issues;
  // Splitting a group only restores input structure, so this converges quickly; the cap
  // guards against pathological inputs (then nothing is merged).
  bool stable = false;
  for (int iter = 0; iter < 8 && !stable; ++iter) {
    trial.triangles.clear();
    for (const Tri& t : original) {
      Tri u{effective(t[0]), effective(t[1]), effective(t[2])};
      if (!repeats_vertex(u)) trial.triangles.push_back(u);
    }
    build_edge_table(trial, table);
    find_topology_issues(trial, table, issues);
    stable = true;
    auto split = [&](uint32_t v) {
      if (rep[v] == v && merged[v]) { merged[v] = 0; stable = false; }
    };
    for (const TopologyIssue& is : issues) {
      split(is.a);
      split(is.b);
      if (is.kind == TopologyIssue::DuplicateFace)
        for (uint32_t f : {is.f, is.g})
          for (uint32_t v : trial.triangles[f]) split(v);
    }
  }
  if (!stable) std::fill(merged.begin(), merged.end(), 0);

  size_t merged_vertices = 0, merged_positions = 0, kept_apart = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    if (rep[v] == v) continue;
    if (merged[rep[v]]) ++merged_vertices; else ++kept_apart;
  }
  for (uint32_t g : groups) merged_positions += merged[g];
  if (merged_vertices == 0 && kept_apart == 0) return;
  // Apply: remap faces, drop the collapsed ones.
  m.triangles = original;
  w.forig = original_forig;
  for (Tri& t : m.triangles)
    for (uint32_t& v : t) v = effective(v);
  const size_t collapsed = filter_faces(w, [](const Tri& t) { return !repeats_vertex(t); });
  if (merged_vertices)
    repairs.push_back("merged " + std::to_string(merged_vertices) + " duplicate vertices (exactly equal positions, at " +
                      std::to_string(merged_positions) + " places)" +
                      (collapsed ? ", collapsing " + std::to_string(collapsed) + " zero-area faces" : ""));
  if (kept_apart)
    repairs.push_back("kept " + std::to_string(kept_apart) +
                      " duplicate vertices apart (merging them would break manifoldness)");
}

// Step 4: flip the longest edge of each remaining zero-area face. Returns false with the
// first face that cannot be fixed.
bool flip_zero_area(Work& w, const std::string& name, std::vector<std::string>& repairs, std::string& error) {
  Mesh& m = w.m;
  std::vector<uint32_t> bad;
  for (uint32_t f = 0; f < m.triangles.size(); ++f)
    if (zero_area(m, m.triangles[f])) bad.push_back(f);
  if (bad.empty()) return true;
  // Undirected edge -> faces (up to 3 kept; 3 means "non-manifold, do not touch").
  struct Faces { uint32_t n = 0; uint32_t f[3]; };
  std::unordered_map<uint64_t, Faces> edges;
  edges.reserve(m.triangles.size() * 2);
  auto key = [](uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); };
  auto add = [&](uint32_t f) {
    const Tri& t = m.triangles[f];
    for (int i = 0; i < 3; ++i) {
      Faces& e = edges[key(t[i], t[(i + 1) % 3])];
      if (e.n < 3) e.f[e.n] = f;
      ++e.n;
    }
  };
  auto remove = [&](uint32_t f) {
    const Tri& t = m.triangles[f];
    for (int i = 0; i < 3; ++i) {
      auto it = edges.find(key(t[i], t[(i + 1) % 3]));
      Faces& e = it->second;
      const uint32_t k = std::min<uint32_t>(e.n, 3);
      for (uint32_t j = 0; j < k; ++j)
        if (e.f[j] == f) { e.f[j] = e.f[k - 1]; break; }
      if (--e.n == 0) edges.erase(it);
    }
  };
  for (uint32_t f = 0; f < m.triangles.size(); ++f) add(f);

  size_t flips = 0;
  for (int pass = 0; pass < 4 && !bad.empty(); ++pass) {
    std::vector<uint32_t> left;
    for (uint32_t f : bad) {
      const Tri t = m.triangles[f];
      if (!zero_area(m, t)) continue;  // fixed by an earlier flip
      // Longest edge (a, b); c is the corner opposite it, the middle of the three points.
      int k = 0;
      double best = -1;
      for (int i = 0; i < 3; ++i) {
        const double l = norm2(m.positions[t[(i + 1) % 3]] - m.positions[t[i]]);
        if (l > best) { best = l; k = i; }
      }
      const uint32_t a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      auto it = edges.find(key(a, b));
      if (it == edges.end() || it->second.n != 2) { left.push_back(f); continue; }
      const uint32_t g = it->second.f[0] == f ? it->second.f[1] : it->second.f[0];
      const Tri u = m.triangles[g];
      int j = 0;
      while (j < 3 && !(u[j] == b && u[(j + 1) % 3] == a)) ++j;
      if (j == 3) { left.push_back(f); continue; }  // neighbour not consistently oriented
      const uint32_t d = u[(j + 2) % 3];
      const Tri n1{a, d, c}, n2{d, b, c};
      if (d == c || edges.count(key(c, d)) || zero_area(m, n1) || zero_area(m, n2)) { left.push_back(f); continue; }
      remove(f);
      remove(g);
      m.triangles[f] = n1;
      m.triangles[g] = n2;
      add(f);
      add(g);
      ++flips;
    }
    if (left.size() == bad.size()) { bad = left; break; }
    bad = left;
  }
  if (flips) repairs.push_back("flipped " + std::to_string(flips) + " edges to remove zero-area faces");
  if (!bad.empty())
    return fail(error, name, "degenerate face " + std::to_string(w.forig[bad[0]]) + " (zero area, vertices " +
                                 vertex_list(w, m.triangles[bad[0]]) + ") cannot be repaired" +
                                 (bad.size() > 1 ? " (" + std::to_string(bad.size()) + " such faces)" : ""));
  return true;
}

}  // namespace

size_t connected_components(const Mesh& mesh, std::vector<uint32_t>& vertex_component) {
  const size_t nv = mesh.positions.size();
  std::vector<uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) { parent[x] = parent[parent[x]]; x = parent[x]; }
    return x;
  };
  for (const Tri& t : mesh.triangles)
    for (int i = 0; i < 3; ++i) {
      if (t[i] >= nv || t[(i + 1) % 3] >= nv) continue;
      const uint32_t a = find(t[i]), b = find(t[(i + 1) % 3]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  // Ids in order of each component's smallest vertex; an unreferenced vertex is its own
  // component.
  vertex_component.assign(nv, UINT32_MAX);
  size_t count = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    const uint32_t r = find(v);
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

  Work w{mesh, {}, {}};
  w.vorig.resize(mesh.positions.size());
  std::iota(w.vorig.begin(), w.vorig.end(), 0u);
  w.forig.resize(mesh.triangles.size());
  std::iota(w.forig.begin(), w.forig.end(), 0u);

  if (opt.repair) {
    if (size_t n = filter_faces(w, [](const Tri& t) { return !repeats_vertex(t); }))
      report.repairs.push_back("removed " + std::to_string(n) + " faces with repeated vertex indices");
    if (mesh.triangles.empty()) return fail(error, name, "empty mesh (every face repeats a vertex index)");
    if (size_t n = drop_unreferenced(w))
      report.repairs.push_back("removed " + std::to_string(n) + " unreferenced vertices");
    merge_duplicates(w, report.repairs);
    if (mesh.triangles.empty()) return fail(error, name, "empty mesh (every face collapsed)");
    if (!flip_zero_area(w, name, report.repairs, error)) return false;
    const size_t merged = drop_unreferenced(w);  // the merged-away duplicates, counted above
    (void)merged;
  } else {
    for (size_t f = 0; f < mesh.triangles.size(); ++f) {
      const Tri& t = mesh.triangles[f];
      if (repeats_vertex(t))
        return fail(error, name, "degenerate face " + std::to_string(f) + " (repeated vertex index: " +
                                     vertex_list(w, t) + ")");
      if (zero_area(mesh, t))
        return fail(error, name, "degenerate face " + std::to_string(f) + " (zero area, vertices " +
                                     vertex_list(w, t) + ")");
    }
  }

  EdgeTable table;
  build_edge_table(mesh, table);
  std::vector<TopologyIssue> issues;
  find_topology_issues(mesh, table, issues);
  if (!issues.empty()) {
    // Issues come grouped by kind in the documented order; report the first and a count.
    const TopologyIssue& first = issues[0];
    size_t same = 0;
    for (const TopologyIssue& is : issues) same += is.kind == first.kind;
    return fail(error, name, describe(w, first) + (same > 1 ? " (and " + std::to_string(same - 1) + " more)" : ""));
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
