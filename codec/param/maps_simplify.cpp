// MAPS simplification: see maps_simplify.h. Flat arrays; each removal touches only the
// removed vertex's star, so a round is linear and O(log N) rounds reach the base mesh
// (every round re-parameterizes the points carried by the removed stars: N log N in all).
// Removals are evaluated in batches on every core and committed in a fixed order, with
// the result of one removal after the other in that order (see simplify_round).
#include "codec/param/maps_simplify.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <unordered_set>
#include <numbers>

#include "codec/mesh/topology.h"
#include "codec/param/base_charts.h"
#include "common/parallel.h"

namespace nmsh {
namespace {

constexpr uint32_t kNone = UINT32_MAX;
constexpr double kPi = std::numbers::pi;

// Clearly positive: points that rounding put a hair off a common line count as folded.
inline bool positive(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double s = std::max({(b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y),
                             (c.x - a.x) * (c.x - a.x) + (c.y - a.y) * (c.y - a.y),
                             (c.x - b.x) * (c.x - b.x) + (c.y - b.y) * (c.y - b.y)});
  return orient2(a, b, c) > 1e-12 * s;
}

inline double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

// 1 for an equilateral triangle, 0 for a degenerate one.
inline double tri_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double s = norm2(b - a) + norm2(c - b) + norm2(a - c);
  if (!(s > 0)) return 0;
  return 2.0 * std::sqrt(3.0) * norm(cross(b - a, c - a)) / s;
}

struct Ring {
  std::vector<uint32_t> n;  // neighbours in CCW order
  std::vector<uint32_t> f;  // f[j] = face (u, n[j], n[j+1 mod m])
  bool open = false;        // boundary vertex: n.front() and n.back() are its boundary neighbours
};

// A removed vertex's carried point that lies on the edge opposite it (that edge survives,
// so the point stays exactly on it).
struct EdgePoint {
  uint32_t a, b;
  double wa, wb;
};

// One vertex removal, evaluated against the current mesh (read only, so the removals of
// an independent set are evaluated at once) and committed afterwards.
struct Removal {
  uint32_t u = kNone;
  Ring r;
  int cons[2] = {-1, -1};  // ring indices of u's two constraint lines (boundary or feature)
  int ncons = 0;
  std::vector<Vec2> U;  // conformal flattening of the ring (u at the origin)
  double plane_eps = 0;
  std::vector<std::pair<double, size_t>> passing;  // (-quality, target) past the local guards
  std::vector<std::pair<uint32_t, Vec2>> carried;  // points carried by u's star, flattened
  std::vector<EdgePoint> on_edge;                  // parallel to carried
  std::vector<std::pair<uint32_t, std::array<double, 3>>> placed;  // ... their new face in the fan
  std::vector<size_t> js;                          // fan of the chosen target ...
  std::vector<std::array<Vec2, 3>> new_uv;         // ... and its planar corners
  uint32_t probe = 0;                              // first probe id of this evaluation
  uint32_t pos = 0;                                // position in the round's priority order
  int target = -1;                                 // ring index u collapses into; -1: u stays
};

// Probe ids tried per removal (two per target, at most a ring's size).
constexpr uint32_t kProbeStride = 2 * 66;
// Removals evaluated at once (an independent prefix of the priority order is cut here).
constexpr size_t kMaxBatch = 256;
// Candidates deferred by one batch at most (a batch stops there).
constexpr size_t kMaxDeferred = 256;


class Simplifier {
 public:
  Simplifier(const Mesh& in, const SimplifyOptions& opt) : in_(in), opt_(opt), workers_(opt.threads) {}
  bool run(SimplifyResult& out, std::string& error);

 private:
  bool ring_of(uint32_t u, Ring& r) const;
  // Removal of u, in the order the guards run; evaluate() is read-only on the mesh.
  void evaluate(uint32_t u, Removal& x);
  bool gather_star(uint32_t u, Removal& x) const;
  bool flatten_star(uint32_t u, Removal& x) const;
  bool guarded_targets(uint32_t u, Removal& x) const;
  void gather_carried(uint32_t u, Removal& x) const;
  bool choose_target(uint32_t u, Removal& x);
  void fan(const Removal& x, size_t t, std::vector<size_t>& js, std::vector<std::array<Vec2, 3>>& uv) const;
  bool ring_fans_stay_unfolded(const Ring& r, size_t t, const std::vector<size_t>& js, uint32_t probe);
  bool input_triangles_stay_unfolded(const Ring& r, size_t t, const std::vector<size_t>& js,
                                     const std::vector<std::pair<uint32_t, Vec2>>& carried, uint32_t probe);
  void commit(const Removal& x);
  // One round: priorities, then independent prefixes of the priority order.
  size_t simplify_round(size_t target);
  size_t next_batch(const std::vector<std::pair<double, uint32_t>>& order, size_t& next);
  void save(SimplifyCheckpoints::State& st) const;
  void restore(const SimplifyCheckpoints::State& st);
  bool claimed(uint32_t w) const;
  double priority_parts(uint32_t u, double* area, double* curv) const;
  size_t degree(uint32_t x) const;
  void neighbours(uint32_t x, std::vector<uint32_t>& out) const;
  void detect_features();
  // Starts loading input vertex w's triangle copies (a hint: no effect on any result).
  void prefetch_corners(uint32_t w) const {
    const Tri* c = corners_.data() + corner_start_[w];
    __builtin_prefetch(c);
    __builtin_prefetch(reinterpret_cast<const char*>(c) + 64);
  }
  Vec3 pos(uint32_t v) const { return in_.positions[v]; }
  Vec3 face_normal(uint32_t a, uint32_t b, uint32_t c) const { return cross(pos(b) - pos(a), pos(c) - pos(a)); }

