#include "codec/baseline/bd_rate.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace nmsh {

namespace {

// Monotone cubic Hermite interpolant of y(x) through strictly increasing x.
struct MonotoneCubic {
  std::vector<double> x, y, m;  // knots, values, tangents

  MonotoneCubic(std::vector<double> xs, std::vector<double> ys) : x(std::move(xs)), y(std::move(ys)) {
    const size_t n = x.size();
    m.assign(n, 0);
    if (n < 2) return;
    std::vector<double> d(n - 1);
    for (size_t k = 0; k + 1 < n; ++k) d[k] = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
    m[0] = d[0];
    m[n - 1] = d[n - 2];
    for (size_t k = 1; k + 1 < n; ++k) m[k] = d[k - 1] * d[k] <= 0 ? 0 : 0.5 * (d[k - 1] + d[k]);
    // Fritsch-Carlson: keep (alpha, beta) inside the circle of radius 3 so each piece is monotone.
    for (size_t k = 0; k + 1 < n; ++k) {
      if (d[k] == 0) {
        m[k] = m[k + 1] = 0;
        continue;
      }
      const double a = m[k] / d[k], b = m[k + 1] / d[k];
      const double s = a * a + b * b;
      if (s > 9) {
        const double t = 3 / std::sqrt(s);
        m[k] = t * a * d[k];
        m[k + 1] = t * b * d[k];
      }
    }
  }

  double operator()(double t) const {
    size_t k = std::upper_bound(x.begin(), x.end(), t) - x.begin();
    k = k == 0 ? 0 : std::min(k - 1, x.size() - 2);
    const double h = x[k + 1] - x[k], s = (t - x[k]) / h;
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y[k] + (s3 - 2 * s2 + s) * h * m[k] + (-2 * s3 + 3 * s2) * y[k + 1] +
           (s3 - s2) * h * m[k + 1];
  }
};

// Least-squares polynomial of degree <= 3 in the normalized variable u = (x - c) / w.
struct Poly {
  std::array<double, 4> a{0, 0, 0, 0};
  double c = 0, w = 1;
  int degree = 0;

  // Integral over [lo, hi] in x.
  double integral(double lo, double hi) const {
    auto prim = [&](double x) {
      const double u = (x - c) / w;
      double s = 0, p = u;
      for (int i = 0; i <= degree; ++i, p *= u) s += a[i] * p / (i + 1);
      return s * w;
    };
    return prim(hi) - prim(lo);
  }
};

Poly fit(const std::vector<RdPoint>& e) {
  Poly p;
  const size_t n = e.size();
  p.degree = static_cast<int>(std::min<size_t>(3, n - 1));
  const double lo = e.front().psnr, hi = e.back().psnr;
  p.c = 0.5 * (lo + hi);
  p.w = std::max(0.5 * (hi - lo), 1e-12);  // u in [-1, 1]: well-conditioned normal equations
  const int m = p.degree + 1;
  double A[4][5] = {};
  for (const RdPoint& q : e) {
    const double u = (q.psnr - p.c) / p.w, y = std::log(q.rate);
    double pw[7] = {1};
    for (int i = 1; i < 7; ++i) pw[i] = pw[i - 1] * u;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) A[i][j] += pw[i + j];
      A[i][m] += pw[i] * y;
    }
  }
  // Gaussian elimination with partial pivoting (m <= 4, the system is nonsingular since the
  // envelope has m distinct PSNR values).
  for (int col = 0; col < m; ++col) {
    int piv = col;
    for (int r = col + 1; r < m; ++r)
      if (std::fabs(A[r][col]) > std::fabs(A[piv][col])) piv = r;
    for (int j = 0; j <= m; ++j) std::swap(A[col][j], A[piv][j]);
    for (int r = col + 1; r < m; ++r) {
      const double f = A[r][col] / A[col][col];
      for (int j = col; j <= m; ++j) A[r][j] -= f * A[col][j];
    }
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = A[i][m];
    for (int j = i + 1; j < m; ++j) s -= A[i][j] * p.a[j];
    p.a[i] = s / A[i][i];
  }
  return p;
}

