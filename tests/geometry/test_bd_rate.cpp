// Known-answer tests of the BD-rate and curve interpolation arithmetic.
// bd_rate lives in nmsh_baseline (with Draco), which the geometry tests do not link; the
// arithmetic itself depends on nothing, so it is compiled into this test directly.
#include <doctest/doctest.h>

#include <cmath>

#include "codec/baseline/bd_rate.cpp"

using namespace nmsh;

namespace {

// ln(rate) = cubic in PSNR, strictly increasing (derivative 0.05 + 3e-4 (x-60)^2 > 0).
double true_log_rate(double psnr) {
  const double u = psnr - 60;
  return 0.1 + 0.05 * psnr + 1e-4 * u * u * u;
}

std::vector<RdPoint> sample_curve(const std::vector<double>& psnrs, double rate_scale) {
  std::vector<RdPoint> c;
  for (double p : psnrs) c.push_back({rate_scale * std::exp(true_log_rate(p)), p});
  return c;
}

const std::vector<RdPoint> kDraco = {{5.9, 64.3}, {6.8, 70.5}, {7.7, 76.7}, {9.2, 82.8}, {11.2, 88.9}, {15.9, 100.9}};

std::vector<RdPoint> scaled(const std::vector<RdPoint>& c, double f) {
  std::vector<RdPoint> o = c;
  for (RdPoint& p : o) p.rate *= f;
  return o;
}

}  // namespace

TEST_CASE("bd_rate of a curve against itself is zero") {
  const BdRate r = bd_rate(kDraco, kDraco);
  REQUIRE(r.ok);
  CHECK(std::fabs(r.percent) < 1e-9);
  CHECK(r.psnr_lo == doctest::Approx(64.3));
  CHECK(r.psnr_hi == doctest::Approx(100.9));
  const BdRate p = bd_rate_piecewise(kDraco, kDraco);
  REQUIRE(p.ok);
  CHECK(std::fabs(p.percent) < 1e-9);
}

TEST_CASE("halving every rate gives -50 %, doubling +100 %") {
  for (auto f : {bd_rate, bd_rate_piecewise}) {
    const BdRate half = f(kDraco, scaled(kDraco, 0.5));
    REQUIRE(half.ok);
    CHECK(half.percent == doctest::Approx(-50).epsilon(1e-9));
    const BdRate twice = f(kDraco, scaled(kDraco, 2.0));
    REQUIRE(twice.ok);
    CHECK(twice.percent == doctest::Approx(100).epsilon(1e-9));
    // The sign convention: test against reference, not the other way round.
    CHECK(f(scaled(kDraco, 0.5), kDraco).percent == doctest::Approx(100).epsilon(1e-9));
  }
}

TEST_CASE("the cubic fit recovers a cubic log-rate curve from different PSNR samples") {
  // The two curves share no PSNR value and have different point counts, and the test
  // curve covers only part of the reference's range: the answer is still exactly -75 %
  // only if the least-squares cubic is solved correctly and integrated over the overlap.
  const auto ref = sample_curve({42, 47.5, 55, 61, 66.6, 73, 80, 88, 95}, 1.0);
  const auto test = sample_curve({50.3, 53, 58.1, 64, 69.9, 71.2, 77.7}, 0.25);
  const BdRate r = bd_rate(ref, test);
  REQUIRE(r.ok);
  CHECK(r.psnr_lo == doctest::Approx(50.3));
  CHECK(r.psnr_hi == doctest::Approx(77.7));
  CHECK(r.percent == doctest::Approx(-75).epsilon(1e-7));
  // The piecewise interpolants are not exact on a cubic, but close on dense samples.
  const BdRate p = bd_rate_piecewise(ref, test);
  REQUIRE(p.ok);
  CHECK(p.percent == doctest::Approx(-75).epsilon(0.01));
}

TEST_CASE("bd_rate with fewer than four points fits a lower degree") {
  // Three points of a quadratic ln(rate): a degree-2 fit is exact, so -50 % exactly.
  auto quad = [](double x, double f) { return RdPoint{f * std::exp(0.01 * x * x / 10 + 0.02 * x), x}; };
  const std::vector<RdPoint> a = {quad(50, 1), quad(60, 1), quad(75, 1)};
  const std::vector<RdPoint> b = {quad(52, 0.5), quad(58, 0.5), quad(70, 0.5)};
  const BdRate r = bd_rate(a, b);
  REQUIRE(r.ok);
  CHECK(r.percent == doctest::Approx(-50).epsilon(1e-9));
}

