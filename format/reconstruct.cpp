#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/reconstruct.h"

#include <algorithm>
#include <cfloat>

#include "format/bit_model.h"  // NMSH_HOT_INLINE
#include "format/coefficient_coding.h"  // offset_hint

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
// normalized_or without branches, so that loops over it pipeline (and vectorize where
// the compiler can): the same operations in the same order, the quotient simply
// discarded when the fallback is taken.
NMSH_HOT_INLINE Vec3 unit_or(const Vec3& a, const Vec3& fallback) {
  const double len = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  const bool ok = (len > 1e-300) & (len <= DBL_MAX);
  const Vec3 u{a.x / len, a.y / len, a.z / len};
  return {ok ? u.x : fallback.x, ok ? u.y : fallback.y, ok ? u.z : fallback.z};
}

// Local index (0..2) of edge e in face f.
NMSH_HOT_INLINE uint32_t local_edge(const std::array<uint32_t, 3>& fe, uint32_t e) {
  // Without branches (a search with branches mispredicted on every third edge): e is
  // one of the three, so at most one of the two tests holds.
  return uint32_t(fe[1] == e) | uint32_t(fe[2] == e) << 1;
}

// Fills pred->across (per face corner-edge 3t+k: the corner opposite edge k of t in the
// other triangle of that edge, kNoFace on a boundary) and pred->edge_local (the local
// indices of edge e in its first and second triangle, packed k0 | k1 << 2). One pass
// over the edges; the butterfly then reads its stencil from the two triangles' rows.
NMSH_OUT_OF_LINE void corner_tables(const TopologyView& topo, OddPrediction* pred) {
  const uint32_t E = topo.edge_count;
  const size_t F = topo.triangle_count;
  uint32_t* across = pred->across.get(3 * F);
  uint8_t* local = pred->edge_local.get(E);
  const uint32_t* T = F ? topo.triangles[0].data() : nullptr;
  const auto* EF = topo.edge_faces;
  const auto* FE = topo.face_edges;
  static constexpr uint32_t kPrev[3] = {2, 0, 1};
  for (uint32_t e = 0; e < E; ++e) {
    const uint32_t f0 = EF[e][0], f1 = EF[e][1];
    const uint32_t k0 = local_edge(FE[f0], e);
    if (f1 == kNoFace) {
      across[3 * size_t(f0) + k0] = kNoFace;
      local[e] = uint8_t(k0);
      continue;
    }
    const uint32_t k1 = local_edge(FE[f1], e);
    across[3 * size_t(f0) + k0] = T[3 * size_t(f1) + kPrev[k1]];
    across[3 * size_t(f1) + k1] = T[3 * size_t(f0) + kPrev[k0]];
    local[e] = uint8_t(k0 | k1 << 2);
  }
}