  const Mesh& in_;
  const SimplifyOptions& opt_;
  Workers workers_;
  std::vector<Tri> faces_;
  std::vector<uint8_t> face_alive_;
  std::vector<std::vector<uint32_t>> vf_;        // vertex -> alive incident faces
  std::vector<std::vector<uint32_t>> face_pts_;  // removed input vertices located in a face
  std::vector<uint32_t> pt_face_;
  std::vector<std::array<double, 3>> pt_bary_;
  std::vector<uint8_t> vertex_alive_;
  std::vector<uint32_t> stamp_;
  std::vector<uint8_t> settled_;  // last removal attempt failed and nothing near changed since
  std::unordered_set<uint64_t> features_;
  std::vector<Vec3> vnormal_;         // unit area-weighted input vertex normals
  std::vector<uint8_t> free_normal_;  // 1: vertex normal is checked by the surface guard
  // Input vertex -> copies of its input triangles (vertex order kept), contiguous so the
  // fold guards do not chase triangle ids.
  std::vector<uint32_t> corner_start_;
  std::vector<Tri> corners_;
  // Scratch of the evaluations per input vertex, for one target of one removal: its stamp
  // is that target's probe id for a carried point, the id + 1 for the new star's vertices.
  struct Probe {
    uint32_t stamp = 0;
    uint32_t face = 0;               // carried point -> new face index (in the fan)
    Vec2 pos{};                      // position in the isometric fan
    std::array<double, 3> bary{1, 0, 0};  // barycentrics in the new face
  };
  std::vector<Probe> probe_;
  uint32_t stamp(uint32_t w) const {
    return std::atomic_ref<uint32_t>(const_cast<uint32_t&>(probe_[w].stamp)).load(std::memory_order_relaxed);
  }
  void set_stamp(uint32_t w, uint32_t id) {
    std::atomic_ref<uint32_t>(probe_[w].stamp).store(id, std::memory_order_relaxed);
  }
  uint32_t next_probe_ = 1;
  // Batch of removals and the closed 1-rings they claim (claim_[w] == claim_id_).
  std::vector<Removal> batch_;
  std::vector<uint32_t> claim_;
  uint32_t claim_id_ = 0;
  // Candidates (positions in the round's order) deferred to the next batch, ascending.
  std::vector<uint32_t> pending_, deferred_;
  bool defer_ = true;  // false: a batch ends at its first conflict (priority order exactly)
  // This round's commits: (position in the order, first new face id, new faces).
  std::vector<std::array<uint32_t, 3>> made_;
  void number_faces_in_order(uint32_t first);
  std::vector<double> area_, curv_;
  size_t alive_count_ = 0;
  double max_face_area_ = INFINITY;  // area guard of this round (max_area_ratio x mean)
  uint32_t round_ = 0;
  size_t batches_ = 0, batched_ = 0;  // for -v: how parallel the rounds were
};

bool Simplifier::ring_of(uint32_t u, Ring& r) const {
  const auto& fs = vf_[u];
  const size_t k = fs.size();
  r.n.clear();
  r.f.clear();
  r.open = false;
  if (k == 0) return false;
  // Face i around u is the spoke pair a[i] -> b[i] (CCW); the fan continues from face i to
  // the face whose a is b[i]. Valences are usually small (a linear scan), but a pole of a
  // UV sphere or a fan of a CAD disk has hundreds or thousands of faces (a sorted lookup).
  thread_local std::vector<uint32_t> a, b;
  thread_local std::vector<uint8_t> used;
  thread_local std::vector<std::pair<uint32_t, uint32_t>> by_a;  // (a, face), sorted
  a.resize(k);
  b.resize(k);
  used.assign(k, 0);
  for (size_t i = 0; i < k; ++i) {
    const Tri& t = faces_[fs[i]];
    const int c = t[0] == u ? 0 : (t[1] == u ? 1 : 2);
    a[i] = t[(c + 1) % 3];
    b[i] = t[(c + 2) % 3];
  }
  constexpr size_t kLinear = 32;
  if (k > kLinear) {
    by_a.resize(k);
    for (size_t i = 0; i < k; ++i) by_a[i] = {a[i], uint32_t(i)};
    std::sort(by_a.begin(), by_a.end());
    for (size_t i = 1; i < k; ++i)
      if (by_a[i].first == by_a[i - 1].first) return false;  // spoke used twice: not a fan
  }
  // The face (not yet used) whose a is x, k if none.
  auto face_from = [&](uint32_t x) -> size_t {
    if (k <= kLinear) {
      for (size_t j = 0; j < k; ++j)
        if (!used[j] && a[j] == x) return j;
      return k;
    }
    const auto it = std::lower_bound(by_a.begin(), by_a.end(), std::pair{x, 0u});
    return it != by_a.end() && it->first == x && !used[it->second] ? it->second : k;
  };
  // A face no other face leads to starts an open fan; two of them: several fans.
  size_t start = 0;
  int starts = 0;
  {
    thread_local std::vector<uint32_t> bs;
    bs.assign(b.begin(), b.end());
    std::sort(bs.begin(), bs.end());
    for (size_t i = 0; i < k; ++i)
      if (!std::binary_search(bs.begin(), bs.end(), a[i])) {
        start = i;
        ++starts;
      }
  }
  if (starts > 1) return false;  // several fans: not a manifold vertex
  r.open = starts == 1;
  size_t cur = start;
  for (size_t step = 0; step < k; ++step) {
    used[cur] = 1;
    r.n.push_back(a[cur]);
    r.f.push_back(fs[cur]);
    if (step + 1 == k) break;
    const size_t nxt = face_from(b[cur]);
    if (nxt == k) return false;
    cur = nxt;
  }
  if (r.open)
    r.n.push_back(b[cur]);
  else if (b[cur] != a[start])
    return false;
  // A manifold ring has distinct vertices.
  thread_local std::vector<uint32_t> sorted;
  sorted.assign(r.n.begin(), r.n.end());
  std::sort(sorted.begin(), sorted.end());
  return std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
}

// Distinct neighbours of x (a handful: a linear scan beats any set).
void Simplifier::neighbours(uint32_t x, std::vector<uint32_t>& out) const {
  out.clear();
  for (uint32_t f : vf_[x])
    for (uint32_t w : faces_[f])
      if (w != x) out.push_back(w);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

size_t Simplifier::degree(uint32_t x) const {
  uint32_t seen[128];
  size_t n = 0;
  if (vf_[x].size() * 2 > std::size(seen)) {
    std::vector<uint32_t> nb;
    neighbours(x, nb);
    return nb.size();
  }
  for (uint32_t f : vf_[x])
    for (uint32_t w : faces_[f])
      if (w != x && std::find(seen, seen + n, w) == seen + n) seen[n++] = w;
  return n;
}

// Star area and integrated |dihedral| along the spokes (a mean-curvature measure).
double Simplifier::priority_parts(uint32_t u, double* area, double* curv) const {
  thread_local Ring r;
  thread_local std::vector<Vec3> nrm;
  *area = *curv = 0;
  if (!ring_of(u, r)) return -1;
  const size_t m = r.n.size(), nf = r.f.size();
  nrm.resize(nf);
  for (size_t j = 0; j < nf; ++j) {
    nrm[j] = face_normal(u, r.n[j], r.n[(j + 1) % m]);
    *area += 0.5 * norm(nrm[j]);
  }
  for (size_t j = 0; j < m; ++j) {
    if (r.open && (j == 0 || j + 1 == m)) continue;
    const size_t fa = (j + nf - 1) % nf, fb = j % nf;
    *curv += angle_between(nrm[fa], nrm[fb]) * norm(pos(r.n[j]) - pos(u));
  }
  return 0;
}

// The fold guard: lay the new faces around v out isometrically (as the final hinge and fan
// charts will) and check that every input triangle whose vertices all live in the new star
// keeps a positive image there.
bool Simplifier::input_triangles_stay_unfolded(const Ring& r, size_t t, const std::vector<size_t>& js,
                                               const std::vector<std::pair<uint32_t, Vec2>>& carried,
                                               uint32_t probe) {
  const size_t m = r.n.size();
  const uint32_t v = r.n[t];
  if (js.empty()) return true;
  // Isometric open fan around v: ring vertex positions by accumulated 3D angles at v.
  thread_local std::vector<Vec2> F;
  F.assign(m, Vec2{});
  size_t start = js.front();
  if (!r.open) start = (t + 1) % m;
  {
    double phi = 0;
    F[start] = {norm(pos(r.n[start]) - pos(v)), 0};
    for (size_t k = 0; k < js.size(); ++k) {
      const size_t j = (start + k) % m, j1 = (j + 1) % m;
      phi += angle_between(pos(r.n[j]) - pos(v), pos(r.n[j1]) - pos(v));
      const double l = norm(pos(r.n[j1]) - pos(v));
      F[j1] = {l * std::cos(phi), l * std::sin(phi)};
    }
  }
  const uint32_t in_star = probe + 1;  // stamp of v and the ring
  auto mark = [&](uint32_t w, uint32_t id, Vec2 q) {
    set_stamp(w, id);
    probe_[w].pos = q;
  };
  mark(v, in_star, {0, 0});
  for (size_t j = 0; j < m; ++j) {
    prefetch_corners(r.n[j]);  // for ring_fans_stay_unfolded
    if (j != t) mark(r.n[j], in_star, F[j]);
  }
  for (const auto& [p, q] : carried) {
    // The triangle checks below start with p's input triangles: a cache miss each (p is
    // any input vertex), so their loads start here, while p is marked.
    prefetch_corners(p);
    // Located in the plane fan by the caller (probe_[p].face/bary); map to the isometric
    // fan face by face.
    const auto& b = probe_[p].bary;
    const size_t j = js[probe_[p].face], j1 = (j + 1) % m;
    mark(p, probe, {b[1] * F[j].x + b[2] * F[j1].x, b[1] * F[j].y + b[2] * F[j1].y});
  }
  // Directed edges of the new faces, to unfold faces next to the new star.
  thread_local std::vector<std::array<uint32_t, 2>> dir;
  dir.clear();
  for (size_t j : js) {
    const uint32_t f[3] = {v, r.n[j], r.n[(j + 1) % m]};
    for (int e = 0; e < 3; ++e) dir.push_back({f[e], f[(e + 1) % 3]});
  }
  // Position of a vertex carried by a current face next to the new star (sharing one of
  // its edges), that face unfolded across the edge; false if it is farther away.
  auto outside_position = [&](uint32_t w, Vec2* out) {
    if (vertex_alive_[w] || pt_face_[w] == kNone || !face_alive_[pt_face_[w]]) return false;
    const Tri& g = faces_[pt_face_[w]];
    for (int e = 0; e < 3; ++e) {
      const uint32_t x = g[e], y = g[(e + 1) % 3];
      if (stamp(x) != in_star || stamp(y) != in_star) continue;  // g's corners are alive
      bool shared = false;
      for (const auto& d : dir) shared |= d[0] == y && d[1] == x;
      if (!shared) continue;
      // In the new face the edge runs y -> x, so g's far vertex lies to its right.
      const uint32_t z = g[(e + 2) % 3];
      const Vec2 A = probe_[y].pos, B = probe_[x].pos;
      const double la = norm(pos(z) - pos(y)), lb = norm(pos(z) - pos(x));
      const double lc = std::max(std::hypot(B.x - A.x, B.y - A.y), 1e-300);
      const double px = (la * la - lb * lb + lc * lc) / (2 * lc), h = std::sqrt(std::max(0.0, la * la - px * px));
      const Vec2 tt{(B.x - A.x) / lc, (B.y - A.y) / lc};
      const Vec2 D{A.x + px * tt.x + h * tt.y, A.y + px * tt.y - h * tt.x};
      Vec2 c[3];
      c[e] = B;
      c[(e + 1) % 3] = A;
      c[(e + 2) % 3] = D;
      const auto& bw = pt_bary_[w];
      *out = {bw[0] * c[0].x + bw[1] * c[1].x + bw[2] * c[2].x, bw[0] * c[0].y + bw[1] * c[1].y + bw[2] * c[2].y};
      return true;
    }
    return false;
  };
  for (const auto& [p, q] : carried)
    for (uint32_t k = corner_start_[p]; k < corner_start_[p + 1]; ++k) {
      const Tri& tri = corners_[k];
      uint32_t s[3];
      bool first = true;  // checked once, from its smallest carried vertex
      for (int i = 0; i < 3; ++i) {
        s[i] = tri[i] == p ? probe : stamp(tri[i]);
        first &= !(s[i] == probe && tri[i] < p);
      }
      if (!first) continue;
      Vec2 x[3];
      bool known = true;
      for (int i = 0; i < 3 && known; ++i) {
        if (s[i] == probe || s[i] == in_star)
          x[i] = probe_[tri[i]].pos;
        else
          known = outside_position(tri[i], &x[i]);
      }
      if (known && !positive(x[0], x[1], x[2])) return false;
    }
  return ring_fans_stay_unfolded(r, t, js, probe);
}

// The fans around the ring vertices change shape (their corner angles do), which can fold
// input triangles at those vertices even when none of their vertices moves. Check every
// input triangle incident to a ring vertex in the isometric fan around it after the
// collapse, opened CCW from the triangle's next vertex to its previous one.
bool Simplifier::ring_fans_stay_unfolded(const Ring& r, size_t t, const std::vector<size_t>& js, uint32_t probe) {
  const size_t m = r.n.size();
  const uint32_t v = r.n[t];
  const uint32_t virt = uint32_t(faces_.size());  // new face i has id virt + i
  struct SimFace {
    uint32_t id;
    Tri tri;
    uint32_t a, b;  // the spokes after c, CCW: the face is (c, a, b)
  };
  thread_local std::vector<SimFace> star, fan;
  thread_local std::vector<uint8_t> used;
  thread_local std::vector<double> angle;  // per fan face, its angle at c once measured (NaN before)
  for (size_t jj = 0; jj < m; ++jj) {
    const uint32_t c = r.n[jj];  // v included: its fan changes most
    auto spokes = [&](uint32_t id, const Tri& tr) {
      const int ci = tr[0] == c ? 0 : (tr[1] == c ? 1 : 2);
      return SimFace{id, tr, tr[(ci + 1) % 3], tr[(ci + 2) % 3]};
    };
    // Post-collapse star of c: its faces outside u's star, and the new faces with c.
    star.clear();
    for (uint32_t f : vf_[c])
      if (std::find(r.f.begin(), r.f.end(), f) == r.f.end()) star.push_back(spokes(f, faces_[f]));
    for (size_t i = 0; i < js.size(); ++i) {
      const Tri nt{v, r.n[js[i]], r.n[(js[i] + 1) % m]};
      if (nt[0] == c || nt[1] == c || nt[2] == c) star.push_back(spokes(virt + uint32_t(i), nt));
    }
    const size_t k = star.size();
    if (k == 0 || k > 40) continue;
    // Order CCW (face (c, a, b) is followed by (c, b, .)).
    size_t start = 0;
    bool open = false;
    for (size_t i = 0; i < k; ++i) {
      bool pred = false;
      for (size_t q = 0; q < k && !pred; ++q) pred = star[q].b == star[i].a;
      if (!pred) start = i, open = true;
    }
    fan.assign(1, star[start]);
    used.assign(k, 0);
    used[start] = 1;
    while (fan.size() < k) {
      const uint32_t b = fan.back().b;
      size_t nxt = k;
      for (size_t q = 0; q < k; ++q)
        if (!used[q] && star[q].a == b) nxt = q;
      if (nxt == k) break;
      used[nxt] = 1;
      fan.push_back(star[nxt]);
    }
    if (fan.size() != k) continue;  // not a single fan: leave it to the other guards
    angle.assign(k, std::numeric_limits<double>::quiet_NaN());
    // Where is input vertex w around c: fan index (and barycentrics in that face), for the
    // start (`first`) or the end of a wedge.
    auto where = [&](uint32_t w, bool first, int* idx, std::array<double, 3>* b) {
      if (vertex_alive_[w] || w == v) {
        for (size_t i = 0; i < k; ++i) {
          const uint32_t a = first ? fan[i].a : fan[i].b;
          if (a == w) {
            *idx = int(i);
            for (int q = 0; q < 3; ++q) (*b)[q] = fan[i].tri[q] == w ? 1.0 : 0.0;
            return true;
          }
        }
        return false;
      }
      uint32_t fid;
      if (stamp(w) == probe) {
        fid = virt + probe_[w].face;
        *b = probe_[w].bary;
      } else {
        fid = pt_face_[w];
        *b = pt_bary_[w];
        if (fid == kNone || !face_alive_[fid]) return false;
      }
      for (size_t i = 0; i < k; ++i)
        if (fan[i].id == fid) {
          *idx = int(i);
          return true;
        }
      return false;
    };
    const uint32_t cin = c;  // alive: the base vertex is its own input vertex
    for (uint32_t q = corner_start_[cin]; q < corner_start_[cin + 1]; ++q) {
      const Tri& tri = corners_[q];
      const int ci = tri[0] == cin ? 0 : (tri[1] == cin ? 1 : 2);
      const uint32_t p1 = tri[(ci + 1) % 3], p2 = tri[(ci + 2) % 3];
      int i1, i2;
      std::array<double, 3> b1, b2;
      if (!where(p1, true, &i1, &b1) || !where(p2, false, &i2, &b2)) continue;
      if (open && i2 < i1) return false;  // wraps past the boundary: folded
      const int count = (i2 - i1 + int(k)) % int(k) + 1;
      // Unfold faces i1 .. i2 around c (c at the origin, first spoke on +x). Only the first
      // and the last face's corners are needed; the faces between add their angles.
      double phi = 0;
      Vec2 X1{}, X2{};
      for (int s2 = 0; s2 < count; ++s2) {
        const size_t fi = (size_t(i1) + size_t(s2)) % k;
        const SimFace& f = fan[fi];
        const uint32_t a = f.a, b = f.b;
        if (std::isnan(angle[fi])) angle[fi] = angle_between(pos(a) - pos(c), pos(b) - pos(c));
        const double ang = angle[fi];
        if (s2 != 0 && s2 != count - 1) {
          phi += ang;
          continue;
        }
        const double la = norm(pos(a) - pos(c)), lb = norm(pos(b) - pos(c));
        const Vec2 A{la * std::cos(phi), la * std::sin(phi)};
        phi += ang;
        const Vec2 B{lb * std::cos(phi), lb * std::sin(phi)};
        Vec2 corner[3];
        for (int e = 0; e < 3; ++e) corner[e] = f.tri[e] == c ? Vec2{0, 0} : (f.tri[e] == a ? A : B);
        auto comb = [&](const std::array<double, 3>& bb) {
          return Vec2{bb[0] * corner[0].x + bb[1] * corner[1].x + bb[2] * corner[2].x,
                      bb[0] * corner[0].y + bb[1] * corner[1].y + bb[2] * corner[2].y};
        };
        if (s2 == 0) X1 = comb(b1);
        if (s2 == count - 1) X2 = comb(b2);
      }
      if (!positive(Vec2{0, 0}, X1, X2)) return false;
    }
  }
  return true;
}

// The removal of u: every guard on the current mesh, then (if one target passes them all)
// x.target is the ring index u collapses into. Writes only x and u's probe scratch.
void Simplifier::evaluate(uint32_t u, Removal& x) {
  x.u = u;
  x.target = -1;
  if (!gather_star(u, x) || !flatten_star(u, x) || !guarded_targets(u, x)) return;
  gather_carried(u, x);
  choose_target(u, x);
}

// u's star and its constraint lines (boundary or feature: none, or exactly two of one
// kind, rotated so the first is n[0]); false when u must stay.
bool Simplifier::gather_star(uint32_t u, Removal& x) const {
  Ring& r = x.r;
  if (!ring_of(u, r)) return false;
  const size_t nf = r.f.size();
  if (nf > size_t(opt_.max_valence) || nf < 2) return false;
  if (!r.open && nf < 3) return false;

  int* cons = x.cons;
  cons[0] = cons[1] = -1;
  int ncons = 0;
  for (size_t j = 0; j < r.n.size(); ++j)
    if (features_.count(undirected_edge_key(u, r.n[j]))) {
      if (r.open || ncons == 2) return false;
      cons[ncons++] = int(j);
    }
  if (!r.open && ncons == 1) return false;
  if (!r.open && ncons == 2) {
    const int s0 = cons[0];
    std::rotate(r.n.begin(), r.n.begin() + s0, r.n.end());
    std::rotate(r.f.begin(), r.f.begin() + s0, r.f.end());
    cons[1] -= s0;
    cons[0] = 0;
  }
  if (r.open) {
    cons[0] = 0;
    cons[1] = int(r.n.size()) - 1;
    ncons = 2;
  }
  x.ncons = ncons;
  const size_t m = r.n.size();
  // A one-face sector would flatten to a degenerate half disk (its face straddles the line).
  if (!r.open && ncons == 2 && (cons[1] < 2 || int(m) - cons[1] < 2)) return false;
  if (ncons == 2) {
    const double ang = angle_between(pos(r.n[cons[0]]) - pos(u), pos(r.n[cons[1]]) - pos(u));
    if (ang < opt_.min_constraint_angle_deg * kPi / 180) return false;
  }
  return true;
}

// Conformal flattening: angles at u scaled to fill the disk (or each half disk).
bool Simplifier::flatten_star(uint32_t u, Removal& x) const {
  const Ring& r = x.r;
  const size_t m = r.n.size(), nf = r.f.size();
  const int* cons = x.cons;
  thread_local std::vector<double> theta, rad;
  theta.assign(nf, 0.0);
  rad.assign(m, 0.0);
  double rmean = 0;
  for (size_t j = 0; j < m; ++j) {
    rad[j] = norm(pos(r.n[j]) - pos(u));
    if (!(rad[j] > 0)) return false;
    rmean += rad[j];
  }
  rmean /= double(m);
  for (size_t j = 0; j < nf; ++j) {
    theta[j] = angle_between(pos(r.n[j]) - pos(u), pos(r.n[(j + 1) % m]) - pos(u));
    if (!(theta[j] > 1e-12)) return false;
  }
  thread_local std::vector<double> phi;
  phi.assign(m, 0.0);
  double a_radial;
  if (x.ncons == 0) {
    const double total = std::accumulate(theta.begin(), theta.end(), 0.0);
    const double a = 2 * kPi / total;
    a_radial = a;
    phi[0] = 0;
    for (size_t j = 1; j < m; ++j) phi[j] = phi[j - 1] + a * theta[j - 1];
  } else {
    const size_t s = size_t(cons[1]);
    double ta = 0, tb = 0;
    for (size_t j = 0; j < nf; ++j) (j < s ? ta : tb) += theta[j];
    a_radial = (r.open ? kPi : 2 * kPi) / (ta + tb);
    phi[0] = 0;
    for (size_t j = 1; j <= s; ++j) phi[j] = phi[j - 1] + kPi * theta[j - 1] / ta;
    phi[s] = kPi;
    for (size_t j = s + 1; j < m; ++j) phi[j] = phi[j - 1] + kPi * theta[j - 1] / tb;
  }
  std::vector<Vec2>& U = x.U;
  U.resize(m);
  double rho_max = 0;
  for (size_t j = 0; j < m; ++j) {
    const double rho = std::pow(rad[j] / rmean, a_radial);
    U[j] = {rho * std::cos(phi[j]), rho * std::sin(phi[j])};
    rho_max = std::max(rho_max, rho);
  }
  if (x.ncons == 2) {
    // Exactly on the x axis, so carried line points keep an exact zero barycentric.
    U[cons[0]].y = 0;
    U[cons[1]].y = 0;
    U[cons[1]].x = -std::pow(rad[cons[1]] / rmean, a_radial);
  }
  if (!std::isfinite(rho_max)) return false;
  x.plane_eps = 1e-10 * rho_max * rho_max;
  return true;
}

// Targets whose fan is valid in the plane and passes the 3D guards (normal change,
// triangle quality, area), the link condition and the valence guards, best quality first.
bool Simplifier::guarded_targets(uint32_t u, Removal& x) const {
  const Ring& r = x.r;
  const std::vector<Vec2>& U = x.U;
  const size_t m = r.n.size(), nf = r.f.size();
  double old_quality = 1;
  thread_local std::vector<Vec3> old_normal;
  old_normal.assign(nf, Vec3{});
  for (size_t j = 0; j < nf; ++j) {
    old_normal[j] = face_normal(u, r.n[j], r.n[(j + 1) % m]);
    old_quality = std::min(old_quality, tri_quality(pos(u), pos(r.n[j]), pos(r.n[(j + 1) % m])));
  }
  const double q_needed = std::min(opt_.min_triangle_quality, old_quality);
  const double max_area = max_face_area_;
  const double cos_max = std::cos(opt_.max_normal_change_deg * kPi / 180);

  // Candidate targets: any neighbour of a free vertex, only the line neighbours otherwise.
  thread_local std::vector<size_t> targets;
  targets.clear();
  if (x.ncons == 0) {
    targets.resize(m);
    std::iota(targets.begin(), targets.end(), 0);
  } else {
    targets = {size_t(x.cons[0]), size_t(x.cons[1])};
  }

  thread_local std::vector<uint32_t> vnb;
  vnb.clear();
  x.passing.clear();
  for (size_t t : targets) {
    const uint32_t v = r.n[t];
    // Opposite vertices of edge (u, v).
    uint32_t opp[2] = {kNone, kNone};
    if (r.open) {
      opp[0] = t == 0 ? r.n[1] : r.n[m - 2];
    } else {
      opp[0] = r.n[(t + m - 1) % m];
      opp[1] = r.n[(t + 1) % m];
    }
    // Planar validity of the fan from v and the 3D guards.
    bool ok = true;
    double qmin = 1;
    for (size_t j = 0; j < nf && ok; ++j) {
      const size_t j1 = (j + 1) % m;
      if (j == t || j1 == t) continue;
      if (orient2(U[t], U[j], U[j1]) <= x.plane_eps) ok = false;
      if (!ok) break;
      const Vec3 nn = face_normal(v, r.n[j], r.n[j1]);
      const double ln = norm(nn), lo = norm(old_normal[j]);
      if (!(ln > 0) || !(lo > 0) || dot(nn, old_normal[j]) < cos_max * ln * lo) ok = false;
      const double q = tri_quality(pos(v), pos(r.n[j]), pos(r.n[j1]));
      if (q < q_needed) ok = false;
      if (0.5 * ln > max_area) ok = false;
      qmin = std::min(qmin, q);
    }
    if (!ok) continue;
    // v's valence alone rules it out (the valence guard below would): no need to list.
    const size_t nopp = opp[1] == kNone ? 1 : 2;
    if (vf_[v].size() + m > size_t(opt_.max_valence) + 2 + nopp) continue;
    // Link condition: the only common neighbours of u and v are the opposite vertices.
    neighbours(v, vnb);
    for (size_t j = 0; j < m && ok; ++j) {
      const uint32_t w = r.n[j];
      if (w == v || w == opp[0] || w == opp[1]) continue;
      if (std::find(vnb.begin(), vnb.end(), w) != vnb.end()) ok = false;
    }
    if (!ok) continue;
    // Valence guards: v gains u's other neighbours; the opposite vertices lose u.
    const size_t new_deg_v = vnb.size() - 1 + (m - 1 - nopp);
    if (new_deg_v > size_t(opt_.max_valence) || new_deg_v < 3) continue;
    for (size_t o = 0; o < nopp && ok; ++o)
      if (vf_[opp[o]].size() < 4 && degree(opp[o]) - 1 < 3) ok = false;  // a degree is at least the face count
    if (!ok) continue;
    x.passing.push_back({-qmin, t});
  }
  if (x.passing.empty()) return false;
  std::sort(x.passing.begin(), x.passing.end());
  return true;
}

// Plane positions of everything carried by u's star, u itself last (target independent).
void Simplifier::gather_carried(uint32_t u, Removal& x) const {
  const Ring& r = x.r;
  const size_t m = r.n.size();
  auto plane_of = [&](uint32_t w) -> Vec2 {
    if (w == u) return {0, 0};
    for (size_t j = 0; j < m; ++j)
      if (r.n[j] == w) return x.U[j];
    return {0, 0};  // unreachable: every corner of a star face is u or in the ring
  };
  x.carried.clear();
  x.on_edge.clear();
  for (uint32_t f : r.f) {
    const Tri& tri = faces_[f];
    const Vec2 c0 = plane_of(tri[0]), c1 = plane_of(tri[1]), c2 = plane_of(tri[2]);
    const int cu = tri[0] == u ? 0 : (tri[1] == u ? 1 : 2);
    for (uint32_t p : face_pts_[f]) {
      const auto& b = pt_bary_[p];
      x.carried.push_back({p, Vec2{b[0] * c0.x + b[1] * c1.x + b[2] * c2.x, b[0] * c0.y + b[1] * c1.y + b[2] * c2.y}});
      if (b[cu] == 0)
        x.on_edge.push_back({tri[(cu + 1) % 3], tri[(cu + 2) % 3], b[(cu + 1) % 3], b[(cu + 2) % 3]});
      else
        x.on_edge.push_back({kNone, kNone, 0, 0});
    }
  }
  x.carried.push_back({u, Vec2{0, 0}});
  x.on_edge.push_back({kNone, kNone, 0, 0});
}

// Fan from target t: faces (n_t, n_j, n_j+1) and their planar corners.
void Simplifier::fan(const Removal& x, size_t t, std::vector<size_t>& js, std::vector<std::array<Vec2, 3>>& uv) const {
  const size_t m = x.r.n.size(), nf = x.r.f.size();
  js.clear();
  uv.clear();
  for (size_t j = 0; j < nf; ++j) {
    const size_t j1 = (j + 1) % m;
    if (j == t || j1 == t) continue;
    js.push_back(j);
    uv.push_back({x.U[t], x.U[j], x.U[j1]});
  }
}

// The face of a fan q lies in (or is nearest to, by its smallest barycentric), with the
// barycentrics clamped to that face.
size_t locate(const std::vector<std::array<Vec2, 3>>& uv, const Vec2& q, std::array<double, 3>* bary) {
  size_t best = 0;
  double best_min = -1e300;
  for (size_t i = 0; i < uv.size(); ++i) {
    const auto& c = uv[i];
    const double d = orient2(c[0], c[1], c[2]);
    std::array<double, 3> b{orient2(q, c[1], c[2]) / d, orient2(c[0], q, c[2]) / d, orient2(c[0], c[1], q) / d};
    const double mn = std::min({b[0], b[1], b[2]});
    if (mn > best_min) best_min = mn, best = i, *bary = b;
  }
  for (double& w : *bary) w = std::max(w, 0.0);
  const double sum = (*bary)[0] + (*bary)[1] + (*bary)[2];
  for (double& w : *bary) w /= sum;
  return best;
}

// The first passing target (best quality first) whose fan keeps every carried point near
// its face's normal (the surface guard: each patch stays a height field) and folds no
// input triangle. Leaves the carried points' new faces in probe_[p].face/bary.
bool Simplifier::choose_target(uint32_t u, Removal& x) {
  (void)u;
  const Ring& r = x.r;
  const size_t m = r.n.size();
  const double cos_dev = std::cos(opt_.max_surface_deviation_deg * kPi / 180);
  std::array<double, 3> bary;
  thread_local std::vector<Vec3> fn;
  fn.clear();
  uint32_t probe = x.probe;
  for (const auto& [score, t] : x.passing) {
    fan(x, t, x.js, x.new_uv);
    fn.resize(x.js.size());
    for (size_t i = 0; i < x.js.size(); ++i) {
      fn[i] = face_normal(r.n[t], r.n[x.js[i]], r.n[(x.js[i] + 1) % m]);
      fn[i] = fn[i] / norm(fn[i]);
    }
    bool ok = true;
    probe += 2;
    for (const auto& [p, q] : x.carried) {
      const size_t i = locate(x.new_uv, q, &bary);
      probe_[p].face = uint32_t(i);
      probe_[p].bary = bary;
      if (free_normal_[p] && dot(fn[i], vnormal_[p]) < cos_dev) {
        ok = false;
        break;
      }
    }
    if (ok && input_triangles_stay_unfolded(r, t, x.js, x.carried, probe)) {
      x.target = int(t);
      // For the commit (probe_ is cold by then, other evaluations ran since).
      x.placed.resize(x.carried.size());
      for (size_t ci = 0; ci < x.carried.size(); ++ci) {
        const Probe& pr = probe_[x.carried[ci].first];
        x.placed[ci] = {pr.face, pr.bary};
      }
      return true;
    }
  }
  return false;
}

// Apply the collapse u -> n[target] that evaluate() chose: new faces, the carried points
// re-parameterized on them, incidences, feature lines, and what must be looked at again.
void Simplifier::commit(const Removal& x) {
  const Ring& r = x.r;
  const uint32_t u = x.u;
  const size_t m = r.n.size();
  const size_t t = size_t(x.target);
  const uint32_t v = r.n[t];
  thread_local std::vector<uint32_t> new_faces;
  new_faces.clear();
  for (size_t j : x.js) {
    new_faces.push_back(uint32_t(faces_.size()));
    faces_.push_back({v, r.n[j], r.n[(j + 1) % m]});
    face_alive_.push_back(1);
    face_pts_.emplace_back();
  }
  for (size_t ci = 0; ci < x.carried.size(); ++ci) {
    const uint32_t p = x.carried[ci].first;
    size_t i = x.placed[ci].first;
    std::array<double, 3> bary = x.placed[ci].second;
    const EdgePoint& ep = x.on_edge[ci];
    if (ep.a != kNone)
      for (size_t k = 0; k < new_faces.size(); ++k) {
        const Tri& nt = faces_[new_faces[k]];
        int ia = -1, ib = -1;
        for (int c = 0; c < 3; ++c) {
          if (nt[c] == ep.a) ia = c;
          if (nt[c] == ep.b) ib = c;
        }
        if (ia < 0 || ib < 0) continue;
        i = k;
        bary = {0, 0, 0};
        bary[ia] = ep.wa;
        bary[ib] = ep.wb;
        break;
      }
    pt_face_[p] = new_faces[i];
    pt_bary_[p] = bary;
    face_pts_[new_faces[i]].push_back(p);
  }
  for (uint32_t f : r.f) {
    face_alive_[f] = 0;
    std::vector<uint32_t>().swap(face_pts_[f]);
  }

  // Incidence update: the lists hold alive faces, so the dead ones are u's old star.
  for (size_t j = 0; j < m; ++j) {
    auto& list = vf_[r.n[j]];
    list.erase(std::remove_if(list.begin(), list.end(), [&](uint32_t f) { return !face_alive_[f]; }), list.end());
  }
  for (uint32_t f : new_faces)
    for (uint32_t w : faces_[f]) vf_[w].push_back(f);
  vf_[u].clear();
  vf_[u].shrink_to_fit();
  vertex_alive_[u] = 0;
  --alive_count_;
  if (!r.open && x.ncons == 2) {
    const uint32_t other = r.n[t == size_t(x.cons[0]) ? x.cons[1] : x.cons[0]];
    features_.erase(undirected_edge_key(u, r.n[x.cons[0]]));
    features_.erase(undirected_edge_key(u, r.n[x.cons[1]]));
    features_.insert(undirected_edge_key(v, other));
  }
  for (size_t j = 0; j < m; ++j) {
    stamp_[r.n[j]] = round_;
    // The guards of a vertex look at its star and at its neighbours' fans.
    settled_[r.n[j]] = 0;
    for (uint32_t f : vf_[r.n[j]])
      for (uint32_t w : faces_[f]) settled_[w] = 0;
  }
}

// Feature edges: dihedral angle above the threshold, in chains of at least
// min_feature_chain edges (shorter ones are scan noise and would only lock vertices).
void Simplifier::detect_features() {
  if (!(opt_.feature_angle_deg > 0)) return;
  const double thr = opt_.feature_angle_deg * kPi / 180;
  std::vector<std::pair<uint32_t, uint32_t>> cand;
  EdgeTable table;  // sort-based: a valence-20,000 fan costs no more than 20,000 small ones
  build_edge_table(in_, table);
  for (size_t e = 0; e < table.num_edges(); ++e) {
    if (table.faces_of(e) != 2) continue;
    const uint32_t h0 = table.half_edges[table.edge_begin[e]], h1 = table.half_edges[table.edge_begin[e] + 1];
    const Tri& t = in_.triangles[h0 / 3];
    const Tri& g = in_.triangles[h1 / 3];
    const double ang = angle_between(face_normal(t[0], t[1], t[2]), face_normal(g[0], g[1], g[2]));
    if (ang > thr) cand.push_back({half_edge_from(in_, h0), half_edge_to(in_, h0)});
  }
  // Union-find over vertices of candidate edges; keep components with enough edges.
  std::unordered_map<uint32_t, uint32_t> parent;
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (auto [a, b] : cand) {
    parent.emplace(a, a);
    parent.emplace(b, b);
  }
  for (auto [a, b] : cand) parent[find(a)] = find(b);
  std::unordered_map<uint32_t, int> count;
  for (auto [a, b] : cand) ++count[find(a)];
  for (auto [a, b] : cand)
    if (count[find(a)] >= opt_.min_feature_chain) features_.insert(undirected_edge_key(a, b));
}

// One round: the area guard and the priorities of the candidates, then the candidates in
// priority order, skipping those next to a vertex removed this round. An evaluation reads
// only the closed 1-ring's vertex stars (and the points they carry) and a commit writes
// only its own, so removals whose closed 1-rings are disjoint commute. A batch takes the
// rest in priority order, up to kMaxBatch removals with pairwise disjoint closed 1-rings;
// a candidate whose closed 1-ring meets an earlier one's (a batch member's or an earlier
// deferred candidate's) is deferred to the next batch, ahead of the candidates not yet
// looked at. Evaluating a batch at once and committing it in order is then removing one
// vertex after the other in a fixed order that is priority order but for those deferrals
// (each deferred candidate after the later, independent ones of its batch): the result
// does not depend on the thread count.
size_t Simplifier::simplify_round(size_t target) {
  const size_t nv = in_.positions.size();
  if (opt_.max_area_ratio > 0) {
    double total = 0;
    size_t nalive = 0;
    for (uint32_t f = 0; f < faces_.size(); ++f)
      if (face_alive_[f]) total += 0.5 * norm(face_normal(faces_[f][0], faces_[f][1], faces_[f][2])), ++nalive;
    max_face_area_ = nalive ? opt_.max_area_ratio * total / double(nalive) : INFINITY;
  }
  std::vector<uint8_t> is_cand(nv, 0);
  workers_.parallel_for(nv, [&](size_t b, size_t e) {
    for (size_t w = b; w < e; ++w) {
      if (!vertex_alive_[w] || settled_[w] || vf_[w].size() > size_t(opt_.max_valence)) continue;
      if (!opt_.keep.empty() && opt_.keep[w]) continue;
      if (priority_parts(uint32_t(w), &area_[w], &curv_[w]) < 0) continue;
      is_cand[w] = 1;
    }
  }, 2048);
  double amax = 0, cmax = 0;
  for (uint32_t w = 0; w < nv; ++w)
    if (is_cand[w]) amax = std::max(amax, area_[w]), cmax = std::max(cmax, curv_[w]);
  std::vector<std::pair<double, uint32_t>> order;
  for (uint32_t w = 0; w < nv; ++w)
    if (is_cand[w])
      order.push_back({0.5 * area_[w] / (amax > 0 ? amax : 1) + 0.5 * curv_[w] / (cmax > 0 ? cmax : 1), w});
  std::vector<uint8_t>().swap(is_cand);
  std::sort(order.begin(), order.end());

  size_t removed = 0;
  pending_.clear();
  made_.clear();
  // With a target the round may stop after any commit; it must stop where the priority
  // order stops (a resumed run and one from scratch give the same base), so no deferrals.
  defer_ = target == 0;
  const uint32_t first_face = uint32_t(faces_.size());
  for (size_t next = 0; next < order.size() || !pending_.empty();) {
    if (alive_count_ <= target) break;
    const size_t n = next_batch(order, next);
    ++batches_;
    batched_ += n;
    // Every batch of two or more on the workers. A batch below 1,024 carried points used to
    // stay on this thread, which kept the early rounds (30-40 removals of stars carrying
    // a few points each) on one core: horse's simplification 0.87 -> 0.65 s wall, the same
    // CPU, at 2 threads.
    workers_.parallel_for(n, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) evaluate(batch_[i].u, batch_[i]);
    }, 1);
    for (size_t i = 0; i < n; ++i) {
      if (alive_count_ <= target) break;
      if (batch_[i].target >= 0) {
        const uint32_t f0 = uint32_t(faces_.size());
        commit(batch_[i]);
        made_.push_back({batch_[i].pos, f0, uint32_t(faces_.size()) - f0});
        ++removed;
      } else {
        settled_[batch_[i].u] = 1;  // fails again until something near it changes
      }
    }
  }
  number_faces_in_order(first_face);
  return removed;
}