TEST_CASE("curves without a common PSNR range have no bd_rate") {
  const std::vector<RdPoint> low = {{1, 40}, {2, 50}}, high = {{3, 55}, {6, 70}};
  const BdRate r = bd_rate(low, high);
  CHECK_FALSE(r.ok);
  CHECK(r.why == "no common PSNR range");
  const BdRate one = bd_rate(low, {{3, 45}});
  CHECK_FALSE(one.ok);
  CHECK(one.why == "fewer than 2 points on a curve");
  CHECK_FALSE(bd_rate_piecewise(low, high).ok);
}

TEST_CASE("dominated points do not change the envelope, the interpolation or the bd_rate") {
  std::vector<RdPoint> grid = kDraco;
  grid.push_back({8.0, 70.0});    // more rate and less PSNR than (7.7, 76.7)
  grid.push_back({16.0, 100.9});  // same PSNR as the last point, more rate
  grid.push_back({-1.0, 90.0});   // invalid rate
  grid.push_back({4.0, NAN});     // invalid PSNR
  const auto e = rd_envelope(grid);
  REQUIRE(e.size() == kDraco.size());
  for (size_t i = 0; i < e.size(); ++i) {
    CHECK(e[i].rate == kDraco[i].rate);
    CHECK(e[i].psnr == kDraco[i].psnr);
  }
  CHECK(std::fabs(bd_rate(kDraco, grid).percent) < 1e-9);
  CHECK(*rate_at_psnr(grid, 73) == doctest::Approx(*rate_at_psnr(kDraco, 73)).epsilon(1e-12));
  // Input order does not matter.
  const std::vector<RdPoint> reversed(kDraco.rbegin(), kDraco.rend());
  CHECK(*rate_at_psnr(reversed, 80) == doctest::Approx(*rate_at_psnr(kDraco, 80)).epsilon(1e-12));
}

TEST_CASE("rate_at_psnr is exact on log-linear data and at the points") {
  // ln(rate) = -3 + 0.08 psnr at unevenly spaced points: a monotone cubic reproduces a
  // straight line exactly (a piecewise-linear interpolation of rate itself would not).
  std::vector<RdPoint> c;
  for (double p : {40.0, 44.0, 52.5, 53.0, 67.0, 90.0}) c.push_back({std::exp(-3 + 0.08 * p), p});
  for (double p : {40.0, 41.7, 47.0, 52.7, 60.0, 66.99, 80.0, 90.0})
    CHECK(*rate_at_psnr(c, p) == doctest::Approx(std::exp(-3 + 0.08 * p)).epsilon(1e-12));
  for (const RdPoint& q : kDraco) CHECK(*rate_at_psnr(kDraco, q.psnr) == doctest::Approx(q.rate).epsilon(1e-12));
}

TEST_CASE("rate_at_psnr does not extrapolate") {
  CHECK_FALSE(rate_at_psnr(kDraco, 64.29).has_value());
  CHECK_FALSE(rate_at_psnr(kDraco, 100.91).has_value());
  CHECK_FALSE(rate_at_psnr({}, 60).has_value());
  CHECK_FALSE(rate_at_psnr({{2, 50}}, 60).has_value());
  CHECK(*rate_at_psnr({{2, 50}}, 50) == 2);
}

TEST_CASE("rate_at_psnr never overshoots between points") {
  // A sharp knee: a cubic spline would dip below 1 or rise above 100 near it.
  const std::vector<RdPoint> knee = {{1, 40}, {1.01, 60}, {1.02, 61}, {100, 62}, {101, 80}};
  const auto e = rd_envelope(knee);
  for (size_t k = 0; k + 1 < e.size(); ++k)
    for (int i = 1; i < 100; ++i) {
      const double p = e[k].psnr + (e[k + 1].psnr - e[k].psnr) * i / 100.0;
      const double r = *rate_at_psnr(knee, p);
      CHECK(r >= e[k].rate * (1 - 1e-12));
      CHECK(r <= e[k + 1].rate * (1 + 1e-12));
    }
}
