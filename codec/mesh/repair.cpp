// Repair of input meshes into manifold, consistently oriented triangle meshes (see repair.h).
//
// Why this order:
//  - the weld (2) comes before everything that looks at topology: it is what creates the
//    topology of an STL soup or an OBJ with split seams, and it can create bowties and
//    shared edges, which 4 then cuts apart again (so the net effect is "weld within each
//    fan", and is reported as such);
//  - duplicates (3) go before the edge cut, or two copies of one face would be paired with
//    each other as a zero-thickness sheet;
//  - orientation (5) comes after the cut: only a manifold mesh has a well-defined
//    orientation per component, and the cut sheets may belong to different components;
//  - zero-area faces (6) come last: an edge flip needs a manifold, consistently oriented
//    neighbour, and dropping a face can only create a bowtie, which is split again there.
//
// The two tools every step uses: a half-edge "twin" table saying which faces are glued
// across which edge, and split_fans(), which gives every fan of glued corners at a vertex
// its own vertex. Cutting an edge is un-gluing it and splitting its end vertices.
#include "codec/mesh/repair.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "codec/mesh/topology.h"

namespace nmsh {
namespace {

constexpr uint32_t kNone = UINT32_MAX;
constexpr double kTwoPi = 6.283185307179586476925286766559;

inline uint64_t undirected_key(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
}

// The mesh under repair. src[f][k] is the input vertex corner k of face f came from: the
// net effect on vertices and edges is counted against the input at the end.
struct Work {
  Mesh& m;
  std::vector<Tri> src;
};

// Keeps the faces f for which keep(f) holds; returns how many were dropped.
template <typename Keep>
size_t filter_faces(Work& w, Keep keep) {
  size_t out = 0;
  for (size_t f = 0; f < w.m.triangles.size(); ++f) {
    if (!keep(f)) continue;
    w.m.triangles[out] = w.m.triangles[f];
    w.src[out] = w.src[f];
    ++out;
  }
  const size_t dropped = w.m.triangles.size() - out;
  w.m.triangles.resize(out);
  w.src.resize(out);
  return dropped;
}

void flip_face(Work& w, uint32_t f) {
  std::swap(w.m.triangles[f][1], w.m.triangles[f][2]);
  std::swap(w.src[f][1], w.src[f][2]);
}

// ---- 2. weld -------------------------------------------------------------------------

bool position_less(const Vec3& p, const Vec3& q) {
  if (p.x != q.x) return p.x < q.x;
  if (p.y != q.y) return p.y < q.y;
  return p.z < q.z;
}

// Vertices whose position another vertex already has.
size_t coincident_count(std::vector<Vec3> pos) {
  std::sort(pos.begin(), pos.end(), position_less);
  return pos.size() - size_t(std::unique(pos.begin(), pos.end()) - pos.begin());
}

// Welds exactly equal positions where that closes a seam or collapses an edge, and drops
// the faces this collapses. Two kinds of welds:
//  - the ends of a zero-length edge (the faces on it have zero area: the collapse removes
//    them and leaves the surface unchanged);
//  - boundary vertices (on an edge of one face) at one position: a seam has boundary on
//    both sides. Welding an interior vertex to a coincident one could only pinch (two cones
//    touching at their tips) or glue coincident sheets (a closed shell and its reversed
//    copy, two boxes sharing a wall), so those stay apart.
// What a weld makes non-manifold (bowties, three sheets on an edge) is cut apart again in
// step 4. Returns the collapsed faces; `welded` says whether any vertex was welded.
size_t weld(Work& w, bool& welded) {
  Mesh& m = w.m;
  welded = false;
  if (coincident_count(m.positions) == 0) return 0;  // the common case: nothing to look at
  const uint32_t nv = uint32_t(m.positions.size());
  UnionFind uf(nv);
  std::vector<uint8_t> boundary(nv, 0);
  bool any = false;
  {
    EdgeTable table;
    build_edge_table(m, table);
    for (size_t e = 0; e < table.num_edges(); ++e) {
      const uint32_t h = table.half_edges[table.edge_begin[e]];
      const uint32_t a = half_edge_from(m, h), b = half_edge_to(m, h);
      if (table.faces_of(e) == 1) boundary[a] = boundary[b] = 1;
      if (m.positions[a] == m.positions[b]) { uf.unite(a, b); any = true; }
    }
  }
  std::vector<uint32_t> order;
  for (uint32_t v = 0; v < nv; ++v)
    if (boundary[v]) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return m.positions[a] == m.positions[b] ? a < b : position_less(m.positions[a], m.positions[b]);
  });
  for (size_t i = 1; i < order.size(); ++i)
    if (m.positions[order[i]] == m.positions[order[i - 1]]) { uf.unite(order[i], order[i - 1]); any = true; }
  if (!any) return 0;
  welded = true;
  for (Tri& t : m.triangles)
    for (uint32_t& v : t) v = uf.find(v);
  return filter_faces(w, [&](size_t f) { return !repeats_vertex(m.triangles[f]); });
}