// The round's new faces renumbered as if created in priority order (the deferrals commit
// some removals later than priority order would). Removals that commute leave the same
// mesh either way, but the face ids would differ, and so would everything that goes by
// face id (the next rounds' area sum, the base mesh's face order). None of the round's
// new faces dies within the round (a vertex of one is next to a removed vertex: stamped).
void Simplifier::number_faces_in_order(uint32_t first) {
  if (std::is_sorted(made_.begin(), made_.end())) return;
  std::sort(made_.begin(), made_.end());
  const uint32_t end = uint32_t(faces_.size());
  std::vector<uint32_t> id(end - first);  // old id - first -> new id
  uint32_t next = first;
  for (const auto& [pos, f0, count] : made_)
    for (uint32_t k = 0; k < count; ++k) id[f0 + k - first] = next++;
  std::vector<Tri> tris(end - first);
  std::vector<std::vector<uint32_t>> pts(end - first);
  for (uint32_t f = first; f < end; ++f) {
    tris[id[f - first] - first] = faces_[f];
    pts[id[f - first] - first] = std::move(face_pts_[f]);
  }
  for (uint32_t f = first; f < end; ++f) {
    faces_[f] = tris[f - first];
    face_pts_[f] = std::move(pts[f - first]);
    for (uint32_t p : face_pts_[f]) pt_face_[p] = f;
  }
  // Each corner's list once (an entry renamed in place must not be renamed again).
  if (++claim_id_ == 0) {
    std::fill(claim_.begin(), claim_.end(), 0);
    claim_id_ = 1;
  }
  for (uint32_t f = first; f < end; ++f)
    for (uint32_t w : faces_[f]) {
      if (claim_[w] == claim_id_) continue;
      claim_[w] = claim_id_;
      for (uint32_t& g : vf_[w])
        if (g >= first) g = id[g - first];
    }
}