// Common range of two envelopes, or a reason why there is none.
bool common_range(const std::vector<RdPoint>& r, const std::vector<RdPoint>& t, BdRate* out) {
  if (r.size() < 2 || t.size() < 2) {
    out->why = "fewer than 2 points on a curve";
    return false;
  }
  out->psnr_lo = std::max(r.front().psnr, t.front().psnr);
  out->psnr_hi = std::min(r.back().psnr, t.back().psnr);
  if (!(out->psnr_hi > out->psnr_lo)) {
    out->why = "no common PSNR range";
    return false;
  }
  return true;
}

MonotoneCubic log_rate_interpolant(const std::vector<RdPoint>& e) {
  std::vector<double> x, y;
  for (const RdPoint& p : e) {
    x.push_back(p.psnr);
    y.push_back(std::log(p.rate));
  }
  return MonotoneCubic(std::move(x), std::move(y));
}

}  // namespace

std::vector<RdPoint> rd_envelope(const std::vector<RdPoint>& points) {
  std::vector<RdPoint> p;
  for (const RdPoint& q : points)
    if (std::isfinite(q.rate) && std::isfinite(q.psnr) && q.rate > 0) p.push_back(q);
  std::sort(p.begin(), p.end(), [](const RdPoint& a, const RdPoint& b) {
    return a.rate != b.rate ? a.rate < b.rate : a.psnr > b.psnr;
  });
  std::vector<RdPoint> e;
  for (const RdPoint& q : p)
    if (e.empty() || q.psnr > e.back().psnr) e.push_back(q);
  return e;
}

BdRate bd_rate(const std::vector<RdPoint>& ref, const std::vector<RdPoint>& test) {
  BdRate out;
  const std::vector<RdPoint> r = rd_envelope(ref), t = rd_envelope(test);
  if (!common_range(r, t, &out)) return out;
  const Poly pr = fit(r), pt = fit(t);
  const double span = out.psnr_hi - out.psnr_lo;
  const double diff = (pt.integral(out.psnr_lo, out.psnr_hi) - pr.integral(out.psnr_lo, out.psnr_hi)) / span;
  out.percent = 100 * (std::exp(diff) - 1);
  out.ok = true;
  return out;
}

BdRate bd_rate_piecewise(const std::vector<RdPoint>& ref, const std::vector<RdPoint>& test) {
  BdRate out;
  const std::vector<RdPoint> r = rd_envelope(ref), t = rd_envelope(test);
  if (!common_range(r, t, &out)) return out;
  const MonotoneCubic fr = log_rate_interpolant(r), ft = log_rate_interpolant(t);
  // Composite Simpson: the integrands are piecewise cubic, so 4096 panels leave only the
  // error of the panels that straddle a knot, far below the printed precision.
  const int n = 4096;
  const double h = (out.psnr_hi - out.psnr_lo) / n;
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const double x = i == n ? out.psnr_hi : out.psnr_lo + i * h;
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += w * (ft(x) - fr(x));
  }
  const double diff = s * h / 3 / (out.psnr_hi - out.psnr_lo);
  out.percent = 100 * (std::exp(diff) - 1);
  out.ok = true;
  return out;
}

std::optional<double> rate_at_psnr(const std::vector<RdPoint>& curve, double psnr) {
  const std::vector<RdPoint> e = rd_envelope(curve);
  if (e.empty() || !std::isfinite(psnr)) return std::nullopt;
  if (e.size() == 1) return psnr == e[0].psnr ? std::optional<double>(e[0].rate) : std::nullopt;
  if (psnr < e.front().psnr || psnr > e.back().psnr) return std::nullopt;
  return std::exp(log_rate_interpolant(e)(psnr));
}

}  // namespace nmsh
