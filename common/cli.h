// Shared by the command-line tools: the one-line failure convention
// ("tool: error: ...", exit 1) and strict parsing of numeric option values.
#pragma once
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace nmsh::cli {

// Name printed in front of errors; set once at the top of main().
inline std::string& program_name() {
  static std::string name = "nmsh";
  return name;
}

[[noreturn]] inline void fail(const std::string& msg) {
  std::fprintf(stderr, "%s: error: %s\n", program_name().c_str(), msg.c_str());
  std::exit(1);
}

// The whole of `v` must be a number; `opt` names the option in the message.
inline double number(const std::string& opt, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(x)) fail(opt + " needs a number, got '" + v + "'");
  return x;
}

// --threads N: worker threads, 0 (every core, the tools' default) .. 1024. Checked
// before the cast; the output never depends on it.
inline int threads(const std::string& opt, const std::string& v) {
  const double x = number(opt, v);
  if (!(x >= 0 && x <= 1024) || x != std::floor(x)) fail(opt + " must be an integer in 0..1024 (0: every core)");
  return static_cast<int>(x);
}

}  // namespace nmsh::cli