// Normal component of the butterfly stencil's correction to the midpoint of edge e:
// (c + d) / 8 - (w0 + w1 + w2 + w3) / 16, with c, d the corners opposite e and w the
// corners across the other edges of its two triangles (those of the first triangle in
// its edge order, then those of the second); 0 where one is missing.
NMSH_HOT_INLINE double butterfly_offset(const uint32_t* T, const uint32_t* across, const Vec3* P, uint32_t f0,
                                        uint32_t f1, uint32_t local, const Vec3& n) {
  // For local edge k of a triangle: the corner opposite it and the other two edges in order.
  static constexpr uint8_t kOpp[3] = {2, 0, 1}, kOther[3][2] = {{1, 2}, {0, 2}, {0, 1}};
  const uint32_t k0 = local & 3, k1 = local >> 2;
  const uint32_t* a0 = across + 3 * size_t(f0);
  const uint32_t* a1 = across + 3 * size_t(f1);
  const uint32_t w0 = a0[kOther[k0][0]], w1 = a0[kOther[k0][1]], w2 = a1[kOther[k1][0]], w3 = a1[kOther[k1][1]];
  if ((w0 == kNoFace) | (w1 == kNoFace) | (w2 == kNoFace) | (w3 == kNoFace)) return 0;
  const uint32_t c = T[3 * size_t(f0) + kOpp[k0]], d = T[3 * size_t(f1) + kOpp[k1]];
  const Vec3 v = (P[c] + P[d]) * 0.125 - (P[w0] + P[w1] + P[w2] + P[w3]) * 0.0625;
  return dot(v, n);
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
                 OddPrediction* pred, bool frames, const double* hint_step) {
  const uint32_t E = topo.edge_count();
  resize_for_overwrite(pred->normal, E);
  resize_for_overwrite(pred->offset, E);
  uint32_t* hint = hint_step ? pred->hint.get(E) : nullptr;
  predict_odd(view_of(topo), positions.data(), predictor, pred->normal.data(), pred->offset.data(), hint,
              hint_step ? *hint_step : 0, pred);
  pred->frames = frames;
  if (!frames) {
    pred->point.clear();
    pred->tangent.clear();
    return;
  }
  const Vec3* P = positions.data();
  pred->point.resize(E);
  pred->tangent.resize(E);
  for (uint32_t e = 0; e < E; ++e) {
    const Vec3& a = P[topo.edge_vertices[e][0]];
    const Vec3& b = P[topo.edge_vertices[e][1]];
    pred->point[e] = (a + b) * 0.5;
    pred->tangent[e] = edge_tangent(b - a, pred->normal[e]);
  }
}

void face_normals(const TopologyView& topo, const Vec3* P, Vec3* FN, size_t begin, size_t end) {
  const Tri* T = topo.triangles;
  const Vec3 zero{0, 0, 0};
  for (size_t t = begin; t < end; ++t) FN[t] = unit_or(cross(P[T[t][1]] - P[T[t][0]], P[T[t][2]] - P[T[t][0]]), zero);
}

void predict_edges(const TopologyView& topo, const Vec3* P, OddPredictor predictor, const Vec3* FN,
                   const uint32_t* across, const uint8_t* edge_local, Vec3* normal, double* offset, uint32_t* hint,
                   double step, uint32_t begin, uint32_t end) {
  const Vec3 zero{0, 0, 0};
  const auto* EF = topo.edge_faces;
  // The context hints ride along the loop that makes the offsets (the same arithmetic
  // as coding::offset_hints).
  if (hint && !(step > 0)) {
    std::fill(hint + begin, hint + end, 0u);
    hint = nullptr;
  }
  if (predictor == OddPredictor::Butterfly) {
    const uint32_t* T = topo.triangle_count ? topo.triangles[0].data() : nullptr;
    const uint8_t* local = edge_local;
    for (uint32_t e = begin; e < end; ++e) {
      const uint32_t f0 = EF[e][0], f1 = EF[e][1];
      if (f1 == kNoFace) {  // boundary: the one triangle's normal (n0 + 0), no correction
        normal[e] = unit_or(FN[f0] + zero, kZAxis);
        offset[e] = 0.0;
        if (hint) hint[e] = 0;  // offset_hint(0, step)
        continue;
      }
      const Vec3 n = unit_or(FN[f0] + FN[f1], kZAxis);
      normal[e] = n;
      const double o = butterfly_offset(T, across, P, f0, f1, local[e], n);
      offset[e] = o;
      if (hint) hint[e] = coding::offset_hint(o, step);
    }
  } else {
    for (uint32_t e = begin; e < end; ++e) {
      const uint32_t f0 = EF[e][0], f1 = EF[e][1];
      const Vec3 n0 = f0 == kNoFace ? zero : FN[f0];
      const Vec3 n1 = f1 == kNoFace ? zero : FN[f1];
      normal[e] = unit_or(n0 + n1, kZAxis);
      offset[e] = 0.0;
    }
    if (hint) std::fill(hint + begin, hint + end, coding::offset_hint(0.0, step));
  }
}

void prediction_corner_tables(const TopologyView& topo, OddPrediction* scratch, const uint32_t** across,
                              const uint8_t** edge_local) {
  if (*across && *edge_local) return;
  corner_tables(topo, scratch);
  *across = scratch->across.data();
  *edge_local = scratch->edge_local.data();
}