// ---- 3. duplicate faces ----------------------------------------------------------------

// Drops every face whose vertex set repeats an earlier face's. A reversed copy makes a
// two-sided sheet of zero thickness: its two sides are the same surface, so one face keeps
// the geometry (dropping both would delete surface the input shows, e.g. a double-sided
// leaf). Which side it faces is then decided by the orientation step.
void drop_duplicate_faces(Work& w, RepairCounts& c) {
  Mesh& m = w.m;
  const uint32_t nf = uint32_t(m.triangles.size());
  const std::vector<FaceKey> keys = faces_by_vertex_set(m);
  std::vector<uint8_t> drop(nf, 0);
  auto same_cycle = [](const Tri& a, const Tri& b) {
    for (int r = 0; r < 3; ++r)
      if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) return true;
    return false;
  };
  size_t keeper = 0;
  for (size_t i = 1; i < nf; ++i) {
    if (keys[i].v != keys[keeper].v) { keeper = i; continue; }
    drop[keys[i].f] = 1;
    ++c.duplicate_faces;
    if (!same_cycle(m.triangles[keys[i].f], m.triangles[keys[keeper].f])) ++c.reversed_duplicate_faces;
  }
  if (c.duplicate_faces) filter_faces(w, [&](size_t f) { return !drop[f]; });
}

// ---- gluing and fans -------------------------------------------------------------------

inline uint32_t third_vertex(const Mesh& m, uint32_t h) { return m.triangles[h / 3][(h % 3 + 2) % 3]; }

