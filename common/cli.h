// Shared by the command-line tools: the one-line failure convention
// ("tool: error: ...", exit 1) and strict parsing of option values. Every value is
// checked whole and range-checked before any conversion, so `--levels 1e10` or
// `-q banana` is a one-line error, never undefined behaviour or a silent default.
#pragma once
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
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

// The value of option argv[i] (the next argument; i advances to it), or a one-line
// error when the option ends the command line.
inline std::string option_value(int argc, char** argv, int& i) {
  if (i + 1 >= argc) fail(std::string("option ") + argv[i] + " needs a value");
  return argv[++i];
}

// The whole of `v` must be a finite number; `opt` names the option in the message.
inline double number(const std::string& opt, const std::string& v) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(x) || errno == ERANGE) fail(opt + " needs a number, got '" + v + "'");
  return x;
}

// A finite number in [lo, hi].
inline double number(const std::string& opt, const std::string& v, double lo, double hi) {
  const double x = number(opt, v);
  if (!(x >= lo && x <= hi)) fail(opt + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + v + "'");
  return x;
}

// The whole of `v` must be a decimal integer in [lo, hi] ("1e10", "2.5", "0x10" and
// out-of-range values are refused before anything is cast).
inline long long integer(const std::string& opt, const std::string& v, long long lo, long long hi) {
  std::string range = "[";  // built by appending: GCC 12 warns falsely (-Wrestrict) on "[" + string
  range += std::to_string(lo) + ", " + std::to_string(hi) + "]";
  size_t i = (!v.empty() && (v[0] == '-' || v[0] == '+')) ? 1 : 0;
  bool digits = i < v.size();
  for (size_t k = i; k < v.size(); ++k) digits = digits && v[k] >= '0' && v[k] <= '9';
  if (!digits) fail(opt + " needs an integer in " + range + ", got '" + v + "'");
  errno = 0;
  const long long x = std::strtoll(v.c_str(), nullptr, 10);
  if (errno == ERANGE || x < lo || x > hi) fail(opt + " must be an integer in " + range + ", got '" + v + "'");
  return x;
}

// An int option: integer() within [lo, hi], which must fit an int.
inline int int_option(const std::string& opt, const std::string& v, int lo, int hi) {
  return static_cast<int>(integer(opt, v, lo, hi));
}

// A byte count: a decimal integer with an optional binary suffix K, M, G or T (KiB...),
// at least `lo`, at most 2^62.
inline uint64_t byte_size(const std::string& opt, const std::string& v, uint64_t lo) {
  std::string digits = v;
  int shift = 0;
  if (!digits.empty()) {
    const char s = digits.back();
    shift = s == 'K' || s == 'k' ? 10 : s == 'M' || s == 'm' ? 20 : s == 'G' || s == 'g' ? 30 : s == 'T' || s == 't' ? 40 : 0;
    if (shift) digits.pop_back();
  }
  const long long kMax = (long long)1 << 62;
  const std::string what = opt + " needs a byte count (e.g. 512M, 4G) of at least " + std::to_string(lo) + ", got '" + v + "'";
  bool ok = !digits.empty();
  for (char c : digits) ok = ok && c >= '0' && c <= '9';
  if (!ok) fail(what);
  errno = 0;
  const long long x = std::strtoll(digits.c_str(), nullptr, 10);
  if (errno == ERANGE || x > (kMax >> shift)) fail(what);
  const uint64_t bytes = uint64_t(x) << shift;
  if (bytes < lo) fail(what);
  return bytes;
}

// `v` must be one of `names`; returns its index ("--method must be one of inm, vnm, vvm").
inline int choice(const std::string& opt, const std::string& v, std::initializer_list<const char*> names) {
  int i = 0;
  std::string list;
  for (const char* n : names) {
    if (v == n) return i;
    list += (i++ ? ", " : "") + std::string(n);
  }
  fail(opt + " must be one of " + list + ", got '" + v + "'");
}

// --threads N: worker threads, 0 (every core, the tools' default) .. 1024. Checked
// before the cast; the output never depends on it.
inline int threads(const std::string& opt, const std::string& v) {
  const double x = number(opt, v);
  if (!(x >= 0 && x <= 1024) || x != std::floor(x)) fail(opt + " must be an integer in 0..1024 (0: every core)");
  return static_cast<int>(x);
}

}  // namespace nmsh::cli