void predict_odd(const TopologyView& topo, const Vec3* P, OddPredictor predictor, Vec3* normal, double* offset,
                 uint32_t* hint, double step, OddPrediction* scratch, const uint32_t* across,
                 const uint8_t* edge_local) {
  const size_t F = topo.triangle_count;
  // Each triangle's unit normal once (every edge uses the normals of its two triangles).
  Vec3* FN = scratch->face_normal.get(F);
  face_normals(topo, P, FN, 0, F);
  if (predictor == OddPredictor::Butterfly) prediction_corner_tables(topo, scratch, &across, &edge_local);
  predict_edges(topo, P, predictor, FN, across, edge_local, normal, offset, hint, step, 0, topo.edge_count);
}

Vec3 even_tangent(const Vec3& n) {
  const double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  Vec3 axis{1, 0, 0};
  if (ay < ax && ay <= az) axis = {0, 1, 0};
  else if (az < ax && az < ay) axis = {0, 0, 1};
  return normalized_or(cross(n, axis), Vec3{1, 0, 0});
}

void to_float(const Vec3* p, size_t n, float* out, const Vec3& o) {
  for (size_t i = 0; i < n; ++i) {
    out[3 * i] = float(p[i].x - o.x);
    out[3 * i + 1] = float(p[i].y - o.y);
    out[3 * i + 2] = float(p[i].z - o.z);
  }
}

namespace {
// False for an infinite or NaN component (|x| <= DBL_MAX fails exactly for those), without
// branches, so the check rides along the loops that write the positions.
NMSH_HOT_INLINE bool finite3(const Vec3& p) {
  return (std::fabs(p.x) <= DBL_MAX) & (std::fabs(p.y) <= DBL_MAX) & (std::fabs(p.z) <= DBL_MAX);
}
}  // namespace

void curve_chains(const TopologyView& coarse, const uint8_t* non_normal, uint8_t* count, uint32_t* other) {
  std::fill(count, count + coarse.vertex_count, uint8_t(0));
  const auto* EV = coarse.edge_vertices;
  for (uint32_t e = 0; e < coarse.edge_count; ++e) {
    if (!non_normal[e]) continue;
    for (int k = 0; k < 2; ++k) {
      const uint32_t v = EV[e][k];
      if (count[v] < 2) other[2 * size_t(v) + count[v]] = EV[e][1 - k];
      if (count[v] < 3) ++count[v];
    }
  }
}

bool apply_level(const LevelTopology& coarse, const LevelGeometry& cg, const OddPrediction& pred,
                 const QuantizedLevel& q, LevelGeometry* fine, bool fine_normals) {
  const uint32_t V = coarse.vertex_count, E = coarse.edge_count();
  resize_for_overwrite(fine->positions, size_t(V) + E);
  CoefficientView c{q.params,            q.non_normal.data(),  q.odd_scalar.data(),
                    q.odd_vector.data(), q.even_scalar.data(), q.even_vector.data()};
  std::vector<uint8_t> chain_count;
  std::vector<uint32_t> chain_other;
  if (q.params.curve) {
    chain_count.resize(V);
    chain_other.resize(2 * size_t(V));
    curve_chains(view_of(coarse), q.non_normal.data(), chain_count.data(), chain_other.data());
    c.chain_count = chain_count.data();
    c.chain_other = chain_other.data();
  }
  const bool finite = apply_level(view_of(coarse), cg.positions.data(), cg.normals.data(), pred.normal.data(),
                                  pred.offset.data(), pred.frames ? pred.point.data() : nullptr,
                                  pred.frames ? pred.tangent.data() : nullptr, c, fine->positions.data());
  if (!fine_normals) {
    fine->normals.clear();
    return finite;
  }
  resize_for_overwrite(fine->normals, size_t(V) + E);
  std::copy(cg.normals.data(), cg.normals.data() + V, fine->normals.data());
  std::copy(pred.normal.begin(), pred.normal.end(), fine->normals.data() + V);
  return finite;
}