// Pairs the faces around one edge with more than two faces. Going round the edge a -> b
// (a < b) by the angle of each face's third corner, a face that runs b -> a faces towards
// decreasing angle and one that runs a -> b towards increasing angle; so the wedge from a
// "b -> a" face to the next "a -> b" face is inside the material of a consistently
// oriented solid or sheet. Those pairs are matched like brackets (nested wedges too), which
// keeps two solids that touch along an edge apart and a fin apart from the plane it stands
// on. Faces of one direction that remain (inconsistent input) are paired with their angular
// neighbour, the orientation step then flips one of each pair. Zero-area faces have no
// angle and stay unpaired.
void pair_around_edge(const Mesh& m, const uint32_t* hs, uint32_t n, std::vector<uint32_t>& twin) {
  const uint32_t a = std::min(half_edge_from(m, hs[0]), half_edge_to(m, hs[0]));
  const uint32_t b = std::max(half_edge_from(m, hs[0]), half_edge_to(m, hs[0]));
  const Vec3 pa = m.positions[a];
  const Vec3 d = m.positions[b] - pa;
  const double len = norm(d);
  if (!(len > 0) || !std::isfinite(len)) return;  // no direction (or it overflows): all stay cut
  const Vec3 dn = d * (1 / len);
  // Any unit vector perpendicular to d: cross with the axis d is least aligned with.
  const Vec3 axis = std::fabs(dn.x) <= std::fabs(dn.y) && std::fabs(dn.x) <= std::fabs(dn.z) ? Vec3{1, 0, 0}
                    : std::fabs(dn.y) <= std::fabs(dn.z)                                       ? Vec3{0, 1, 0}
                                                                                               : Vec3{0, 0, 1};
  Vec3 e1 = cross(dn, axis);
  e1 = e1 * (1 / norm(e1));
  const Vec3 e2 = cross(dn, e1);
  struct Item { double angle; uint32_t h; bool forward; };  // forward: runs a -> b
  std::vector<Item> items;
  items.reserve(n);
  for (uint32_t k = 0; k < n; ++k) {
    const uint32_t h = hs[k];
    if (zero_area(m, m.triangles[h / 3])) continue;
    const Vec3 v = m.positions[third_vertex(m, h)] - pa;
    const double angle = std::atan2(dot(v, e2), dot(v, e1));
    if (std::isfinite(angle)) items.push_back({angle, h, half_edge_from(m, h) == a});  // else: stays cut
  }
  std::sort(items.begin(), items.end(),
            [](const Item& x, const Item& y) { return x.angle != y.angle ? x.angle < y.angle : x.h < y.h; });
  const size_t k = items.size();
  std::vector<uint8_t> matched(k, 0);
  auto glue = [&](size_t i, size_t j) {
    twin[items[i].h] = items[j].h;
    twin[items[j].h] = items[i].h;
    matched[i] = matched[j] = 1;
  };
  // Bracket matching on the cyclic sequence: "b -> a" opens, "a -> b" closes. A second
  // pass lets the closers left at the start match the openers left at the end (wrap-around).
  std::vector<size_t> open;
  for (size_t i = 0; i < k; ++i) {
    if (!items[i].forward) open.push_back(i);
    else if (!open.empty()) { glue(open.back(), i); open.pop_back(); }
  }
  for (size_t i = 0; i < k && !open.empty(); ++i)
    if (items[i].forward && !matched[i]) { glue(open.back(), i); open.pop_back(); }
  // What is left runs one way only: pair angular neighbours, choosing of the two ways to
  // do it the one with the smaller total wedge.
  std::vector<size_t> rest;
  for (size_t i = 0; i < k; ++i)
    if (!matched[i]) rest.push_back(i);
  const size_t r = rest.size();
  if (r < 2) return;
  auto gap = [&](size_t i, size_t j) {
    const double g = items[rest[j % r]].angle - items[rest[i % r]].angle;
    return g < 0 ? g + kTwoPi : g;
  };
  double cost[2] = {0, 0};
  for (size_t s = 0; s < 2; ++s)
    for (size_t i = s; i + 1 < s + r; i += 2) cost[s] += gap(i, i + 1);
  const size_t s = r % 2 == 0 && cost[1] < cost[0] ? 1 : 0;
  for (size_t i = s; i + 1 < s + r; i += 2) glue(rest[i % r], rest[(i + 1) % r]);
}

// Builds the twin table: an edge of two faces is glued unless its key is in `cut` (sorted);
// an edge of more faces is paired by angle when `pair_singular`, else left cut.
void glue_edges(const Mesh& m, const EdgeTable& table, bool pair_singular, const std::vector<uint64_t>& cut,
                std::vector<uint32_t>& twin) {
  twin.assign(m.triangles.size() * 3, kNone);
  for (size_t e = 0; e < table.num_edges(); ++e) {
    const uint32_t n = table.faces_of(e);
    const uint32_t* hs = &table.half_edges[table.edge_begin[e]];
    if (n == 2) {
      if (!cut.empty() &&
          std::binary_search(cut.begin(), cut.end(), undirected_key(half_edge_from(m, hs[0]), half_edge_to(m, hs[0]))))
        continue;
      twin[hs[0]] = hs[1];
      twin[hs[1]] = hs[0];
    } else if (n > 2 && pair_singular) {
      pair_around_edge(m, hs, n, twin);
    }
  }
}

