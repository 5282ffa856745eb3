// OBJ reader: `v x y z [w ...]` and `f` with v, v/vt, v//vn, v/vt/vn corners (1-based,
// negative = relative to the vertices read so far). Every other line is ignored.
#include "common/mesh_io_internal.h"

namespace nmsh::io {

bool read_obj(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error) {
  out = Mesh{};
  const char* p = data;
  const char* const end = data + size;
  size_t line = 0;
  std::vector<int64_t> poly;
  // Forward references (a face using a vertex defined later) are legal OBJ, so the
  // range check of positive indices waits until the end; remember the worst one.
  int64_t max_index = -1;
  size_t max_index_line = 0;
  bool any_content = false;

  while (p < end) {
    ++line;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    if (!eol) eol = end;
    const char* q = p;
    while (q < eol && is_blank(*q)) ++q;
    auto bad = [&](const std::string& what) {
      return fail(error, name, "line " + std::to_string(line) + ": " + what);
    };
    if (q + 1 < eol && q[0] == 'v' && is_blank(q[1])) {
      any_content = true;
      ++q;
      double xyz[3];
      for (double& c : xyz) {
        while (q < eol && is_blank(*q)) ++q;
        if (q >= eol) return bad("vertex needs 3 coordinates");
        if (!parse_double(q, eol, c) || (q < eol && !is_space(*q))) return bad("bad vertex coordinate");
      }
      Vec3 v{xyz[0], xyz[1], xyz[2]};
      if (!is_finite(v)) return bad("vertex " + std::to_string(out.positions.size()) + " has a non-finite coordinate (" +
                                    (std::isnan(xyz[0] + xyz[1] + xyz[2]) ? "NaN" : "Inf") + ")");
      if (out.positions.size() >= kMaxCount) return bad("too many vertices");
      out.positions.push_back(v);
    } else if (q + 1 < eol && q[0] == 'f' && is_blank(q[1])) {
      any_content = true;
      ++q;
      poly.clear();
      for (;;) {
        while (q < eol && is_blank(*q)) ++q;
        if (q >= eol) break;
        int64_t i;
        if (!parse_int64(q, eol, i)) return bad("bad face index");
        // Skip /vt/vn: texture and normal indices are not needed.
        while (q < eol && *q == '/') {
          ++q;
          int64_t dummy;
          if (q < eol && (*q == '-' || *q == '+' || (*q >= '0' && *q <= '9')) && !parse_int64(q, eol, dummy))
            return bad("bad face index");
        }
        if (q < eol && !is_blank(*q)) return bad("bad face index");
        if (i == 0) return bad("face index 0 (OBJ indices start at 1)");
        int64_t idx;
        if (i < 0) {
          idx = int64_t(out.positions.size()) + i;
          if (idx < 0) return bad("relative face index " + std::to_string(i) + " before the first vertex");
        } else {
          idx = i - 1;
          if (idx > max_index) { max_index = idx; max_index_line = line; }
        }
        poly.push_back(idx);
      }
      if (poly.size() < 3) return bad("face has " + std::to_string(poly.size()) + " vertices (need at least 3)");
      for (size_t k = 1; k + 1 < poly.size(); ++k)
        out.triangles.push_back(Tri{uint32_t(poly[0]), uint32_t(poly[k]), uint32_t(poly[k + 1])});
    } else if (q < eol && *q != '#' && *q != '\r') {
      // Unknown statements (vt, vn, g, o, s, usemtl, l, ...) are ignored, but a file of
      // binary garbage should not read as an empty OBJ: require printable text.
      for (const char* c = q; c < eol; ++c)
        if ((unsigned char)(*c) < 0x09 || *c == 0x7f) return bad("binary data in OBJ text");
    }
    p = eol < end ? eol + 1 : end;
  }
  if (max_index >= 0 && uint64_t(max_index) >= out.positions.size())
    return fail(error, name, "line " + std::to_string(max_index_line) + ": face references vertex " +
                                 std::to_string(max_index + 1) + " out of range (" +
                                 std::to_string(out.positions.size()) + " vertices)");
  if (!any_content) return fail(error, name, "no vertices or faces in OBJ file");
  return true;
}

}  // namespace nmsh::io
