#include "codec/remesh/variational_solve.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>

#include "common/parallel.h"

// K + lambda I on a mesh (one diagonal entry per vertex, one per edge) as an Eigen
// matrix-free operator, for ConjugateGradient: y = (diag + lambda) x, then each edge adds
// its two off-diagonal terms, in edge order (deterministic).
namespace nmsh {
class MeshOperator;
}
namespace Eigen::internal {
template <>
struct traits<nmsh::MeshOperator> : public traits<Eigen::SparseMatrix<double>> {};
}  // namespace Eigen::internal

namespace nmsh {
class MeshOperator : public Eigen::EigenBase<MeshOperator> {
 public:
  using Scalar = double;
  using RealScalar = double;
  using StorageIndex = int;
  enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic, IsRowMajor = false };
  MeshOperator(const std::vector<double>& diag, const std::vector<double>& edge,
               const std::vector<std::array<uint32_t, 2>>& edge_vertices, double lambda)
      : diag_(diag), edge_(edge), ev_(edge_vertices), lambda_(lambda) {}
  Eigen::Index rows() const { return static_cast<Eigen::Index>(diag_.size()); }
  Eigen::Index cols() const { return rows(); }
  double diagonal(size_t i) const { return diag_[i] + lambda_; }
  template <class Rhs>
  Eigen::Product<MeshOperator, Rhs, Eigen::AliasFreeProduct> operator*(const Eigen::MatrixBase<Rhs>& x) const {
    return Eigen::Product<MeshOperator, Rhs, Eigen::AliasFreeProduct>(*this, x.derived());
  }
  template <class Dest, class Rhs>
  void add_product(Dest& y, const Rhs& x, double alpha) const {
    const size_t n = diag_.size();
    for (size_t i = 0; i < n; ++i) y[i] += alpha * (diagonal(i) * x[i]);
    for (size_t e = 0; e < edge_.size(); ++e) {
      const uint32_t a = ev_[e][0], b = ev_[e][1];
      y[a] += alpha * (edge_[e] * x[b]);
      y[b] += alpha * (edge_[e] * x[a]);
    }
  }

 private:
  const std::vector<double>& diag_;
  const std::vector<double>& edge_;
  const std::vector<std::array<uint32_t, 2>>& ev_;
  double lambda_;
};

// Jacobi preconditioner for MeshOperator (Eigen's needs matrix coefficients).
class MeshJacobi {
 public:
  MeshJacobi() = default;
  template <class M>
  explicit MeshJacobi(const M& m) { compute(m); }
  MeshJacobi& analyzePattern(const MeshOperator&) { return *this; }
  MeshJacobi& factorize(const MeshOperator& m) { return compute(m); }
  MeshJacobi& compute(const MeshOperator& m) {
    inv_.resize(m.rows());
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      const double d = m.diagonal(size_t(i));
      inv_[i] = d != 0 ? 1.0 / d : 1.0;
    }
    return *this;
  }
  template <class Rhs>
  auto solve(const Eigen::MatrixBase<Rhs>& b) const {
    return inv_.cwiseProduct(b.derived());
  }
  Eigen::ComputationInfo info() const { return Eigen::Success; }

 private:
  Eigen::VectorXd inv_;
};
}  // namespace nmsh

namespace Eigen::internal {
template <class Rhs>
struct generic_product_impl<nmsh::MeshOperator, Rhs, SparseShape, DenseShape, GemvProduct>
    : generic_product_impl_base<nmsh::MeshOperator, Rhs, generic_product_impl<nmsh::MeshOperator, Rhs>> {
  template <class Dest>
  static void scaleAndAddTo(Dest& dst, const nmsh::MeshOperator& lhs, const Rhs& rhs, const double& alpha) {
    lhs.add_product(dst, rhs, alpha);
  }
};
}  // namespace Eigen::internal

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

// Quadrature of one triangle (false: skipped, its corners share no chart, its parameter
// image is folded, or no sample maps).
bool triangle_moments(const Parameterization& param, const Tri& f, const std::vector<ParamPoint>& U,
                      const std::vector<Vec3>& X, const std::vector<Sample>& pattern, Chart& chart, TriMoments& tm) {
  tm = TriMoments{};
  tm.valid = false;
  const ParamPoint corners[3] = {U[f[0]], U[f[1]], U[f[2]]};
  Vec2 q[3];
  if (!param.triangle_chart(corners, &chart, q)) return false;
  // A triangle whose parameter image is folded or degenerate (the pierced
  // parameterization p folds there) tells nothing about R: its samples land on the
  // wrong side of a base vertex (a cube corner: residuals of half an edge, corners
  // pulled 70 quantization steps off the surface).
  const double orient = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
  if (!(orient > 0)) return false;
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
  return tm.valid;
}