// Gives every fan its own vertex: two corners at a vertex are in one fan when their faces
// are glued across an edge at that vertex. Each corner has at most two glued edges, so a
// fan is a disk or a half-disk. The first fan keeps the vertex. Returns the vertices added.
size_t split_fans(Mesh& m, const std::vector<uint32_t>& twin) {
  const uint32_t nc = uint32_t(m.triangles.size() * 3);
  UnionFind uf(nc);
  for (uint32_t h = 0; h < nc; ++h) {
    const uint32_t t = twin[h];
    if (t == kNone || t < h) continue;
    const uint32_t f = h / 3, i = h % 3, g = t / 3, j = t % 3;
    const uint32_t u = m.triangles[f][i];
    const uint32_t gu = m.triangles[g][j] == u ? 3 * g + j : 3 * g + (j + 1) % 3;
    const uint32_t gv = m.triangles[g][j] == u ? 3 * g + (j + 1) % 3 : 3 * g + j;
    uf.unite(3 * f + i, gu);
    uf.unite(3 * f + (i + 1) % 3, gv);
  }
  const size_t nv = m.positions.size();
  std::vector<uint8_t> claimed(nv, 0);
  std::vector<uint32_t> vertex_of_root(nc, kNone);
  for (uint32_t c = 0; c < nc; ++c) {
    const uint32_t r = uf.find(c);
    uint32_t& v = m.triangles[c / 3][c % 3];
    if (vertex_of_root[r] == kNone) {
      if (!claimed[v]) {
        claimed[v] = 1;
        vertex_of_root[r] = v;
      } else {
        vertex_of_root[r] = uint32_t(m.positions.size());
        m.positions.push_back(m.positions[v]);
      }
    }
    v = vertex_of_root[r];
  }
  return m.positions.size() - nv;
}

// Re-splits the fans with every edge of two faces glued, except the edges in `cut`.
// Returns the vertices added.
size_t resplit(Mesh& m, const std::vector<uint64_t>& cut) {
  EdgeTable table;
  build_edge_table(m, table);
  std::vector<uint32_t> twin;
  glue_edges(m, table, false, cut, twin);
  return split_fans(m, twin);
}

// The edge table and twins of the mesh as it is (every edge of two faces glued), when a
// step leaves them valid for the next.
struct Adjacency {
  EdgeTable table;
  std::vector<uint32_t> twin;
  bool valid = false;
};

// ---- 4. non-manifold edges and vertices ------------------------------------------------

// Pairs the faces of every non-manifold edge by angle and splits the fans. Pairing by angle
// can leave a vertex whose single fan passes an edge twice; then the edges that still have
// more than two faces are cut completely (every face its own sheet). That second split is
// guaranteed to leave at most two faces per edge: a face on a cut edge ends its fan, and a
// fan has two ends. Returns the vertices added.
size_t cut_non_manifold(Mesh& m, Adjacency& adj) {
  EdgeTable& table = adj.table;
  build_edge_table(m, table);
  bool singular = false;
  for (size_t e = 0; e < table.num_edges() && !singular; ++e) singular = table.faces_of(e) > 2;
  glue_edges(m, table, true, {}, adj.twin);
  size_t added = split_fans(m, adj.twin);  // also splits bowtie vertices
  adj.valid = !singular && added == 0;      // nothing changed: the twins are those of the mesh
  if (!singular) return added;
  build_edge_table(m, table);
  for (size_t e = 0; e < table.num_edges(); ++e)
    if (table.faces_of(e) > 2) return added + resplit(m, {});
  return added;
}

// ---- 5. orientation --------------------------------------------------------------------

