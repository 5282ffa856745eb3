#include "codec/param/param_stretch.h"

#include <algorithm>
#include <cmath>

#include "common/parallel.h"

namespace nmsh {

bool sander_singular_values(const Vec3& p0, const Vec3& p1, const Vec3& p2, const std::array<Vec2, 3>& q,
                            double* big, double* small) {
  const double A2 = orient2(q[0], q[1], q[2]);  // twice the signed area
  if (!(A2 > 0)) return false;
  // Partial derivatives of the linear map (s, t) -> surface (Sander et al. 2001, eq. 1).
  const Vec3 Ss = (p0 * (q[1].y - q[2].y) + p1 * (q[2].y - q[0].y) + p2 * (q[0].y - q[1].y)) * (1 / A2);
  const Vec3 St = (p0 * (q[2].x - q[1].x) + p1 * (q[0].x - q[2].x) + p2 * (q[1].x - q[0].x)) * (1 / A2);
  const double a = dot(Ss, Ss), b = dot(Ss, St), c = dot(St, St);
  const double disc = std::sqrt(std::max(0.0, (a - c) * (a - c) + 4 * b * b));
  *big = std::sqrt(0.5 * (a + c + disc));
  *small = std::sqrt(std::max(0.0, 0.5 * (a + c - disc)));
  return true;
}

namespace {

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) { return 0.5 * norm(cross(b - a, c - a)); }

// Weighted quantile: the smallest value whose cumulative weight reaches q of the total.
double weighted_quantile(std::vector<std::pair<double, double>>& vw, double q) {
  if (vw.empty()) return 0;
  std::sort(vw.begin(), vw.end());
  double total = 0;
  for (const auto& x : vw) total += x.second;
  double acc = 0;
  for (const auto& x : vw) {
    acc += x.second;
    if (acc >= q * total) return x.first;
  }
  return vw.back().first;
}

}  // namespace

uint32_t image_home_face(const BaseCharts& charts, uint32_t center, const Chart& fan, const std::array<Vec2, 3>& x,
                         uint32_t fallback) {
  const Vec2 q{(x[0].x + x[1].x + x[2].x) / 3, (x[0].y + x[1].y + x[2].y) / 3};
  ParamPoint p;
  if (center != BaseCharts::kNone) {
    double mb;
    charts.from_hinge(center, q, &p, &mb);
    return p.face;
  }
  return chart_locate(fan, q, &p, 1e300) ? p.face : fallback;
}

bool triangle_stretch(const Mesh& input, const BaseCharts& charts, const std::vector<ParamPoint>& params,
                      double unit, uint32_t t, Chart* scratch, double* big, double* small) {
  const size_t nf = charts.num_faces();
  const Tri& tri = input.triangles[t];
  const ParamPoint pts[3] = {params[tri[0]], params[tri[1]], params[tri[2]]};
  if (pts[0].face >= nf || pts[1].face >= nf || pts[2].face >= nf) return false;
  uint32_t center;
  std::array<Vec2, 3> x;
  const Vec3 &p0 = input.positions[tri[0]], &p1 = input.positions[tri[1]], &p2 = input.positions[tri[2]];
  if (!triangle_chart_image(charts, pts, &center, &x, scratch) || !sander_singular_values(p0, p1, p2, x, big, small))
    return false;
  // Chart lengths -> face units: scale by sqrt(unit / area of the home face).
  const uint32_t home = image_home_face(charts, center, *scratch, x, pts[0].face);
  const auto& L = charts.layout(home);
  const double fa = 0.5 * std::fabs(orient2(L[0], L[1], L[2]));
  if (!(fa > 0)) return false;
  const double s = std::sqrt(fa / unit);  // parameter lengths shrink by 1/s: Gamma grows by s
  *big *= s, *small *= s;
  return true;
}

double face_unit_area(const Mesh& input, const BaseCharts& charts) {
  double surface = 0;
  for (const Tri& t : input.triangles)
    surface += triangle_area(input.positions[t[0]], input.positions[t[1]], input.positions[t[2]]);
  return charts.num_faces() ? surface / double(charts.num_faces()) : 0;
}

StretchStats measure_stretch(const Mesh& input, const BaseCharts& charts, const std::vector<ParamPoint>& params) {
  StretchStats st;
  const size_t nf = charts.num_faces();
  if (nf == 0 || input.triangles.empty()) return st;
  const double unit = face_unit_area(input, charts);  // face-unit area of every base face
  std::vector<std::pair<double, double>> rho, gam;
  rho.reserve(input.triangles.size());
  gam.reserve(input.triangles.size());
  double l2sum = 0, wsum = 0, over4 = 0;
  // Each triangle's singular values on every core, then the sums in index order as before.
  const size_t nt = input.triangles.size();
  std::vector<std::array<double, 2>> sv(nt);
  std::vector<uint8_t> ok(nt, 0);
  parallel_for(nt, 0, [&](size_t b, size_t e) {
    Chart scratch;
    for (size_t t = b; t < e; ++t)
      ok[t] = triangle_stretch(input, charts, params, unit, uint32_t(t), &scratch, &sv[t][0], &sv[t][1]);
  }, 1024);
  for (uint32_t t = 0; t < nt; ++t) {
    const double G = sv[t][0], g = sv[t][1];
    if (!ok[t]) {
      ++st.skipped;
      continue;
    }
    const Tri& tri = input.triangles[t];
    const Vec3 &p0 = input.positions[tri[0]], &p1 = input.positions[tri[1]], &p2 = input.positions[tri[2]];
    const double w = triangle_area(p0, p1, p2);
    const double r = G * g;
    rho.push_back({r, w});
    gam.push_back({G, w});
    l2sum += w * 0.5 * (G * G + g * g);
    wsum += w;
    if (r > 4) over4 += w;
    st.linf_max = std::max(st.linf_max, G);
    st.area_max = std::max({st.area_max, r, r > 0 ? 1 / r : 0.0});
    ++st.measured;
  }
  if (wsum > 0) {
    st.l2 = std::sqrt(l2sum / wsum);
    st.area_over4_fraction = over4 / wsum;
  }
  st.area_median = weighted_quantile(rho, 0.5);
  st.area_p99 = weighted_quantile(rho, 0.99);
  st.linf_median = weighted_quantile(gam, 0.5);
  st.linf_p99 = weighted_quantile(gam, 0.99);
  return st;
}

}  // namespace nmsh
