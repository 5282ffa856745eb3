#include "codec/remesh/variational_solve.h"

#include <algorithm>
#include <cmath>

#include "common/parallel.h"

namespace nmsh {

namespace {

// Per-triangle moments of the quadrature: M_jk = sum_s A_s w_j w_k and m_j = sum_s A_s w_j r_s.
struct TriMoments {
  double M[3][3];
  Vec3 m[3];
  bool valid;
};

struct Sample {
  double w[3];
};

std::vector<Sample> quadrature_pattern(int side) {
  std::vector<Sample> s;
  const double inv = 1.0 / side;
  for (int i = 0; i < side; ++i)
    for (int j = 0; i + j < side; ++j) {
      const double b = (i + 1.0 / 3) * inv, c = (j + 1.0 / 3) * inv;
      s.push_back({{1 - b - c, b, c}});
      if (i + j < side - 1) {
        const double b2 = (i + 2.0 / 3) * inv, c2 = (j + 2.0 / 3) * inv;
        s.push_back({{1 - b2 - c2, b2, c2}});
      }
    }
  return s;
}

// Closest-point fit (`closest`, the BVH of R): the symmetric Metro energy
//   sum over samples x of S of |x - closest point of R|^2  +  sum over samples y of R of |y - closest point of S|^2,
// both linear in the remesh positions once the correspondences are fixed at the current
// remesh. It needs no parameterization, so a distorted or folded parameter domain cannot
// pull a vertex off the surface; the second sum keeps creases and thin parts covered.
void integrate_closest(const TriangleBVH& closest, const LevelTopology& topo, const std::vector<Vec3>& X, int side,
                       int threads, std::vector<TriMoments>* out) {
  const std::vector<Sample> pattern = quadrature_pattern(side);
  const size_t F = topo.triangles.size();
  out->resize(F);
  parallel_for(F, threads, [&](size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t) {
      TriMoments& tm = (*out)[t];
      tm = TriMoments{};
      const Tri& f = topo.triangles[t];
      const double area = 0.5 * norm(cross(X[f[1]] - X[f[0]], X[f[2]] - X[f[0]]));
      const double A = area / pattern.size();
      for (const Sample& s : pattern) {
        const Vec3 x = X[f[0]] * s.w[0] + X[f[1]] * s.w[1] + X[f[2]] * s.w[2];
        const Vec3 r = closest.closest_point(x).point;
        for (int j = 0; j < 3; ++j) {
          tm.m[j] += r * (A * s.w[j]);
          for (int k = 0; k < 3; ++k) tm.M[j][k] += A * s.w[j] * s.w[k];
        }
      }
      tm.valid = area > 0;
    }
  });
  // Samples of R, as many as the remesh has triangles (at least one per input triangle).
  const Mesh& R = closest.mesh();
  const Mesh S{X, topo.triangles};
  const TriangleBVH remesh_bvh(S);
  const int in_side = std::clamp(int(std::ceil(std::sqrt(double(F) / std::max<size_t>(R.triangles.size(), 1)))), 1, 8);
  const std::vector<Sample> in_pattern = quadrature_pattern(in_side);
  const size_t per = in_pattern.size(), NR = R.triangles.size();
  struct Hit {
    uint32_t face;
    double w[3];
    double A;
    Vec3 y;
  };
  std::vector<Hit> hits(NR * per);
  parallel_for(NR, threads, [&](size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t) {
      const Tri& f = R.triangles[t];
      const Vec3 &a = R.positions[f[0]], &b = R.positions[f[1]], &c = R.positions[f[2]];
      const double A = 0.5 * norm(cross(b - a, c - a)) / double(per);
      for (size_t k = 0; k < per; ++k) {
        const Sample& s = in_pattern[k];
        Hit& h = hits[t * per + k];
        h.y = a * s.w[0] + b * s.w[1] + c * s.w[2];
        const TriangleBVH::Closest q = remesh_bvh.closest_point(h.y);
        h.face = q.face;
        h.A = A;
        for (int j = 0; j < 3; ++j) h.w[j] = q.b[j];
      }
    }
  });
  for (const Hit& h : hits) {  // in sample order: the sums do not depend on the threads
    if (h.face >= F) continue;
    TriMoments& tm = (*out)[h.face];
    for (int j = 0; j < 3; ++j) {
      tm.m[j] += h.y * (h.A * h.w[j]);
      for (int k = 0; k < 3; ++k) tm.M[j][k] += h.A * h.w[j] * h.w[k];
    }
  }
}