// Orients every component consistently. Faces are visited breadth-first across glued edges
// and given the orientation that agrees with the face they were reached from. Then, per
// component that needed any flip: a closed one is turned outward (positive volume: the only
// orientation a solid has that a renderer or an STL reader accepts); an open one keeps the
// orientation of the larger part of its area, so that the least surface changes side (by
// area, not face count: a finely tessellated flipped detail should not turn a large
// coarse body). A component that is already consistent is never touched, even if closed
// and inside out: the file is valid and the pipeline does not depend on the side.
// An edge where the visit disagrees with itself lies on the seam of a non-orientable
// surface (a Moebius strip): those edges are cut.
// Returns the vertices added by the seam cut.
size_t orient(Work& w, RepairCounts& c, Adjacency& adj) {
  Mesh& m = w.m;
  const uint32_t nf = uint32_t(m.triangles.size());
  if (!adj.valid) {
    build_edge_table(m, adj.table);
    glue_edges(m, adj.table, false, {}, adj.twin);
  }
  const std::vector<uint32_t>& twin = adj.twin;
  std::vector<uint8_t> flip(nf, 0);
  std::vector<uint32_t> comp(nf, kNone), queue;
  std::vector<uint64_t> conflicts;
  struct Comp { double area_kept = 0, area_flipped = 0, volume = 0, area = 0; bool closed = true, conflict = false; };
  std::vector<Comp> comps;
  queue.reserve(nf);
  for (uint32_t seed = 0; seed < nf; ++seed) {
    if (comp[seed] != kNone) continue;
    const uint32_t id = uint32_t(comps.size());
    comps.emplace_back();
    Comp& k = comps.back();
    const Vec3 ref = m.positions[m.triangles[seed][0]];
    comp[seed] = id;
    queue.assign(1, seed);
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t f = queue[qi];
      const Tri& t = m.triangles[f];
      const Vec3 p0 = m.positions[t[0]] - ref, p1 = m.positions[t[1]] - ref, p2 = m.positions[t[2]] - ref;
      const double area = norm(cross(p1 - p0, p2 - p0)) / 2, vol = dot(p0, cross(p1, p2)) / 6;
      (flip[f] ? k.area_flipped : k.area_kept) += area;
      k.area += area;
      k.volume += flip[f] ? -vol : vol;
      for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t h = 3 * f + i, o = twin[h];
        if (o == kNone) { k.closed = false; continue; }
        const uint32_t g = o / 3;
        const uint8_t same_direction = half_edge_from(m, h) == half_edge_from(m, o);
        const uint8_t want = flip[f] ^ same_direction;
        if (comp[g] == kNone) {
          comp[g] = id;
          flip[g] = want;
          queue.push_back(g);
        } else if (flip[g] != want && h < o) {
          conflicts.push_back(undirected_key(half_edge_from(m, h), half_edge_to(m, h)));
          k.conflict = true;
        }
      }
    }
  }
  std::vector<uint8_t> invert(comps.size(), 0), touched(comps.size(), 0);
  for (size_t i = 0; i < comps.size(); ++i) {
    const Comp& k = comps[i];
    if (k.closed && !k.conflict && std::fabs(k.volume) > 1e-9 * std::pow(k.area, 1.5))
      invert[i] = k.volume < 0;
    else
      invert[i] = k.area_flipped > k.area_kept;
  }
  // A component that needs no flip at all keeps its orientation whatever the rule says.
  std::vector<uint8_t> consistent(comps.size(), 1);
  for (uint32_t f = 0; f < nf; ++f)
    if (flip[f]) consistent[comp[f]] = 0;
  for (uint32_t f = 0; f < nf; ++f) {
    const uint32_t k = comp[f];
    if (consistent[k]) continue;
    if (flip[f] ^ invert[k]) {
      flip_face(w, f);
      ++c.flipped_faces;
      touched[k] = 1;
    }
  }
  for (uint8_t t : touched) c.reoriented_components += t;
  if (conflicts.empty()) return 0;
  std::sort(conflicts.begin(), conflicts.end());
  conflicts.erase(std::unique(conflicts.begin(), conflicts.end()), conflicts.end());
  c.orientation_cuts += conflicts.size();
  // At an interior vertex the seam has an even number of edges (a loop around a vertex
  // keeps its orientation), so cutting them splits every seam vertex and truly separates
  // the two faces of every seam edge.
  return resplit(m, conflicts);
}

// ---- 6. zero-area faces ----------------------------------------------------------------

