#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/reconstruct.h"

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
// The third corner of the triangle across `edge` from triangle f; kNoFace on a boundary.
uint32_t corner_across(const LevelTopology& topo, uint32_t f, uint32_t edge) {
  const auto ef = topo.edge_faces[edge];
  const uint32_t g = ef[0] == f ? ef[1] : ef[0];
  if (g == kNoFace) return kNoFace;
  const Tri& t = topo.triangles[g];
  const auto ev = topo.edge_vertices[edge];
  for (int k = 0; k < 3; ++k)
    if (t[k] != ev[0] && t[k] != ev[1]) return t[k];
  return kNoFace;
}

// Normal component of the butterfly stencil's correction to the midpoint of edge e:
// (c + d) / 8 - (w0 + w1 + w2 + w3) / 16, with c, d the corners opposite e and w the
// corners across the other edges of its two triangles; 0 where one is missing.
double butterfly_offset(const LevelTopology& topo, const std::vector<Vec3>& P, uint32_t e, const Vec3& n) {
  const uint32_t faces[2] = {topo.edge_faces[e][0], topo.edge_faces[e][1]};
  if (faces[1] == kNoFace) return 0;
  uint32_t opposite[2] = {0, 0}, wing[4] = {0, 0, 0, 0};
  for (int s = 0; s < 2; ++s) {
    const Tri& t = topo.triangles[faces[s]];
    int j = 0;
    for (int k = 0; k < 3; ++k) {
      const uint32_t edge = topo.face_edges[faces[s]][k];
      if (edge == e) {
        opposite[s] = t[(k + 2) % 3];
        continue;
      }
      const uint32_t w = corner_across(topo, faces[s], edge);
      if (w == kNoFace) return 0;
      wing[2 * s + j++] = w;
    }
  }
  const Vec3 c = (P[opposite[0]] + P[opposite[1]]) * 0.125 - (P[wing[0]] + P[wing[1]] + P[wing[2]] + P[wing[3]]) * 0.0625;
  return dot(c, n);
}
}  // namespace

void predict_odd(const LevelTopology& topo, const std::vector<Vec3>& P, OddPredictor predictor, OddPrediction* pred) {
  const uint32_t E = topo.edge_count();
  pred->point.resize(E);
  pred->normal.resize(E);
  pred->tangent.resize(E);
  for (uint32_t e = 0; e < E; ++e) {
    const Vec3& a = P[topo.edge_vertices[e][0]];
    const Vec3& b = P[topo.edge_vertices[e][1]];
    pred->point[e] = (a + b) * 0.5;
    const uint32_t f0 = topo.edge_faces[e][0], f1 = topo.edge_faces[e][1];
    const Vec3 zero{0, 0, 0};
    Vec3 n0 = f0 == kNoFace ? zero : normalized_or(tri_cross(P, topo.triangles[f0]), zero);
    Vec3 n1 = f1 == kNoFace ? zero : normalized_or(tri_cross(P, topo.triangles[f1]), zero);
    const Vec3 n = normalized_or(n0 + n1, kZAxis);
    pred->normal[e] = n;
    const Vec3 d = b - a;
    pred->tangent[e] = normalized_or(d - n * dot(d, n), even_tangent(n));
  }
  pred->offset.assign(E, 0.0);
  if (predictor == OddPredictor::Butterfly)
    for (uint32_t e = 0; e < E; ++e) pred->offset[e] = butterfly_offset(topo, P, e, pred->normal[e]);
}

Vec3 even_tangent(const Vec3& n) {
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  Vec3 axis{1, 0, 0};
  if (ay < ax && ay <= az) axis = {0, 1, 0};
  else if (az < ax && az < ay) axis = {0, 0, 1};
  return normalized_or(cross(n, axis), Vec3{1, 0, 0});
}

void apply_level(const LevelTopology& coarse, const LevelGeometry& cg, const OddPrediction& pred,
                 const QuantizedLevel& q, LevelGeometry* fine) {
  const uint32_t V = coarse.vertex_count, E = coarse.edge_count();
  const double s = q.params.step, ts = q.params.tangent_step;
  fine->positions.resize(size_t(V) + E);
  fine->normals.resize(size_t(V) + E);
  for (uint32_t i = 0; i < V; ++i) {
    Vec3 p = cg.positions[i];
    const Vec3& n = cg.normals[i];
    if (q.params.even == EvenUpdate::Scalar) {
      const double d = static_cast<double>(q.even_scalar[i]) * s;
      p = p + n * d;
    } else if (q.params.even == EvenUpdate::Vector) {
      const IVec3& c = q.even_vector[i];
      const Vec3 t = even_tangent(n);
      const Vec3 u = cross(n, t);
      const double dn = static_cast<double>(c[0]) * s;
      const double dt = static_cast<double>(c[1]) * ts;
      const double du = static_cast<double>(c[2]) * ts;
      p = p + n * dn + t * dt + u * du;
    }
    fine->positions[i] = p;
    fine->normals[i] = n;
  }
  for (uint32_t e = 0; e < E; ++e) {
    const Vec3& n = pred.normal[e];
    Vec3 p = pred.point[e];
    if (q.non_normal[e]) {
      const IVec3& c = q.odd_vector[e];
      const Vec3& t = pred.tangent[e];
      const Vec3 u = cross(n, t);
      const double dn = pred.offset[e] + static_cast<double>(c[0]) * s;
      const double dt = static_cast<double>(c[1]) * ts;
      const double du = static_cast<double>(c[2]) * ts;
      p = p + n * dn + t * dt + u * du;
    } else {
      const double d = pred.offset[e] + static_cast<double>(q.odd_scalar[e]) * s;
      p = p + n * d;
    }
    fine->positions[V + e] = p;
    fine->normals[V + e] = n;
  }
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
