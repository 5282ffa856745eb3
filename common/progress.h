// Progress of a long run: one line per stage on stderr, with the share of the work done
// so far and an ETA extrapolated from the time taken, e.g.
//   nmenc:  62% remesh level 6/6 (21.4 s, ETA 13 s)
// The caller says how far along each stage starts (its own estimate of the work);
// a disabled reporter prints nothing (--quiet, or stderr not a terminal without -v).
#pragma once
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace nmsh {

class Progress {
 public:
  Progress(std::string tool, bool enabled) : tool_(std::move(tool)), enabled_(enabled) {}

  // Stage `name` begins with `done` (0..1) of the whole work behind it.
  void stage(const std::string& name, double done) {
    if (!enabled_) return;
    done = std::clamp(done, 0.0, 1.0);
    const double t = elapsed();
    std::string eta = "ETA ?";
    if (done > 0.02 && t > 0.5) eta = "ETA " + seconds(t * (1 - done) / done);
    std::fprintf(stderr, "%s: %3.0f%% %s (%s, %s)\n", tool_.c_str(), 100 * done, name.c_str(), seconds(t).c_str(),
                 eta.c_str());
  }

  void done(const std::string& what) {
    if (enabled_) std::fprintf(stderr, "%s: 100%% %s (%s)\n", tool_.c_str(), what.c_str(), seconds(elapsed()).c_str());
  }

  bool enabled() const { return enabled_; }

  // Share of a pyramid's work done when level `level` (1..levels) starts: level l costs
  // about 4^l (its triangle count).
  static double level_share(int level, int levels) {
    double before = 0, total = 0;
    for (int l = 1; l <= levels; ++l) (l < level ? before : total) += std::ldexp(1.0, 2 * l);
    return before / (before + total);
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  static std::string seconds(double s) {
    char buf[32];
    if (s < 100) std::snprintf(buf, sizeof buf, "%.1f s", s);
    else std::snprintf(buf, sizeof buf, "%.0f min %02.0f s", std::floor(s / 60), s - 60 * std::floor(s / 60));
    return buf;
  }

  std::string tool_;
  bool enabled_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace nmsh