// w's closed 1-ring meets one claimed by the batch (a member's or a deferred candidate's).
bool Simplifier::claimed(uint32_t w) const {
  if (claim_[w] == claim_id_) return true;
  for (uint32_t f : vf_[w])
    for (uint32_t x : faces_[f])
      if (claim_[x] == claim_id_) return true;
  return false;
}

// The next batch: candidates still eligible from pending_ (deferred before, in priority
// order), then from order[next...], each a batch member if its closed 1-ring meets no
// earlier one's (a batch member's or a deferred candidate's) and deferred if it does (also
// when it is settled: an earlier commit may unsettle it). Stops at kMaxBatch members or
// kMaxDeferred deferrals; pending_ becomes the deferred candidates and the pending ones not
// looked at. Sets batch_[0..n) with their probe ids.
size_t Simplifier::next_batch(const std::vector<std::pair<double, uint32_t>>& order, size_t& next) {
  if (batch_.size() < kMaxBatch) batch_.resize(kMaxBatch);
  if (next_probe_ > UINT32_MAX - kProbeStride * (kMaxBatch + 1)) {
    for (Probe& q : probe_) q.stamp = 0;
    next_probe_ = 1;
  }
  if (++claim_id_ == 0) {
    std::fill(claim_.begin(), claim_.end(), 0);
    claim_id_ = 1;
  }
  auto claim = [&](uint32_t w) {
    claim_[w] = claim_id_;
    for (uint32_t f : vf_[w])
      for (uint32_t x : faces_[f]) claim_[x] = claim_id_;
  };
  deferred_.clear();
  size_t n = 0, p = 0;
  while (n < kMaxBatch && deferred_.size() < kMaxDeferred) {
    uint32_t pos;
    const bool from_pending = p < pending_.size();
    if (from_pending) {
      pos = pending_[p++];
    } else if (next < order.size()) {
      pos = uint32_t(next++);
    } else {
      break;
    }
    const uint32_t w = order[pos].second;
    // A stamp or a removal stays for the round: skipping is safe whatever the batch does.
    if (stamp_[w] == round_ || !vertex_alive_[w]) continue;
    if (claimed(w)) {
      if (!defer_) {
        if (from_pending) --p; else --next;  // looked at again first by the next batch
        break;
      }
      deferred_.push_back(pos);
      claim(w);
      continue;
    }
    if (settled_[w]) continue;
    claim(w);
    batch_[n].u = w;
    batch_[n].pos = pos;
    batch_[n].probe = next_probe_;
    next_probe_ += kProbeStride;
    ++n;
  }
  deferred_.insert(deferred_.end(), pending_.begin() + p, pending_.end());
  pending_.swap(deferred_);
  return n;
}

