// -q's choice among measured trials (rate_control.h quality_prefers): the nearest the aim
// within the tolerance, else the quality asked for and more, and never a file that another
// beats on both bytes and PSNR.
#include <doctest/doctest.h>

#include <vector>

#include "codec/encode/rate_control.h"

using namespace nmsh;

namespace {

RateTrial trial(uint64_t bytes, double psnr) {
  RateTrial t;
  t.levels = 1;
  t.bytes = bytes;
  t.psnr = psnr;
  return t;
}

// The trials offered in order, kept as the controller keeps them.
RateTrial choose(const std::vector<RateTrial>& trials, double aim) {
  RateTrial kept = trials.front();
  for (size_t i = 1; i < trials.size(); ++i)
    if (quality_prefers(trials[i], kept, aim)) kept = trials[i];
  return kept;
}

}  // namespace

TEST_CASE("a smaller file at a higher PSNR wins over the one nearer the aim") {
  // nmenc -q 60 (aim 76 dB) on a 49-vertex OpenSCAD part coded as its own base: PSNR is not
  // monotone in the step, and no trial landed. Nearest the aim was 219 bytes at 73.40 dB.
  const std::vector<RateTrial> trials = {trial(227, 80.62), trial(218, 72.43), trial(222, 80.60),
                                         trial(218, 78.90), trial(219, 73.40)};
  const RateTrial c = choose(trials, 76.0);
  CHECK(c.bytes == 218);
  CHECK(c.psnr == doctest::Approx(78.90));
}

TEST_CASE("a trial that lands stays unless another lands nearer the aim") {
  CHECK(choose({trial(500, 76.3), trial(400, 79.0)}, 76.0).psnr == doctest::Approx(76.3));
  CHECK(choose({trial(500, 76.3), trial(480, 76.1)}, 76.0).psnr == doctest::Approx(76.1));
  // Within the window a file with no more bytes and a higher PSNR wins though farther from
  // the aim, and the nearer one loses to it.
  CHECK(choose({trial(500, 75.9), trial(480, 76.4)}, 76.0).psnr == doctest::Approx(76.4));
  CHECK(choose({trial(500, 76.3), trial(520, 76.1)}, 76.0).psnr == doctest::Approx(76.3));
}

TEST_CASE("out of the window, the quality asked for comes before the nearer shortfall") {
  // 77.0 is 1.0 dB above, 75.2 only 0.8 below: the file above wins although it is larger.
  CHECK(choose({trial(300, 75.2), trial(340, 77.0)}, 76.0).psnr == doctest::Approx(77.0));
  CHECK(choose({trial(340, 77.0), trial(300, 75.2)}, 76.0).psnr == doctest::Approx(77.0));
  // Among files above the window, the nearest; among files below, the nearest.
  CHECK(choose({trial(400, 79.0), trial(380, 77.5)}, 76.0).psnr == doctest::Approx(77.5));
  CHECK(choose({trial(200, 72.0), trial(210, 74.0)}, 76.0).psnr == doctest::Approx(74.0));
}