// Flips the longest edge of each zero-area face (its corners are collinear: the flip
// splits the neighbour at the middle corner and leaves the surface unchanged; dropping it
// would open a crack in a closed mesh). A face with no valid flip is dropped: it has no
// area, so no surface is lost. Returns the vertices added by splitting what a drop pinched.
size_t fix_zero_area(Work& w, RepairCounts& c) {
  Mesh& m = w.m;
  std::vector<uint32_t> bad;
  for (uint32_t f = 0; f < m.triangles.size(); ++f)
    if (zero_area(m, m.triangles[f])) bad.push_back(f);
  if (bad.empty()) return 0;
  // Undirected edge -> faces (up to 3 kept; 3 means "not manifold here, do not touch").
  // Only built when there is something to fix.
  struct Faces { uint32_t n = 0; uint32_t f[3]; };
  std::unordered_map<uint64_t, Faces> edges;
  edges.reserve(m.triangles.size() * 2);
  auto add = [&](uint32_t f) {
    const Tri& t = m.triangles[f];
    for (int i = 0; i < 3; ++i) {
      Faces& e = edges[undirected_key(t[i], t[(i + 1) % 3])];
      if (e.n < 3) e.f[e.n] = f;
      ++e.n;
    }
  };
  auto remove = [&](uint32_t f) {
    const Tri& t = m.triangles[f];
    for (int i = 0; i < 3; ++i) {
      auto it = edges.find(undirected_key(t[i], t[(i + 1) % 3]));
      Faces& e = it->second;
      const uint32_t k = std::min<uint32_t>(e.n, 3);
      for (uint32_t j = 0; j < k; ++j)
        if (e.f[j] == f) { e.f[j] = e.f[k - 1]; break; }
      if (--e.n == 0) edges.erase(it);
    }
  };
  for (uint32_t f = 0; f < m.triangles.size(); ++f) add(f);
  auto src_of = [&](uint32_t f, uint32_t v) {
    const Tri& t = m.triangles[f];
    return w.src[f][t[0] == v ? 0 : t[1] == v ? 1 : 2];
  };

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
      const uint32_t a = t[k], b = t[(k + 1) % 3], cc = t[(k + 2) % 3];
      auto it = edges.find(undirected_key(a, b));
      if (it == edges.end() || it->second.n != 2) { left.push_back(f); continue; }
      const uint32_t g = it->second.f[0] == f ? it->second.f[1] : it->second.f[0];
      const Tri u = m.triangles[g];
      int j = 0;
      while (j < 3 && !(u[j] == b && u[(j + 1) % 3] == a)) ++j;
      if (j == 3) { left.push_back(f); continue; }
      const uint32_t d = u[(j + 2) % 3];
      const Tri n1{a, d, cc}, n2{d, b, cc};
      if (d == cc || edges.count(undirected_key(cc, d)) || zero_area(m, n1) || zero_area(m, n2)) {
        left.push_back(f);
        continue;
      }
      const Tri s1{src_of(f, a), src_of(g, d), src_of(f, cc)}, s2{src_of(g, d), src_of(f, b), src_of(f, cc)};
      remove(f);
      remove(g);
      m.triangles[f] = n1;
      m.triangles[g] = n2;
      w.src[f] = s1;
      w.src[g] = s2;
      add(f);
      add(g);
      ++c.zero_area_flips;
    }
    if (left.size() == bad.size()) { bad = left; break; }
    bad = left;
  }
  if (bad.empty()) return 0;
  c.zero_area_faces += filter_faces(w, [&](size_t f) { return !zero_area(m, m.triangles[f]); });
  return resplit(m, {});  // a dropped face can leave a vertex with two fans
}

// ---- 7. unreferenced vertices and the net counts ----------------------------------------

void drop_unreferenced(Mesh& m) {
  const size_t nv = m.positions.size();
  std::vector<uint32_t> remap(nv, kNone);
  for (const Tri& t : m.triangles)
    for (uint32_t v : t) remap[v] = 0;
  uint32_t next = 0;
  for (size_t v = 0; v < nv; ++v) {
    if (remap[v] == kNone) continue;
    remap[v] = next;
    m.positions[next++] = m.positions[v];
  }
  m.positions.resize(next);
  for (Tri& t : m.triangles)
    for (uint32_t& v : t) v = remap[v];
}

