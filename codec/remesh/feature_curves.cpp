#include "codec/remesh/feature_curves.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "codec/mesh/topology.h"

namespace nmsh {

namespace {
// A barycentric this small puts a surface point on the face's edge.
constexpr double kOnEdge = 1e-9;
}  // namespace

FeatureCurves::FeatureCurves(const Mesh& m, double crease_angle_deg)
    : mesh_(m), edge_of_half_(3 * m.triangles.size(), kNone), vertex_degree_(m.positions.size(), 0),
      vertex_edges_(m.positions.size(), {kNone, kNone}) {
  const double cos_max = std::cos(crease_angle_deg * std::numbers::pi / 180);
  auto normal = [&](uint32_t t) {
    const Tri& f = m.triangles[t];
    return cross(m.positions[f[1]] - m.positions[f[0]], m.positions[f[2]] - m.positions[f[0]]);
  };
  auto sharp = [&](uint32_t h0, uint32_t h1) {
    if (crease_angle_deg <= 0) return false;
    const Vec3 n0 = normal(h0 / 3), n1 = normal(h1 / 3);
    const double len = norm(n0) * norm(n1);
    return len > 0 && dot(n0, n1) < cos_max * len;
  };
  EdgeTable table;
  build_edge_table(m, table);
  for (size_t e = 0; e < table.num_edges(); ++e) {
    const uint32_t n = table.faces_of(e), h0 = table.half_edges[table.edge_begin[e]];
    const bool crease = n == 2 && sharp(h0, table.half_edges[table.edge_begin[e] + 1]);
    if (n != 1 && !crease) continue;
    const uint32_t id = uint32_t(half_of_edge_.size());
    half_of_edge_.push_back(h0);
    crease_.push_back(crease);
    for (uint32_t j = 0; j < n; ++j) edge_of_half_[table.half_edges[table.edge_begin[e] + j]] = id;
    for (uint32_t v : {half_edge_from(m, h0), half_edge_to(m, h0)}) {
      if (vertex_degree_[v] < 2) vertex_edges_[v][vertex_degree_[v]] = id;
      if (vertex_degree_[v] < 3) ++vertex_degree_[v];
    }
  }
}

bool FeatureCurves::cross_plane(const SurfacePoint& s, const Vec3& origin, const Vec3& dir, double max_arc,
                                SurfacePoint* hit, Vec3* position) const {
  // The feature edge s lies on: a feature edge opposite its smallest barycentric, or,
  // where s is a corner of its face, a feature edge at that vertex (the face itself may
  // touch the curve only there).
  uint32_t start_edge = kNone, A = 0, B = 0;
  Vec3 start;
  int k = -1;
  for (int j = 0; j < 3; ++j) {
    if (edge_of_half_[3 * s.face + uint32_t(j + 1) % 3] == kNone) continue;
    if (k < 0 || std::abs(s.b[j]) < std::abs(s.b[k])) k = j;
  }
  if (k >= 0 && std::abs(s.b[k]) <= kOnEdge) {
    const uint32_t h = 3 * s.face + uint32_t(k + 1) % 3;
    const double wa = s.b[(k + 1) % 3], wb = s.b[(k + 2) % 3];
    if (!(wa + wb > 0)) return false;
    start_edge = edge_of_half_[h];
    A = half_edge_from(mesh_, h);
    B = half_edge_to(mesh_, h);
    start = (mesh_.positions[A] * wa + mesh_.positions[B] * wb) / (wa + wb);
  } else {
    for (int j = 0; j < 3 && start_edge == kNone; ++j) {
      const uint32_t v = mesh_.triangles[s.face][j];
      if (std::abs(1 - s.b[j]) > kOnEdge || vertex_degree_[v] == 0) continue;
      start_edge = vertex_edges_[v][0];
      A = half_edge_from(mesh_, half_of_edge_[start_edge]);
      B = half_edge_to(mesh_, half_of_edge_[start_edge]);
      start = mesh_.positions[v];
    }
    if (start_edge == kNone) return false;
  }
  auto g = [&](const Vec3& x) { return dot(x - origin, dir); };

  // Walks from `start` towards `next` (a ragged scan boundary need not approach the plane
  // at every step), through vertices where the curve goes on, within max_arc; the arc
  // length to the crossing, or a negative value when there is none.
  auto walk = [&](uint32_t next, SurfacePoint* w_hit, Vec3* w_at) {
    uint32_t edge = start_edge;
    Vec3 at = start;
    double g_at = g(at), arc = 0;
    for (size_t steps = 0; steps <= half_of_edge_.size(); ++steps) {  // a curve has no more edges
      const Vec3& p = mesh_.positions[next];
      const double g_next = g(p);
      if (g_at == 0 || g_next == 0 || (g_next < 0) != (g_at < 0)) {
        // The crossing is on this segment, at the fraction mu from `at` to `next`, given
        // as barycentrics of the feature edge's face.
        const double mu = g_at == 0 ? 0.0 : g_at / (g_at - g_next);
        const Vec3 x = at + (p - at) * mu;
        const uint32_t he = half_of_edge_[edge], t = he / 3, i = he % 3;
        const Vec3 &P0 = mesh_.positions[mesh_.triangles[t][i]], d = mesh_.positions[mesh_.triangles[t][(i + 1) % 3]] - P0;
        const double len2 = dot(d, d);
        const double lambda = len2 > 0 ? std::clamp(dot(x - P0, d) / len2, 0.0, 1.0) : 0.0;
        w_hit->face = t;
        w_hit->b = {0, 0, 0};
        w_hit->b[i] = 1 - lambda;
        w_hit->b[(i + 1) % 3] = lambda;
        *w_at = P0 + d * lambda;
        return arc + norm(x - at);
      }
      arc += norm(p - at);
      if (arc > max_arc || vertex_degree_[next] != 2) return -1.0;
      // Go on along the curve's other edge at `next`.
      edge = vertex_edges_[next][0] == edge ? vertex_edges_[next][1] : vertex_edges_[next][0];
      const uint32_t he = half_of_edge_[edge];
      const uint32_t a = half_edge_from(mesh_, he), b = half_edge_to(mesh_, he);
      at = p;
      g_at = g_next;
      next = a == next ? b : a;
    }
    return -1.0;
  };
  SurfacePoint hb;
  Vec3 pb;
  const double arc_a = walk(A, hit, position), arc_b = walk(B, &hb, &pb);
  if (arc_b >= 0 && (arc_a < 0 || arc_b < arc_a)) {
    *hit = hb;
    *position = pb;
    return true;
  }
  return arc_a >= 0;
}

}  // namespace nmsh