void Simplifier::save(SimplifyCheckpoints::State& st) const {
  st.alive = alive_count_;
  st.round = round_;
  st.faces = faces_.size();
  // Exact sizes: a state lives through the rest of the simplification, growth slack would
  // be held with it.
  size_t nf = 0, np = 0, nvf = 0;
  for (uint32_t f = 0; f < faces_.size(); ++f)
    if (face_alive_[f]) ++nf, np += face_pts_[f].size();
  for (const auto& fs : vf_) nvf += fs.size();
  st.face_ids.clear();
  st.face_ids.reserve(nf);
  st.face_tris.clear();
  st.face_tris.reserve(nf);
  st.pts_start.assign(1, 0);
  st.pts_start.reserve(nf + 1);
  st.pts.clear();
  st.pts.reserve(np);
  for (uint32_t f = 0; f < faces_.size(); ++f)
    if (face_alive_[f]) {
      st.face_ids.push_back(f);
      st.face_tris.push_back(faces_[f]);
      st.pts.insert(st.pts.end(), face_pts_[f].begin(), face_pts_[f].end());
      st.pts_start.push_back(uint32_t(st.pts.size()));
    }
  st.vf_start.assign(1, 0);
  st.vf_start.reserve(vf_.size() + 1);
  st.vf.clear();
  st.vf.reserve(nvf);
  for (const auto& fs : vf_) {
    st.vf.insert(st.vf.end(), fs.begin(), fs.end());
    st.vf_start.push_back(uint32_t(st.vf.size()));
  }
  st.pt_face = pt_face_;
  st.stamp = stamp_;
  st.pt_bary = pt_bary_;
  st.vertex_alive = vertex_alive_;
  st.settled = settled_;
  st.features = features_;
}

