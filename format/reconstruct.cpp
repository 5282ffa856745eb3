#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/reconstruct.h"

#include <algorithm>

namespace nmsh {

namespace {
const Vec3 kZAxis{0, 0, 1};

Vec3 tri_cross(const std::vector<Vec3>& P, const Tri& t) {
  return cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]);
}
}  // namespace

void reconstruct_base(const QuantizedBase& base, const LevelTopology& topo, LevelGeometry* geom) {
  const size_t V = base.grid.size();
  geom->positions.resize(V);
  for (size_t i = 0; i < V; ++i) {
    const IVec3& g = base.grid[i];
    geom->positions[i] = {base.origin.x + static_cast<double>(g[0]) * base.step,
                          base.origin.y + static_cast<double>(g[1]) * base.step,
                          base.origin.z + static_cast<double>(g[2]) * base.step};
  }
  std::vector<Vec3> sum(V, Vec3{0, 0, 0});
  for (const Tri& t : topo.triangles) {
    const Vec3 c = tri_cross(geom->positions, t);
    for (int k = 0; k < 3; ++k) sum[t[k]] += c;
  }
  geom->normals.resize(V);
  for (size_t i = 0; i < V; ++i) geom->normals[i] = normalized_or(sum[i], kZAxis);
}

namespace {
// Fills pred->opposite: the corner opposite each edge in its first and second triangle.
void opposite_corners(const LevelTopology& topo, OddPrediction* pred) {
  const uint32_t E = topo.edge_count();
  const size_t F = topo.triangles.size();
  pred->opposite.assign(E, {kNoFace, kNoFace});
  for (size_t t = 0; t < F; ++t) {
    const Tri& tri = topo.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t edge = topo.face_edges[t][k];
      pred->opposite[edge][topo.edge_faces[edge][0] == t ? 0 : 1] = tri[(k + 2) % 3];
    }
  }
}

// Normal component of the butterfly stencil's correction to the midpoint of edge e:
// (c + d) / 8 - (w0 + w1 + w2 + w3) / 16, with c, d the corners opposite e and w the
// corners across the other edges of its two triangles; 0 where one is missing.
double butterfly_offset(const LevelTopology& topo, const std::vector<std::array<uint32_t, 2>>& opposite,
                        const Vec3* P, uint32_t e, const Vec3& n) {
  const uint32_t faces[2] = {topo.edge_faces[e][0], topo.edge_faces[e][1]};
  if (faces[1] == kNoFace) return 0;
  uint32_t wing[4] = {0, 0, 0, 0};
  for (int s = 0; s < 2; ++s) {
    int j = 0;
    for (int k = 0; k < 3; ++k) {
      const uint32_t edge = topo.face_edges[faces[s]][k];
      if (edge == e) continue;
      // The corner across `edge`: opposite it in its triangle other than faces[s].
      const uint32_t w = opposite[edge][topo.edge_faces[edge][0] == faces[s] ? 1 : 0];
      if (w == kNoFace) return 0;
      wing[2 * s + j++] = w;
    }
  }
  const Vec3 c = (P[opposite[e][0]] + P[opposite[e][1]]) * 0.125 - (P[wing[0]] + P[wing[1]] + P[wing[2]] + P[wing[3]]) * 0.0625;
  return dot(c, n);
}

// Unit tangent of the edge frame: normalized_or(d - n (d.n), even_tangent(n)) for the
// edge direction d, with the fallback evaluated only when taken (a unit vector is never
// zero, so a zero result means normalized_or fell back).
Vec3 edge_tangent(const Vec3& d, const Vec3& n) {
  const Vec3 zero{0, 0, 0};
  const Vec3 u = normalized_or(d - n * dot(d, n), zero);
  return u == zero ? even_tangent(n) : u;
}
}  // namespace

void predict_odd(const LevelTopology& topo, const std::vector<Vec3>& positions, OddPredictor predictor,
                 OddPrediction* pred, bool frames) {
  const uint32_t E = topo.edge_count();
  const size_t F = topo.triangles.size();
  const Vec3* P = positions.data();
  const Vec3 zero{0, 0, 0};
  // Each triangle's unit normal once (every edge uses the normals of its two triangles).
  pred->face_normal.resize(F);
  for (size_t t = 0; t < F; ++t) pred->face_normal[t] = normalized_or(tri_cross(positions, topo.triangles[t]), zero);
  const bool butterfly = predictor == OddPredictor::Butterfly;
  if (butterfly) opposite_corners(topo, pred);
  pred->normal.resize(E);
  pred->offset.resize(E);
  for (uint32_t e = 0; e < E; ++e) {
    const uint32_t f0 = topo.edge_faces[e][0], f1 = topo.edge_faces[e][1];
    const Vec3 n0 = f0 == kNoFace ? zero : pred->face_normal[f0];
    const Vec3 n1 = f1 == kNoFace ? zero : pred->face_normal[f1];
    const Vec3 n = normalized_or(n0 + n1, kZAxis);
    pred->normal[e] = n;
    pred->offset[e] = butterfly ? butterfly_offset(topo, pred->opposite, P, e, n) : 0.0;
  }
  pred->frames = frames;
  if (!frames) {
    pred->point.clear();
    pred->tangent.clear();
    return;
  }
  pred->point.resize(E);
  pred->tangent.resize(E);
  for (uint32_t e = 0; e < E; ++e) {
    const Vec3& a = P[topo.edge_vertices[e][0]];
    const Vec3& b = P[topo.edge_vertices[e][1]];
    pred->point[e] = (a + b) * 0.5;
    pred->tangent[e] = edge_tangent(b - a, pred->normal[e]);
  }
}