void integrate(const Parameterization& param, const LevelTopology& topo, const std::vector<ParamPoint>& U,
               const std::vector<Vec3>& X, int side, int threads, std::vector<TriMoments>* out, size_t* skipped,
               const TriangleBVH* closest = nullptr) {
  if (closest) {
    *skipped = 0;
    integrate_closest(*closest, topo, X, side, threads, out);
    return;
  }
  const std::vector<Sample> pattern = quadrature_pattern(side);
  const size_t F = topo.triangles.size();
  out->resize(F);
  std::vector<size_t> skip_count(F, 0);
  parallel_for(F, threads, [&](size_t begin, size_t end) {
    Chart chart;
    for (size_t t = begin; t < end; ++t) {
      TriMoments& tm = (*out)[t];
      tm = TriMoments{};
      tm.valid = false;
      const Tri& f = topo.triangles[t];
      const ParamPoint corners[3] = {U[f[0]], U[f[1]], U[f[2]]};
      Vec2 q[3];
      if (!param.triangle_chart(corners, &chart, q)) {
        skip_count[t] = 1;
        continue;
      }
      // A triangle whose parameter image is folded or degenerate (the pierced
      // parameterization p folds there) tells nothing about R: its samples land on the
      // wrong side of a base vertex (a cube corner: residuals of half an edge, corners
      // pulled 70 quantization steps off the surface).
      const double orient = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
      if (!(orient > 0)) {
        skip_count[t] = 1;
        continue;
      }
      const double area = 0.5 * norm(cross(X[f[1]] - X[f[0]], X[f[2]] - X[f[0]]));
      const double A = area / pattern.size();
      // Samples of R farther from the remesh triangle than twice its longest edge come
      // from a distorted chart, not from the surface the triangle approximates.
      const double longest2 = std::max({norm2(X[f[1]] - X[f[0]]), norm2(X[f[2]] - X[f[1]]), norm2(X[f[0]] - X[f[2]])});
      const double reject2 = 4.0 * longest2;
      int used = 0;
      for (const Sample& s : pattern) {
        const Vec2 p{s.w[0] * q[0].x + s.w[1] * q[1].x + s.w[2] * q[2].x,
                     s.w[0] * q[0].y + s.w[1] * q[1].y + s.w[2] * q[2].y};
        ParamPoint u;
        Vec3 r;
        if (!param.from_plane(chart, p, &u) || !param.evaluate(u, nullptr, &r)) continue;
        const Vec3 x = X[f[0]] * s.w[0] + X[f[1]] * s.w[1] + X[f[2]] * s.w[2];
        if (norm2(r - x) > reject2) continue;
        ++used;
        for (int j = 0; j < 3; ++j) {
          tm.m[j] += r * (A * s.w[j]);
          for (int k = 0; k < 3; ++k) tm.M[j][k] += A * s.w[j] * s.w[k];
        }
      }
      tm.valid = used > 0;
      if (!tm.valid) skip_count[t] = 1;
    }
  });
  *skipped = 0;
  for (size_t s : skip_count) *skipped += s;
}