bool apply_level(const TopologyView& coarse, const Vec3* P, const Vec3* N, const Vec3* normal, const double* offset,
                 const Vec3* point, const Vec3* tangent, const CoefficientView& q, Vec3* out, float* out32,
                 const Vec3& origin32) {
  return apply_level_range(coarse, P, N, normal, offset, point, tangent, q, out, out32, origin32, 0,
                           size_t(coarse.vertex_count) + coarse.edge_count);
}

bool apply_level_range(const TopologyView& coarse, const Vec3* P, const Vec3* N, const Vec3* normal,
                       const double* offset, const Vec3* point, const Vec3* tangent, const CoefficientView& q,
                       Vec3* out, float* out32, const Vec3& o32, size_t begin, size_t end) {
  const uint32_t V = coarse.vertex_count;
  const double s = q.params.step, ts = q.params.tangent_step;
  bool finite = true;
  const uint32_t vb = uint32_t(std::min<size_t>(begin, V)), ve = uint32_t(std::min<size_t>(end, V));
  if (q.params.even == EvenUpdate::None) {
    for (uint32_t i = vb; i < ve; ++i) {
      out[i] = P[i];
      finite &= finite3(P[i]);
    }
  } else if (q.params.even == EvenUpdate::Scalar) {
    for (uint32_t i = vb; i < ve; ++i) {
      const double d = static_cast<double>(q.even_scalar[i]) * s;
      out[i] = P[i] + N[i] * d;
      finite &= finite3(out[i]);
    }
  } else {
    for (uint32_t i = vb; i < ve; ++i) {
      const Vec3& n = N[i];
      const IVec3& c = q.even_vector[i];
      const Vec3 t = even_tangent(n);
      const Vec3 u = cross(n, t);
      const double dn = static_cast<double>(c[0]) * s;
      const double dt = static_cast<double>(c[1]) * ts;
      const double du = static_cast<double>(c[2]) * ts;
      out[i] = P[i] + n * dn + t * dt + u * du;
      finite &= finite3(out[i]);
    }
  }
  if (out32) to_float(out + vb, ve - vb, out32 + 3 * size_t(vb), o32);  // for None a copy: the coarse floats would do too
  const auto* EV = coarse.edge_vertices;
  const uint8_t* non_normal = q.non_normal;
  const bool curve = q.params.curve;
  const uint32_t eb = uint32_t(std::max<size_t>(begin, V) - V), ee = uint32_t(std::max<size_t>(end, V) - V);
  for (uint32_t e = eb; e < ee; ++e) {
    const Vec3& n = normal[e];
    Vec3 p;
    if (point) {
      p = point[e];
    } else {
      p = (P[EV[e][0]] + P[EV[e][1]]) * 0.5;
    }
    if (non_normal[e]) {
      const IVec3& c = q.odd_vector[e];
      const Vec3 t = tangent ? tangent[e] : edge_tangent(P[EV[e][1]] - P[EV[e][0]], n);
      const Vec3 u = cross(n, t);
      double dn = offset[e] + static_cast<double>(c[0]) * s;
      Vec3 o;
      // The chain's stencil replaces the midpoint's normal offset (none: as before).
      if (curve && curve_stencil(P, q.chain_count, q.chain_other, EV[e][0], EV[e][1], t, &o)) {
        p = p + o;
        dn = static_cast<double>(c[0]) * s;
      }
      const double dt = static_cast<double>(c[1]) * ts;
      const double du = static_cast<double>(c[2]) * ts;
      p = p + n * dn + t * dt + u * du;
    } else {
      const double d = offset[e] + static_cast<double>(q.odd_scalar[e]) * s;
      p = p + n * d;
    }
    out[V + e] = p;
    finite &= finite3(p);
    if (out32) {
      float* f = out32 + 3 * (size_t(V) + e);
      f[0] = float(p.x - o32.x);
      f[1] = float(p.y - o32.y);
      f[2] = float(p.z - o32.z);
    }
  }
  return finite;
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