// Closest-point quadrature of one remesh triangle: each sample matched with the point of R
// (`closest`, its BVH) nearest to it.
void triangle_moments_closest(const TriangleBVH& closest, const Tri& f, const std::vector<Vec3>& X,
                              const std::vector<Sample>& pattern, TriMoments& tm) {
  tm = TriMoments{};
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

// Sparse symmetric matrix on a mesh: one diagonal entry per vertex, one per edge.
struct MeshMatrix {
  std::vector<double> diag, edge;
};

// Adds triangle t's moments to the normal equations (see assemble).
void add_moments(const LevelTopology& topo, size_t t, const TriMoments& tm, const std::vector<Vec3>& origin,
                 const std::vector<Vec3>* dir, MeshMatrix* K, std::vector<Vec3>* rhs) {
  const Tri& f = topo.triangles[t];
  for (int j = 0; j < 3; ++j) {
    Vec3 r = tm.m[j];
    for (int k = 0; k < 3; ++k) r -= origin[f[k]] * tm.M[j][k];
    (*rhs)[f[j]] += r;
    K->diag[f[j]] += tm.M[j][j];
    const int k = (j + 1) % 3;
    const double w = dir ? dot((*dir)[f[j]], (*dir)[f[k]]) : 1.0;
    K->edge[topo.face_edges[t][j]] += tm.M[j][k] * w;
  }
}

// Normal equations from the per-triangle moments: K_ij = sum M_ij (times n_i . n_j when
// the unknowns are positions along lines `dir`), rhs_i = sum (m_i - sum_k M_ik o_k).
// The quadrature runs on the task pool a block of triangles at a time and each block is
// added in triangle order: memory stays one block of moments (not one per triangle), and
// the sums are the same for any thread count.
//
// Closest-point fit (`closest`, the BVH of R): the symmetric Metro energy
//   sum over samples x of S |x - closest point of R|^2 + sum over samples y of R |y - closest point of S|^2,
// both linear in the remesh positions once the correspondences are fixed at the current
// remesh. It needs no parameterization, so a distorted or folded parameter domain cannot
// pull a vertex off the surface; the second sum keeps creases and thin parts covered.
void assemble(const Parameterization& param, const LevelTopology& topo, const std::vector<ParamPoint>& U,
              const std::vector<Vec3>& X, int side, int threads, const std::vector<Vec3>& origin,
              const std::vector<Vec3>* dir, MeshMatrix* K, std::vector<Vec3>* rhs, size_t* skipped,
              const TriangleBVH* closest = nullptr) {
  const std::vector<Sample> pattern = quadrature_pattern(side);
  K->diag.assign(topo.vertex_count, 0.0);
  K->edge.assign(topo.edge_count(), 0.0);
  rhs->assign(topo.vertex_count, Vec3{});
  *skipped = 0;
  constexpr size_t kBlock = 1 << 15;
  const size_t F = topo.triangles.size();
  std::vector<TriMoments> tm(std::min(F, kBlock));
  for (size_t b0 = 0; b0 < F; b0 += kBlock) {
    const size_t n = std::min(kBlock, F - b0);
    parallel_for(n, threads, [&](size_t begin, size_t end) {
      Chart chart;
      for (size_t i = begin; i < end; ++i) {
        if (closest)
          triangle_moments_closest(*closest, topo.triangles[b0 + i], X, pattern, tm[i]);
        else
          triangle_moments(param, topo.triangles[b0 + i], U, X, pattern, chart, tm[i]);
      }
    }, 64);
    for (size_t i = 0; i < n; ++i) {
      if (!tm[i].valid) {
        ++*skipped;
        continue;
      }
      add_moments(topo, b0 + i, tm[i], origin, dir, K, rhs);
    }
  }
  if (!closest) return;
  // Samples of R, as many as the remesh has triangles (at least one per input triangle),
  // each added to the remesh triangle closest to it with the barycentrics of its foot.
  const Mesh& R = closest->mesh();
  const Mesh S{X, topo.triangles};
  const TriangleBVH remesh_bvh(S);
  const int in_side = std::clamp(int(std::ceil(std::sqrt(double(F) / double(std::max<size_t>(R.triangles.size(), 1))))), 1, 8);
  const std::vector<Sample> in_pattern = quadrature_pattern(in_side);
  const size_t per = in_pattern.size(), NR = R.triangles.size();
  struct Foot {
    uint32_t face;
    double w[3];
  };
  std::vector<Foot> feet(std::min(NR, kBlock) * per);
  for (size_t b0 = 0; b0 < NR; b0 += kBlock) {
    const size_t n = std::min(kBlock, NR - b0);
    parallel_for(n, threads, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        const Tri& f = R.triangles[b0 + i];
        for (size_t k = 0; k < per; ++k) {
          const Sample& s = in_pattern[k];
          const Vec3 y = R.positions[f[0]] * s.w[0] + R.positions[f[1]] * s.w[1] + R.positions[f[2]] * s.w[2];
          const TriangleBVH::Closest q = remesh_bvh.closest_point(y);
          Foot& ft = feet[i * per + k];
          ft.face = q.face;
          for (int j = 0; j < 3; ++j) ft.w[j] = q.b[j];
        }
      }
    }, 64);
    for (size_t i = 0; i < n; ++i) {  // in sample order: the sums do not depend on the threads
      const Tri& f = R.triangles[b0 + i];
      const Vec3 &a = R.positions[f[0]], &b = R.positions[f[1]], &c = R.positions[f[2]];
      const double A = 0.5 * norm(cross(b - a, c - a)) / double(per);
      for (size_t k = 0; k < per; ++k) {
        const Foot& ft = feet[i * per + k];
        if (ft.face >= F) continue;
        const Sample& s = in_pattern[k];
        const Vec3 y = a * s.w[0] + b * s.w[1] + c * s.w[2];
        TriMoments m{};
        for (int j = 0; j < 3; ++j) {
          m.m[j] = y * (A * ft.w[j]);
          for (int l = 0; l < 3; ++l) m.M[j][l] = A * ft.w[j] * ft.w[l];
        }
        add_moments(topo, ft.face, m, origin, dir, K, rhs);
      }
    }
  }
}