// Sparse symmetric matrix on a mesh: one diagonal entry per vertex, one per edge.
struct MeshMatrix {
  std::vector<double> diag, edge;
  const LevelTopology* topo;
  void multiply(const std::vector<double>& x, std::vector<double>& y) const {
    const size_t V = diag.size();
    for (size_t i = 0; i < V; ++i) y[i] = diag[i] * x[i];
    for (size_t e = 0; e < edge.size(); ++e) {
      const uint32_t a = topo->edge_vertices[e][0], b = topo->edge_vertices[e][1];
      y[a] += edge[e] * x[b];
      y[b] += edge[e] * x[a];
    }
  }
};

// Jacobi-preconditioned CG on (K + lambda I) x = b + lambda x0, x0 = initial x.
int conjugate_gradient(MeshMatrix& K, const std::vector<double>& b, std::vector<double>& x) {
  const size_t n = x.size();
  double mean_diag = 0;
  for (double d : K.diag) mean_diag += d;
  mean_diag = n ? mean_diag / n : 1;
  if (!(mean_diag > 0)) return 0;
  const double lambda = 1e-9 * mean_diag;
  std::vector<double> rhs(b);
  for (size_t i = 0; i < n; ++i) {
    K.diag[i] += lambda;
    rhs[i] += lambda * x[i];
  }
  std::vector<double> r(n), z(n), p(n), Ap(n);
  K.multiply(x, Ap);
  double rhs_norm = 0;
  for (size_t i = 0; i < n; ++i) {
    r[i] = rhs[i] - Ap[i];
    rhs_norm += rhs[i] * rhs[i];
  }
  rhs_norm = std::sqrt(rhs_norm);
  for (size_t i = 0; i < n; ++i) z[i] = r[i] / K.diag[i];
  p = z;
  double rz = 0;
  for (size_t i = 0; i < n; ++i) rz += r[i] * z[i];
  int it = 0;
  for (; it < 500; ++it) {
    double rn = 0;
    for (size_t i = 0; i < n; ++i) rn += r[i] * r[i];
    if (std::sqrt(rn) <= 1e-12 * rhs_norm) break;
    K.multiply(p, Ap);
    double pAp = 0;
    for (size_t i = 0; i < n; ++i) pAp += p[i] * Ap[i];
    if (!(pAp > 0)) break;
    const double alpha = rz / pAp;
    for (size_t i = 0; i < n; ++i) {
      x[i] += alpha * p[i];
      r[i] -= alpha * Ap[i];
      z[i] = r[i] / K.diag[i];
    }
    double rz_new = 0;
    for (size_t i = 0; i < n; ++i) rz_new += r[i] * z[i];
    const double beta = rz_new / rz;
    rz = rz_new;
    for (size_t i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
  }
  return it;
}

// Normal equations from the per-triangle moments: K_ij = sum M_ij (times n_i . n_j when
// the unknowns are positions along lines `dir`), rhs_i = sum (m_i - sum_k M_ik o_k).
void assemble(const LevelTopology& topo, const std::vector<TriMoments>& tm, const std::vector<Vec3>& origin,
              const std::vector<Vec3>* dir, MeshMatrix* K, std::vector<Vec3>* rhs) {
  K->diag.assign(topo.vertex_count, 0.0);
  K->edge.assign(topo.edge_count(), 0.0);
  K->topo = &topo;
  rhs->assign(topo.vertex_count, Vec3{});
  for (size_t t = 0; t < topo.triangles.size(); ++t) {
    if (!tm[t].valid) continue;
    const Tri& f = topo.triangles[t];
    for (int j = 0; j < 3; ++j) {
      Vec3 r = tm[t].m[j];
      for (int k = 0; k < 3; ++k) r -= origin[f[k]] * tm[t].M[j][k];
      (*rhs)[f[j]] += r;
      K->diag[f[j]] += tm[t].M[j][j];
      const int k = (j + 1) % 3;
      const double w = dir ? dot((*dir)[f[j]], (*dir)[f[k]]) : 1.0;
      K->edge[topo.face_edges[t][j]] += tm[t].M[j][k] * w;
    }
  }
}

}  // namespace