Vec3 even_tangent(const Vec3& n) {
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  Vec3 axis{1, 0, 0};
  if (ay < ax && ay <= az) axis = {0, 1, 0};
  else if (az < ax && az < ay) axis = {0, 0, 1};
  return normalized_or(cross(n, axis), Vec3{1, 0, 0});
}

void apply_level(const LevelTopology& coarse, const LevelGeometry& cg, const OddPrediction& pred,
                 const QuantizedLevel& q, LevelGeometry* fine, bool fine_normals) {
  const uint32_t V = coarse.vertex_count, E = coarse.edge_count();
  const double s = q.params.step, ts = q.params.tangent_step;
  fine->positions.resize(size_t(V) + E);
  Vec3* out = fine->positions.data();
  const Vec3* P = cg.positions.data();
  const Vec3* N = cg.normals.data();
  if (q.params.even == EvenUpdate::None) {
    std::copy(P, P + V, out);
  } else if (q.params.even == EvenUpdate::Scalar) {
    for (uint32_t i = 0; i < V; ++i) {
      const double d = static_cast<double>(q.even_scalar[i]) * s;
      out[i] = P[i] + N[i] * d;
    }
  } else {
    for (uint32_t i = 0; i < V; ++i) {
      const Vec3& n = N[i];
      const IVec3& c = q.even_vector[i];
      const Vec3 t = even_tangent(n);
      const Vec3 u = cross(n, t);
      const double dn = static_cast<double>(c[0]) * s;
      const double dt = static_cast<double>(c[1]) * ts;
      const double du = static_cast<double>(c[2]) * ts;
      out[i] = P[i] + n * dn + t * dt + u * du;
    }
  }
  for (uint32_t e = 0; e < E; ++e) {
    const Vec3& n = pred.normal[e];
    Vec3 p;
    if (pred.frames) {
      p = pred.point[e];
    } else {
      p = (P[coarse.edge_vertices[e][0]] + P[coarse.edge_vertices[e][1]]) * 0.5;
    }
    if (q.non_normal[e]) {
      const IVec3& c = q.odd_vector[e];
      const Vec3 t = pred.frames ? pred.tangent[e]
                                 : edge_tangent(P[coarse.edge_vertices[e][1]] - P[coarse.edge_vertices[e][0]], n);
      const Vec3 u = cross(n, t);
      const double dn = pred.offset[e] + static_cast<double>(c[0]) * s;
      const double dt = static_cast<double>(c[1]) * ts;
      const double du = static_cast<double>(c[2]) * ts;
      p = p + n * dn + t * dt + u * du;
    } else {
      const double d = pred.offset[e] + static_cast<double>(q.odd_scalar[e]) * s;
      p = p + n * d;
    }
    out[V + e] = p;
  }
  if (!fine_normals) {
    fine->normals.clear();
    return;
  }
  fine->normals.resize(size_t(V) + E);
  std::copy(N, N + V, fine->normals.data());
  std::copy(pred.normal.begin(), pred.normal.end(), fine->normals.data() + V);
}

bool reconstruct_pyramid(const QuantizedPyramid& p, std::vector<Mesh>* levels, std::string* error) {
  LevelTopology topo;
  if (!build_base_topology(p.base.triangles, static_cast<uint32_t>(p.base.grid.size()), &topo, error)) return false;
  LevelGeometry geom;
  reconstruct_base(p.base, topo, &geom);
  levels->clear();
  levels->push_back(Mesh{geom.positions, topo.triangles});
  for (const QuantizedLevel& q : p.levels) {
    const uint32_t E = topo.edge_count();
    if (q.non_normal.size() != E || q.odd_scalar.size() != E || q.odd_vector.size() != E ||
        (q.params.even == EvenUpdate::Scalar && q.even_scalar.size() != topo.vertex_count) ||
        (q.params.even == EvenUpdate::Vector && q.even_vector.size() != topo.vertex_count)) {
      *error = "level " + std::to_string(levels->size()) + " has coefficient arrays of the wrong size";
      return false;
    }
    OddPrediction pred;
    predict_odd(topo, geom.positions, q.params.predictor, &pred);
    LevelGeometry fine_geom;
    apply_level(topo, geom, pred, q, &fine_geom);
    LevelTopology fine_topo;
    refine_topology(topo, &fine_topo);
    topo = std::move(fine_topo);
    geom = std::move(fine_geom);
    levels->push_back(Mesh{geom.positions, topo.triangles});
  }
  return true;
}

}  // namespace nmsh
