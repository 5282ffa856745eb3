// OFF reader: optional `OFF` header (also COFF/NOFF/STOFF... whose extra per-vertex values
// are ignored), `#` comments anywhere, counts `V F E` (possibly on the header line), one
// vertex per line, then polygon faces `n i0 .. in-1 [colour]`.
#include "common/mesh_io_internal.h"

namespace nmsh::io {

bool read_off(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error) {
  out = Mesh{};
  TextCursor c{data, data + size};
  c.hash_comments = true;
  c.skip_space();
  if (c.p >= c.end) return fail(error, name, "empty OFF file");
  const char* start = c.p;
  std::string_view kw = c.token();
  if (kw.find("OFF") == std::string_view::npos && kw.find_first_not_of("+-0123456789") == std::string_view::npos) {
    c.p = start;  // no header keyword: the file starts with the counts
  } else {
    if (kw.size() < 3 || kw.substr(kw.size() - 3) != "OFF")
      return fail(error, name, "not an OFF file (header '" + std::string(kw.substr(0, 40)) + "')");
    for (char ch : kw.substr(0, kw.size() - 3))
      if (ch != 'C' && ch != 'N' && ch != 'S' && ch != 'T')
        return fail(error, name, "unsupported OFF variant '" + std::string(kw) + "' (only 3D OFF)");
    c.skip_blank();
    if (!c.at_line_end()) {
      const char* save = c.p;
      std::string_view w = c.token();
      if (w == "BINARY") return fail(error, name, "binary OFF is not supported");
      c.p = save;
    }
  }
  int64_t nv, nf;
  if (!c.next_int(nv) || !c.next_int(nf))
    return fail(error, name, "bad OFF counts (line " + std::to_string(c.line) + ")");
  if (nv < 0 || nf < 0) return fail(error, name, "negative OFF counts " + std::to_string(nv) + " " + std::to_string(nf));
  c.skip_line();  // edge count (unused) and anything else on the counts line
  // Each vertex needs 3 numbers and each face at least 4, each with a separator:
  // reject impossible counts before allocating.
  const uint64_t remaining = uint64_t(c.end - c.p);
  if (uint64_t(nv) > kMaxCount || uint64_t(nf) > kMaxCount || uint64_t(nv) * 6 + uint64_t(nf) * 8 > remaining + 2)
    return fail(error, name, "OFF counts " + std::to_string(nv) + " vertices, " + std::to_string(nf) +
                                 " faces exceed what the file (" + std::to_string(size) + " bytes) can hold");
  out.positions.resize(size_t(nv));
  for (int64_t i = 0; i < nv; ++i) {
    Vec3 v;
    if (!c.next_double(v.x) || !c.next_double(v.y) || !c.next_double(v.z))
      return fail(error, name, std::string(c.eof() ? "truncated" : "bad number in") + " OFF vertex " +
                                   std::to_string(i) + " of " + std::to_string(nv) + " (line " +
                                   std::to_string(c.line) + ")");
    if (!check_finite(name, v, size_t(i), error)) return false;
    out.positions[size_t(i)] = v;
    c.skip_line();  // colours, normals, texture coordinates of the variants
  }
  out.triangles.reserve(size_t(nf));
  std::vector<int64_t> poly;
  for (int64_t f = 0; f < nf; ++f) {
    int64_t n;
    auto bad = [&]() {
      return fail(error, name, std::string(c.eof() ? "truncated" : "bad number in") + " OFF face " +
                                   std::to_string(f) + " of " + std::to_string(nf) + " (line " +
                                   std::to_string(c.line) + ")");
    };
    if (!c.next_int(n)) return bad();
    if (n < 0 || uint64_t(n) > uint64_t(c.end - c.p)) return bad();
    poly.resize(size_t(n));
    for (int64_t& i : poly)
      if (!c.next_int(i)) return bad();
    if (!add_polygon(name, poly.data(), poly.size(), uint64_t(nv), out.triangles, error, uint64_t(f)))
      return false;
    c.skip_blank();
    if (!c.at_line_end()) c.skip_line();  // per-face colour
  }
  return true;
}

}  // namespace nmsh::io
