// Rate-distortion curve arithmetic for comparing codecs at equal quality:
// the Bjøntegaard delta rate (VCEG-M33) and the rate a curve needs for a given PSNR.
//
// A curve is a set of (rate, PSNR) points in any order; rate is in any positive unit
// (bytes, bits/vertex): only ratios matter. Every function first reduces the points to
// their lower envelope (rd_envelope): the points that no other point beats on both rate
// and PSNR. So a parameter grid (levels x quality) can be passed as is, and a codec is
// credited with its best setting for each quality, as an encoder choosing settings would.
// Points with non-finite values or rate <= 0 are dropped.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace nmsh {

struct RdPoint {
  double rate = 0;  // > 0
  double psnr = 0;  // dB
};

// Lower envelope, sorted by rate: rate and PSNR both strictly increasing.
std::vector<RdPoint> rd_envelope(const std::vector<RdPoint>& points);

struct BdRate {
  bool ok = false;
  double percent = 0;             // mean rate change of `test` vs `ref`: -50 = half the rate
  double psnr_lo = 0, psnr_hi = 0;  // the common PSNR range integrated over
  std::string why;                // when !ok: "no common PSNR range", "fewer than 2 points"
};

// Standard Bjøntegaard delta rate: per curve, a least-squares polynomial of ln(rate) in PSNR
// (cubic; degree n-1 for curves of n < 4 envelope points), both integrated over the common
// PSNR range; percent = 100 (exp(mean difference) - 1).
BdRate bd_rate(const std::vector<RdPoint>& ref, const std::vector<RdPoint>& test);

// The same average, but of the piecewise monotone cubic interpolants of rate_at_psnr (which
// pass through every envelope point): a check on the cubic fit, which can swing between
// distant points of long curves.
BdRate bd_rate_piecewise(const std::vector<RdPoint>& ref, const std::vector<RdPoint>& test);

// Rate the curve needs for `psnr`: monotone piecewise-cubic (Fritsch-Carlson) Hermite
// interpolation of ln(rate) as a function of PSNR through the envelope points, so it is
// exact at the points, never overshoots between them, and exact on data whose ln(rate) is
// linear in PSNR. nullopt outside the envelope's PSNR range (no extrapolation) or with
// fewer than 2 envelope points (1 point: only at exactly its PSNR).
std::optional<double> rate_at_psnr(const std::vector<RdPoint>& curve, double psnr);

}  // namespace nmsh