// Counts the net effect on vertices and edges by comparing each corner's input vertex with
// its output vertex: a weld that a later cut undid is neither a merge nor a split.
void count_net(const Work& w, size_t input_vertices, const std::vector<Tri>& input, RepairCounts& c) {
  const Mesh& m = w.m;
  std::vector<uint64_t> pairs;  // (output << 32 | input), then (input << 32 | output)
  pairs.reserve(m.triangles.size() * 3);
  for (size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) pairs.push_back(uint64_t(m.triangles[f][k]) << 32 | w.src[f][k]);
  // Over the sorted pairs, per distinct high half: extras += partners - 1, several += partners > 1.
  auto count_partners = [&](size_t& extras, size_t& several) {
    std::sort(pairs.begin(), pairs.end());
    size_t groups = 0;
    for (size_t i = 0, j = 0; i < pairs.size(); i = j, ++groups) {
      while (j < pairs.size() && pairs[j] >> 32 == pairs[i] >> 32) ++j;
      extras += j - i - 1;
      several += j - i > 1;
    }
    return groups;
  };
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  count_partners(c.merged_vertices, c.merged_places);
  for (uint64_t& p : pairs) p = p << 32 | p >> 32;
  const size_t inputs_used = count_partners(c.added_vertices, c.split_vertices);
  c.unreferenced_vertices = input_vertices - inputs_used;
  // Coincident output vertices are either copies made by a split or duplicates kept apart.
  const size_t coincident = coincident_count(m.positions);
  c.kept_apart_vertices = coincident > c.added_vertices ? coincident - c.added_vertices : 0;
  // Cut edges: input edges of 3+ faces whose faces now lie on more than one output edge.
  std::vector<uint64_t> in_edges;
  in_edges.reserve(input.size() * 3);
  for (const Tri& t : input)
    for (int k = 0; k < 3; ++k) in_edges.push_back(undirected_key(t[k], t[(k + 1) % 3]));
  std::sort(in_edges.begin(), in_edges.end());
  auto input_faces = [&](uint64_t key) {
    const auto r = std::equal_range(in_edges.begin(), in_edges.end(), key);
    return size_t(r.second - r.first);
  };
  struct EdgePair { uint64_t in, out; };
  std::vector<EdgePair> e;
  e.reserve(m.triangles.size() * 3);
  for (size_t f = 0; f < m.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      e.push_back({undirected_key(w.src[f][k], w.src[f][(k + 1) % 3]),
                   undirected_key(m.triangles[f][k], m.triangles[f][(k + 1) % 3])});
  std::sort(e.begin(), e.end(), [](const EdgePair& x, const EdgePair& y) { return x.in != y.in ? x.in < y.in : x.out < y.out; });
  for (size_t i = 0; i < e.size();) {
    size_t j = i + 1;
    bool several = false;
    while (j < e.size() && e[j].in == e[i].in) several |= e[j++].out != e[i].out;
    if (several && input_faces(e[i].in) > 2) ++c.cut_edges;
    i = j;
  }
}

std::string count_of(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::vector<std::pair<std::string, size_t>> RepairCounts::fields() const {
  return {{"repeated_index_faces", repeated_index_faces},
          {"merged_vertices", merged_vertices},
          {"merged_places", merged_places},
          {"kept_apart_vertices", kept_apart_vertices},
          {"collapsed_faces", collapsed_faces},
          {"duplicate_faces", duplicate_faces},
          {"reversed_duplicate_faces", reversed_duplicate_faces},
          {"cut_edges", cut_edges},
          {"split_vertices", split_vertices},
          {"added_vertices", added_vertices},
          {"flipped_faces", flipped_faces},
          {"reoriented_components", reoriented_components},
          {"orientation_cuts", orientation_cuts},
          {"zero_area_flips", zero_area_flips},
          {"zero_area_faces", zero_area_faces},
          {"unreferenced_vertices", unreferenced_vertices}};
}

bool RepairCounts::any() const {
  for (const auto& f : fields())
    if (f.second) return true;
  return false;
}

std::vector<std::string> repair_lines(const RepairCounts& c) {
  std::vector<std::string> out;
  if (c.repeated_index_faces)
    out.push_back("removed " + count_of(c.repeated_index_faces, "face", "faces") + " with repeated vertex indices");
  if (c.merged_vertices)
    out.push_back("merged " + count_of(c.merged_vertices, "duplicate vertex", "duplicate vertices") +
                  " (exactly equal positions, at " + count_of(c.merged_places, "place", "places") + ")" +
                  (c.collapsed_faces ? ", collapsing " + count_of(c.collapsed_faces, "zero-area face", "zero-area faces")
                                     : ""));
  else if (c.collapsed_faces)
    out.push_back("removed " + count_of(c.collapsed_faces, "zero-area face", "zero-area faces") +
                  " (a zero-length edge)");
  if (c.kept_apart_vertices)
    out.push_back("kept " + count_of(c.kept_apart_vertices, "duplicate vertex", "duplicate vertices") +
                  " apart (coincident but not on a seam: welding would pinch the surface)");
  if (c.duplicate_faces)
    out.push_back("removed " + count_of(c.duplicate_faces, "duplicate face", "duplicate faces") +
                  " (same vertices as another face" +
                  (c.reversed_duplicate_faces
                       ? "; " + std::to_string(c.reversed_duplicate_faces) +
                             " reversed: of a two-sided sheet one side is kept"
                       : "") +
                  ")");
  if (c.cut_edges)
    out.push_back("cut " + count_of(c.cut_edges, "non-manifold edge", "non-manifold edges") +
                  " into manifold sheets");
  if (c.split_vertices)
    out.push_back("split " + count_of(c.split_vertices, "non-manifold vertex", "non-manifold vertices") +
                  " into one vertex per fan (" + count_of(c.added_vertices, "vertex", "vertices") + " added)");
  if (c.flipped_faces)
    out.push_back("flipped " + count_of(c.flipped_faces, "face", "faces") + " to orient " +
                  count_of(c.reoriented_components, "component", "components") + " consistently");
  if (c.orientation_cuts)
    out.push_back("cut " + count_of(c.orientation_cuts, "edge", "edges") +
                  " along the seam of a non-orientable surface");
  if (c.zero_area_flips)
    out.push_back("flipped " + count_of(c.zero_area_flips, "edge", "edges") + " to remove zero-area faces");
  if (c.zero_area_faces)
    out.push_back("removed " + count_of(c.zero_area_faces, "zero-area face", "zero-area faces") +
                  " (no edge flip could fix them)");
  if (c.unreferenced_vertices)
    out.push_back("removed " + count_of(c.unreferenced_vertices, "unreferenced vertex", "unreferenced vertices"));
  return out;
}

bool needs_vertex_or_face_repair(const Mesh& m) {
  std::vector<uint8_t> used(m.positions.size(), 0);
  for (const Tri& t : m.triangles) {
    if (repeats_vertex(t) || zero_area(m, t)) return true;
    used[t[0]] = used[t[1]] = used[t[2]] = 1;
  }
  return std::find(used.begin(), used.end(), 0) != used.end() || coincident_count(m.positions) > 0;
}

bool repair_mesh(Mesh& mesh, RepairCounts& c, std::string& why) {
  c = RepairCounts{};
  Work w{mesh, mesh.triangles};
  const size_t input_vertices = mesh.positions.size();
  c.repeated_index_faces = filter_faces(w, [&](size_t f) { return !repeats_vertex(mesh.triangles[f]); });
  if (mesh.triangles.empty()) {
    why = "empty mesh (every face repeats a vertex index)";
    return false;
  }
  const std::vector<Tri> input = mesh.triangles;  // for the net count of cut edges
  bool welded = false;
  c.collapsed_faces = weld(w, welded);
  if (mesh.triangles.empty()) {
    why = "empty mesh (every face collapsed: no face has three distinct corners)";
    return false;
  }
  drop_duplicate_faces(w, c);
  Adjacency adj;
  size_t added = cut_non_manifold(mesh, adj);
  added += orient(w, c, adj);
  added += fix_zero_area(w, c);
  if (mesh.triangles.empty()) {
    why = "empty mesh (every face has zero area)";
    return false;
  }
  const size_t before = mesh.positions.size();
  drop_unreferenced(mesh);
  if (welded || added) {
    count_net(w, input_vertices, input, c);
  } else {  // every output vertex is one input vertex: only dropped ones and coincident ones to count
    c.unreferenced_vertices = before - mesh.positions.size();
    c.kept_apart_vertices = coincident_count(mesh.positions);
  }
  return true;
}

}  // namespace nmsh