// Dead faces keep no corners (nothing reads them: every face reached through vf_ or a
// carried point is alive) and no points.
void Simplifier::restore(const SimplifyCheckpoints::State& st) {
  alive_count_ = st.alive;
  round_ = st.round;
  faces_.assign(st.faces, Tri{0, 0, 0});
  face_alive_.assign(st.faces, 0);
  face_pts_.assign(st.faces, {});
  for (size_t i = 0; i < st.face_ids.size(); ++i) {
    const uint32_t f = st.face_ids[i];
    faces_[f] = st.face_tris[i];
    face_alive_[f] = 1;
    face_pts_[f].assign(st.pts.begin() + st.pts_start[i], st.pts.begin() + st.pts_start[i + 1]);
  }
  for (size_t w = 0; w < vf_.size(); ++w) vf_[w].assign(st.vf.begin() + st.vf_start[w], st.vf.begin() + st.vf_start[w + 1]);
  pt_face_ = st.pt_face;
  stamp_ = st.stamp;
  pt_bary_ = st.pt_bary;
  vertex_alive_ = st.vertex_alive;
  settled_ = st.settled;
  features_ = st.features;
}

bool Simplifier::run(SimplifyResult& out, std::string& error) {
  const size_t nv = in_.positions.size(), nt = in_.triangles.size();
  if (nv == 0 || nt == 0) {
    error = "empty mesh";
    return false;
  }
  faces_ = in_.triangles;
  faces_.reserve(nt * 3);
  face_alive_.assign(nt, 1);
  face_pts_.resize(nt);
  vf_.assign(nv, {});
  for (uint32_t f = 0; f < nt; ++f)
    for (uint32_t w : in_.triangles[f]) vf_[w].push_back(f);
  pt_face_.assign(nv, kNone);
  pt_bary_.assign(nv, {1, 0, 0});
  vertex_alive_.assign(nv, 0);
  stamp_.assign(nv, UINT32_MAX);
  settled_.assign(nv, 0);
  for (uint32_t w = 0; w < nv; ++w)
    if (!vf_[w].empty()) {
      vertex_alive_[w] = 1;
      ++alive_count_;
    }
  detect_features();
  corner_start_.assign(nv + 1, 0);
  for (const Tri& t : in_.triangles)
    for (uint32_t w : t) ++corner_start_[w + 1];
  for (size_t i = 0; i < nv; ++i) corner_start_[i + 1] += corner_start_[i];
  corners_.resize(nt * 3);
  {
    std::vector<uint32_t> fill(corner_start_.begin(), corner_start_.end() - 1);
    for (const Tri& t : in_.triangles)
      for (uint32_t w : t) corners_[fill[w]++] = t;
  }
  probe_.assign(nv, Probe{});

  // Constrained input vertices (boundary or feature): fixed by the later smoothing.
  out.constrained.assign(nv, 0);
  {
    Ring r;
    for (uint32_t w = 0; w < nv; ++w) {
      if (!vertex_alive_[w]) continue;
      if (!ring_of(w, r)) {
        error = "non-manifold vertex " + std::to_string(w) + " (its faces form several fans)";
        return false;
      }
      if (r.open) out.constrained[w] = 1;
      for (uint32_t x : r.n)
        if (features_.count(undirected_edge_key(w, x))) out.constrained[w] = 1;
    }
  }
  out.feature_edges = features_.size();
  vnormal_.assign(nv, Vec3{});
  for (const Tri& t : in_.triangles) {
    const Vec3 n = face_normal(t[0], t[1], t[2]);
    for (uint32_t w : t) vnormal_[w] += n;
  }
  free_normal_.assign(nv, 0);
  for (uint32_t w = 0; w < nv; ++w) {
    const double l = norm(vnormal_[w]);
    if (l > 0) vnormal_[w] = vnormal_[w] / l;
    free_normal_[w] = l > 0 && !out.constrained[w];
  }

  const size_t target = opt_.target_vertices > 0 ? size_t(opt_.target_vertices) : 0;
  area_.assign(nv, 0);
  curv_.assign(nv, 0);
  claim_.assign(nv, 0);
  SimplifyCheckpoints* cp = opt_.keep.empty() ? opt_.checkpoints : nullptr;
  const bool record = cp && target == 0;
  if (record) {
    cp->states.clear();
    cp->vertices = nv;
    cp->triangles = nt;
    cp->options = opt_;
    cp->options.checkpoints = nullptr;
  }
  round_ = 0;
  if (cp && target > 0 && cp->vertices == nv && cp->triangles == nt && cp->options.same_rounds(opt_)) {
    const SimplifyCheckpoints::State* from = nullptr;
    for (const auto& st : cp->states)
      if (st.alive >= target) from = &st;
    if (from) {
      restore(*from);
      out.resumed_round = int(round_);
      if (opt_.verbose) std::fprintf(stderr, "maps: resuming at round %u, %zu vertices left\n", round_, alive_count_);
    }
  }
  for (; alive_count_ > target; ++round_) {
    if (record && alive_count_ <= nv / 4 &&
        (cp->states.empty() || double(alive_count_) * SimplifyCheckpoints::kRungRatio <= double(cp->states.back().alive))) {
      if (cp->states.size() == SimplifyCheckpoints::kRungs) cp->states.erase(cp->states.begin());
      cp->states.emplace_back();
      save(cp->states.back());
    }
    batches_ = batched_ = 0;
    const size_t removed = simplify_round(target);
    if (opt_.verbose)
      std::fprintf(stderr, "maps: round %u removed %zu, %zu vertices left (%.1f evaluations per batch)\n", round_,
                   removed, alive_count_, batches_ ? double(batched_) / double(batches_) : 0.0);
    if (removed == 0) break;
  }
  out.rounds = int(round_);
  if (record && cp->min_target_ratio > 0) {
    const double least = cp->min_target_ratio * double(alive_count_);
    size_t keep = 0;
    while (keep < cp->states.size() && double(cp->states[keep].alive) >= least) ++keep;
    cp->states.erase(cp->states.begin() + keep, cp->states.end());
    if (cp->states.size() > 2) cp->states.erase(cp->states.begin(), cp->states.end() - 2);
  }

  // Extract the base mesh.
  std::vector<uint32_t> base_index(nv, kNone);
  out.base = Mesh{};
  out.origin.clear();
  for (uint32_t w = 0; w < nv; ++w)
    if (vertex_alive_[w]) {
      base_index[w] = uint32_t(out.origin.size());
      out.origin.push_back(w);
      out.base.positions.push_back(in_.positions[w]);
    }
  std::vector<uint32_t> face_index(faces_.size(), kNone);
  for (uint32_t f = 0; f < faces_.size(); ++f)
    if (face_alive_[f]) {
      face_index[f] = uint32_t(out.base.triangles.size());
      const Tri& t = faces_[f];
      out.base.triangles.push_back({base_index[t[0]], base_index[t[1]], base_index[t[2]]});
    }
  out.params.assign(nv, ParamPoint{});
  for (uint32_t w = 0; w < nv; ++w) {
    ParamPoint& p = out.params[w];
    if (vertex_alive_[w]) {
      const uint32_t f = vf_[w][0];
      const Tri& t = faces_[f];
      p.face = face_index[f];
      p.b = {t[0] == w ? 1.0 : 0.0, t[1] == w ? 1.0 : 0.0, t[2] == w ? 1.0 : 0.0};
    } else if (pt_face_[w] != kNone) {
      p.face = face_index[pt_face_[w]];
      p.b = pt_bary_[w];
    } else {
      p.face = kNone;  // unreferenced input vertex
    }
  }
  out.base_feature_edges.clear();
  for (uint64_t k : features_)
    out.base_feature_edges.push_back({base_index[uint32_t(k >> 32)], base_index[uint32_t(k & 0xffffffffu)]});
  // Sorted: the set's iteration order follows its insertion history, which the deferred
  // commits change (the edges themselves do not).
  std::sort(out.base_feature_edges.begin(), out.base_feature_edges.end());
  return true;
}

}  // namespace

void SimplifyCheckpoints::keep_for(size_t target) {
  size_t keep = states.size();
  for (size_t i = 0; i < states.size(); ++i)
    if (states[i].alive >= target) keep = i;
  if (keep == states.size()) {
    states.clear();
    return;
  }
  State st = std::move(states[keep]);
  states.clear();
  states.push_back(std::move(st));
}

size_t SimplifyCheckpoints::bytes() const {
  size_t b = 0;
  for (const State& st : states)
    b += 4 * (st.face_ids.size() + st.pts_start.size() + st.pts.size() + st.vf_start.size() + st.vf.size() +
              st.pt_face.size() + st.stamp.size()) +
         12 * st.face_tris.size() + 24 * st.pt_bary.size() + st.vertex_alive.size() + st.settled.size() +
         16 * st.features.size();
  return b;
}

bool maps_simplify(const Mesh& input, const SimplifyOptions& opt, SimplifyResult& out, std::string& error) {
  Simplifier s(input, opt);
  return s.run(out, error);
}

}  // namespace nmsh
