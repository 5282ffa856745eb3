// Shared pieces of the mesh readers (mesh_io_*.cpp): number parsing, a text cursor,
// polygon triangulation with bounds checks. Internal: not installed, not for other modules.
#pragma once
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "common/mesh.h"

namespace nmsh::io {

// One-line error "name: message"; always returns false so readers can `return fail(...)`.
inline bool fail(std::string& error, const std::string& name, const std::string& msg) {
  error = name + ": " + msg;
  return false;
}

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Number parsers over [p, end): on success advance p past the number. They accept a
// leading '+', which std::from_chars does not. No locale, no allocation.
inline bool parse_double(const char*& p, const char* end, double& v) {
  const char* s = p;
  if (s < end && *s == '+') ++s;
  auto r = std::from_chars(s, end, v, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow/underflow: from_chars leaves v unchanged. Treat as infinite/zero so the
    // caller's finiteness check names the problem instead of "bad number".
    v = (*s == '-') ? -HUGE_VAL : HUGE_VAL;
    const char* q = s;
    while (q < end && !is_space(*q)) ++q;
    // Distinguish tiny (e-400) from huge (e400): an exponent with '-' means underflow.
    for (const char* e = s; e < q; ++e)
      if ((*e == 'e' || *e == 'E') && e + 1 < q && e[1] == '-') v = 0.0;
    p = r.ptr;
    return true;
  }
  if (r.ec != std::errc()) return false;
  p = r.ptr;
  return true;
}

inline bool parse_int64(const char*& p, const char* end, int64_t& v) {
  const char* s = p;
  if (s < end && *s == '+') ++s;
  auto r = std::from_chars(s, end, v);
  if (r.ec != std::errc()) return false;
  p = r.ptr;
  return true;
}

// Cursor over whitespace-separated tokens; `#` starts a comment to end of line when
// `hash_comments` (OFF). Tracks line numbers for messages.
struct TextCursor {
  const char* p;
  const char* end;
  bool hash_comments = false;
  size_t line = 1;

  void skip_space() {
    while (p < end) {
      char c = *p;
      if (c == '\n') { ++line; ++p; }
      else if (is_blank(c)) ++p;
      else if (hash_comments && c == '#') { while (p < end && *p != '\n') ++p; }
      else break;
    }
  }
  // Skip blanks on the current line only (stops at '\n' or end).
  void skip_blank() { while (p < end && is_blank(*p)) ++p; }
  bool at_line_end() const { return p >= end || *p == '\n' || (hash_comments && *p == '#'); }
  void skip_line() {
    while (p < end && *p != '\n') ++p;
    if (p < end) { ++p; ++line; }
  }
  std::string_view token() {
    skip_space();
    const char* s = p;
    while (p < end && !is_space(*p)) ++p;
    return {s, size_t(p - s)};
  }
  // A number must end at whitespace/end (so "1.5abc" is an error, not 1.5).
  bool number_ends_here() const { return p >= end || is_space(*p) || (hash_comments && *p == '#'); }
  bool next_double(double& v) {
    skip_space();
    return parse_double(p, end, v) && number_ends_here();
  }
  bool next_int(int64_t& v) {
    skip_space();
    return parse_int64(p, end, v) && number_ends_here();
  }
  bool eof() { skip_space(); return p >= end; }
};

// Fan-triangulates polygon `idx` (0-based, already resolved) into `out`, checking that
// every index is below `num_vertices`. `face` numbers the polygon in messages.
inline bool add_polygon(const std::string& name, const int64_t* idx, size_t n, uint64_t num_vertices,
                        std::vector<Tri>& out, std::string& error, uint64_t face) {
  if (n < 3)
    return fail(error, name, "face " + std::to_string(face) + " has " + std::to_string(n) +
                                 " vertices (need at least 3)");
  for (size_t i = 0; i < n; ++i)
    if (idx[i] < 0 || uint64_t(idx[i]) >= num_vertices)
      return fail(error, name, "face " + std::to_string(face) + " references vertex " + std::to_string(idx[i]) +
                                   " out of range (" + std::to_string(num_vertices) + " vertices)");
  for (size_t i = 1; i + 1 < n; ++i)
    out.push_back(Tri{uint32_t(idx[0]), uint32_t(idx[i]), uint32_t(idx[i + 1])});
  return true;
}

inline bool check_finite(const std::string& name, const Vec3& p, size_t i, std::string& error) {
  if (is_finite(p)) return true;
  double bad = !std::isfinite(p.x) ? p.x : (!std::isfinite(p.y) ? p.y : p.z);
  return fail(error, name, "vertex " + std::to_string(i) + " has a non-finite coordinate (" +
                               (std::isnan(bad) ? "NaN" : "Inf") + ")");
}

// Largest vertex/face count accepted: indices are uint32.
constexpr uint64_t kMaxCount = 0xFFFFFFF0u;

bool read_ply(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error);
bool read_obj(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error);
bool read_off(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error);
bool read_stl(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error);

}  // namespace nmsh::io