void solve_normal_lines(const Parameterization& param, const LevelTopology& topo, const std::vector<ParamPoint>& U,
                        const std::vector<Vec3>& origin, const std::vector<Vec3>& dir, int quad_side, int threads,
                        std::vector<double>* c, SolveStats* stats, const std::vector<uint8_t>* fixed,
                        const TriangleBVH* closest) {
  const size_t V = topo.vertex_count;
  std::vector<Vec3> X(V);
  for (size_t i = 0; i < V; ++i) X[i] = origin[i] + dir[i] * (*c)[i];
  std::vector<TriMoments> tm;
  integrate(param, topo, U, X, quad_side, threads, &tm, &stats->skipped_triangles, closest);

  MeshMatrix K;
  std::vector<Vec3> rhs;
  assemble(topo, tm, origin, &dir, &K, &rhs);
  // b_i = n_i . (m_i - sum_k M_ik o_k)
  std::vector<double> b(V);
  for (size_t i = 0; i < V; ++i) b[i] = dot(dir[i], rhs[i]);
  const std::vector<double> c0 = *c;
  if (fixed) {
    // Dirichlet rows: K_ii = 1, b_i = c_i; a fixed neighbour's term moves to the right side.
    for (uint32_t e = 0; e < topo.edge_count(); ++e) {
      const uint32_t a = topo.edge_vertices[e][0], bb = topo.edge_vertices[e][1];
      if ((*fixed)[a] && !(*fixed)[bb]) b[bb] -= K.edge[e] * c0[a];
      if ((*fixed)[bb] && !(*fixed)[a]) b[a] -= K.edge[e] * c0[bb];
      if ((*fixed)[a] || (*fixed)[bb]) K.edge[e] = 0;
    }
    for (size_t i = 0; i < V; ++i)
      if ((*fixed)[i]) {
        K.diag[i] = 1;
        b[i] = c0[i];
      }
  }
  stats->iterations = conjugate_gradient(K, b, *c);
  // The variational step is a correction along the line; a move beyond half the
  // longest incident edge means the quadrature saw a bad chart, not the surface.
  std::vector<double> reach(V, 0.0);
  for (uint32_t e = 0; e < topo.edge_count(); ++e) {
    const uint32_t a = topo.edge_vertices[e][0], bb = topo.edge_vertices[e][1];
    const double len = norm(X[a] - X[bb]);
    reach[a] = std::max(reach[a], 0.5 * len);
    reach[bb] = std::max(reach[bb], 0.5 * len);
  }
  for (size_t i = 0; i < V; ++i) {
    const double d = (*c)[i] - c0[i];
    if (std::fabs(d) > reach[i]) (*c)[i] = c0[i] + std::copysign(reach[i], d);
    if (!std::isfinite((*c)[i])) (*c)[i] = c0[i];
  }
}

void solve_free(const Parameterization& param, const LevelTopology& topo, const std::vector<ParamPoint>& U,
                const std::vector<Vec3>& origin, int quad_side, int threads, std::vector<Vec3>* c,
                SolveStats* stats) {
  const size_t V = topo.vertex_count;
  std::vector<Vec3> X(V);
  for (size_t i = 0; i < V; ++i) X[i] = origin[i] + (*c)[i];
  std::vector<TriMoments> tm;
  integrate(param, topo, U, X, quad_side, threads, &tm, &stats->skipped_triangles);

  MeshMatrix K;
  std::vector<Vec3> b;
  assemble(topo, tm, origin, nullptr, &K, &b);
  // The three coordinates share the matrix.
  stats->iterations = 0;
  for (int axis = 0; axis < 3; ++axis) {
    MeshMatrix Ka = K;
    std::vector<double> x(V), bb(V);
    for (size_t i = 0; i < V; ++i) {
      x[i] = (*c)[i][axis];
      bb[i] = b[i][axis];
    }
    stats->iterations = std::max(stats->iterations, conjugate_gradient(Ka, bb, x));
    for (size_t i = 0; i < V; ++i) (*c)[i][axis] = x[i];
  }
}

}  // namespace nmsh