// Solves (K + lambda I) x = b + lambda x0 for each column of b, x0 = the initial x (a
// weak pull towards the initial values for vertices the quadrature does not see).
// Jacobi-preconditioned CG (Eigen), converged to 1e-12 of |rhs|: a mass matrix is well
// conditioned, so the iterations do not grow with the mesh (horse, igea: about 30).
// CG runs matrix-free on the mesh arrays (MeshOperator): no sparse matrix copy, which
// would be 88 bytes per vertex more at the finest level's memory peak.
// A column that does not converge is solved again by a sparse LDL^T factorization, up
// to kMaxFactorized unknowns (its fill-in grows faster than linearly: igea's 475k-vertex
// level takes 219 s to factor against 2.6 s of CG); above that CG's last iterate stays.
constexpr Eigen::Index kMaxFactorized = 200000;

Eigen::SparseMatrix<double> to_sparse(const LevelTopology& topo, const MeshMatrix& K, double lambda) {
  const Eigen::Index n = static_cast<Eigen::Index>(K.diag.size());
  Eigen::VectorXi per_column = Eigen::VectorXi::Ones(n);
  for (uint32_t e = 0; e < K.edge.size(); ++e)
    if (K.edge[e] != 0) {
      ++per_column[topo.edge_vertices[e][0]];
      ++per_column[topo.edge_vertices[e][1]];
    }
  Eigen::SparseMatrix<double> A(n, n);
  A.reserve(per_column);
  for (Eigen::Index i = 0; i < n; ++i) A.insert(i, i) = K.diag[i] + lambda;
  for (uint32_t e = 0; e < K.edge.size(); ++e) {
    if (K.edge[e] == 0) continue;
    const uint32_t a = topo.edge_vertices[e][0], c = topo.edge_vertices[e][1];
    A.coeffRef(a, c) += K.edge[e];  // += : two edges on one vertex pair add up
    A.coeffRef(c, a) += K.edge[e];
  }
  A.makeCompressed();
  return A;
}

void solve_spd(const LevelTopology& topo, const MeshMatrix& K, const Eigen::MatrixXd& b, Eigen::MatrixXd& x,
               int threads, SolveStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  struct Timer {  // solve_seconds on every return
    std::chrono::steady_clock::time_point t0;
    SolveStats* stats;
    ~Timer() { stats->solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  } timer{t0, stats};
  const Eigen::Index n = static_cast<Eigen::Index>(K.diag.size());
  double mean_diag = 0;
  for (double d : K.diag) mean_diag += d;
  mean_diag = n ? mean_diag / n : 1;
  stats->iterations = 0;
  if (!(mean_diag > 0)) return;
  const double lambda = 1e-9 * mean_diag;
  const MeshOperator A(K.diag, K.edge, topo.edge_vertices, lambda);
  const Eigen::MatrixXd rhs = b + lambda * x;
  std::vector<int> iterations(b.cols(), 0), failed(b.cols(), 0);
  parallel_for(b.cols(), threads, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      // Each column is its own solve (Eigen's CG is serial): same result on any thread.
      Eigen::ConjugateGradient<MeshOperator, Eigen::Lower | Eigen::Upper, MeshJacobi> solver;
      solver.setTolerance(1e-12);
      solver.setMaxIterations(1000);
      solver.compute(A);
      const Eigen::VectorXd xj = solver.solveWithGuess(rhs.col(j), x.col(j));
      iterations[j] = static_cast<int>(solver.iterations());
      if (solver.info() == Eigen::Success && xj.allFinite()) x.col(j) = xj;
      else failed[j] = 1;
      if (solver.info() != Eigen::Success && xj.allFinite() && n > kMaxFactorized) x.col(j) = xj;  // best iterate
    }
  }, 1);
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    stats->iterations = std::max(stats->iterations, iterations[j]);
    stats->unconverged += failed[j];
  }
  if (stats->unconverged == 0 || n > kMaxFactorized) return;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(to_sparse(topo, K, lambda));
  ++stats->factorizations;
  if (ldlt.info() != Eigen::Success) return;  // x keeps the initial values
  for (Eigen::Index j = 0; j < b.cols(); ++j)
    if (failed[j]) {
      const Eigen::VectorXd xj = ldlt.solve(rhs.col(j));
      if (ldlt.info() == Eigen::Success && xj.allFinite()) x.col(j) = xj;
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
  MeshMatrix K;
  std::vector<Vec3> rhs;
  assemble(param, topo, U, X, quad_side, threads, origin, &dir, &K, &rhs, &stats->skipped_triangles, closest);
  // b_i = n_i . (m_i - sum_k M_ik o_k)
  Eigen::MatrixXd b(V, 1), x(V, 1);
  for (size_t i = 0; i < V; ++i) {
    b(i, 0) = dot(dir[i], rhs[i]);
    x(i, 0) = (*c)[i];
  }
  rhs = {};
  const std::vector<double> c0 = *c;
  if (fixed) {
    // Dirichlet rows: K_ii = 1, b_i = c_i; a fixed neighbour's term moves to the right side.
    for (uint32_t e = 0; e < topo.edge_count(); ++e) {
      const uint32_t a = topo.edge_vertices[e][0], bb = topo.edge_vertices[e][1];
      if ((*fixed)[a] && !(*fixed)[bb]) b(bb, 0) -= K.edge[e] * c0[a];
      if ((*fixed)[bb] && !(*fixed)[a]) b(a, 0) -= K.edge[e] * c0[bb];
      if ((*fixed)[a] || (*fixed)[bb]) K.edge[e] = 0;
    }
    for (size_t i = 0; i < V; ++i)
      if ((*fixed)[i]) {
        K.diag[i] = 1;
        b(i, 0) = c0[i];
      }
  }
  // The variational step is a correction along the line; a move beyond half the
  // longest incident edge means the quadrature saw a bad chart, not the surface.
  std::vector<double> reach(V, 0.0);
  for (uint32_t e = 0; e < topo.edge_count(); ++e) {
    const uint32_t a = topo.edge_vertices[e][0], bb = topo.edge_vertices[e][1];
    const double len = norm(X[a] - X[bb]);
    reach[a] = std::max(reach[a], 0.5 * len);
    reach[bb] = std::max(reach[bb], 0.5 * len);
  }
  X = {};
  solve_spd(topo, K, b, x, threads, stats);
  for (size_t i = 0; i < V; ++i) (*c)[i] = x(i, 0);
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
  MeshMatrix K;
  std::vector<Vec3> rhs;
  assemble(param, topo, U, X, quad_side, threads, origin, nullptr, &K, &rhs, &stats->skipped_triangles);
  // The three coordinates share the matrix: three right-hand sides of one system.
  Eigen::MatrixXd b(V, 3), x(V, 3);
  for (size_t i = 0; i < V; ++i)
    for (int axis = 0; axis < 3; ++axis) {
      b(i, axis) = rhs[i][axis];
      x(i, axis) = (*c)[i][axis];
    }
  rhs = {};
  X = {};
  solve_spd(topo, K, b, x, threads, stats);
  for (size_t i = 0; i < V; ++i) (*c)[i] = Vec3{x(i, 0), x(i, 1), x(i, 2)};
}

}  // namespace nmsh
