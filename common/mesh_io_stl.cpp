// STL reader, ASCII and binary. STL stores three positions per facet and no sharing, so
// exactly equal positions are welded into one vertex (first occurrence order) to give an
// indexed mesh. Nothing else is merged: nearly equal positions stay distinct.
#include <unordered_map>

#include "common/mesh_io_internal.h"

namespace nmsh::io {
namespace {

struct PosHash {
  size_t operator()(const Vec3& v) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (double d : {v.x, v.y, v.z}) {
      uint64_t u;
      std::memcpy(&u, &d, 8);
      h ^= u + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdull;
    }
    return size_t(h ^ (h >> 33));
  }
};

// Welds the facet-corner positions `corners` (3 per triangle, already finite).
void weld(const std::vector<Vec3>& corners, Mesh& out) {
  std::unordered_map<Vec3, uint32_t, PosHash> index;
  index.reserve(corners.size() / 2 + 1);
  out.positions.clear();
  out.triangles.resize(corners.size() / 3);
  for (size_t i = 0; i < corners.size(); ++i) {
    Vec3 p = corners[i];
    // -0.0 == 0.0 but hashes differently: canonicalize so equal positions weld.
    if (p.x == 0) p.x = 0;
    if (p.y == 0) p.y = 0;
    if (p.z == 0) p.z = 0;
    auto [it, inserted] = index.try_emplace(p, uint32_t(out.positions.size()));
    if (inserted) out.positions.push_back(p);
    out.triangles[i / 3][i % 3] = it->second;
  }
}

bool read_binary(const std::string& name, const unsigned char* data, size_t size, Mesh& out, std::string& error) {
  uint32_t n;
  std::memcpy(&n, data + 80, 4);  // little-endian on every supported host
  if (uint64_t(n) * 50 != size - 84)
    return fail(error, name, "binary STL declares " + std::to_string(n) + " triangles (" +
                                 std::to_string(84 + uint64_t(n) * 50) + " bytes) but the file has " +
                                 std::to_string(size) + " bytes");
  std::vector<Vec3> corners(size_t(n) * 3);
  const unsigned char* p = data + 84;
  for (uint32_t t = 0; t < n; ++t, p += 50) {
    float f[9];
    std::memcpy(f, p + 12, 36);  // skip the facet normal
    for (int k = 0; k < 3; ++k) {
      Vec3 v{f[3 * k], f[3 * k + 1], f[3 * k + 2]};
      if (!is_finite(v))
        return fail(error, name, "triangle " + std::to_string(t) + " has a non-finite coordinate (" +
                                     (std::isnan(v.x + v.y + v.z) ? "NaN" : "Inf") + ")");
      corners[size_t(t) * 3 + k] = v;
    }
  }
  weld(corners, out);
  return true;
}

bool read_ascii(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error) {
  TextCursor c{data, data + size};
  std::vector<Vec3> corners, poly;
  if (c.token() != "solid") return fail(error, name, "ASCII STL must start with 'solid'");
  c.skip_line();  // the solid's name
  bool in_loop = false, ended = false;
  size_t facets = 0;
  while (!c.eof()) {
    const size_t line = c.line;
    std::string_view w = c.token();
    auto bad = [&](const std::string& what) {
      return fail(error, name, "line " + std::to_string(line) + ": " + what);
    };
    if (w == "facet") {
      c.skip_line();  // "normal nx ny nz": recomputed from positions when needed
    } else if (w == "outer") {
      if (c.token() != "loop") return bad("expected 'outer loop'");
      in_loop = true;
      poly.clear();
    } else if (w == "vertex") {
      if (!in_loop) return bad("vertex outside 'outer loop'");
      Vec3 v;
      if (!c.next_double(v.x) || !c.next_double(v.y) || !c.next_double(v.z)) return bad("bad vertex coordinates");
      if (!is_finite(v))
        return bad(std::string("vertex has a non-finite coordinate (") + (std::isnan(v.x + v.y + v.z) ? "NaN" : "Inf") + ")");
      poly.push_back(v);
    } else if (w == "endloop") {
      if (!in_loop) return bad("'endloop' without 'outer loop'");
      if (poly.size() < 3) return bad("facet has " + std::to_string(poly.size()) + " vertices (need at least 3)");
      for (size_t k = 1; k + 1 < poly.size(); ++k) {
        corners.push_back(poly[0]);
        corners.push_back(poly[k]);
        corners.push_back(poly[k + 1]);
      }
      in_loop = false;
      ++facets;
    } else if (w == "endfacet") {
    } else if (w == "endsolid") {
      ended = true;
      c.skip_line();
      // Some exporters concatenate several solids.
      if (!c.eof()) {
        if (c.token() != "solid") return bad("text after 'endsolid'");
        c.skip_line();
        ended = false;
      }
    } else {
      return bad("unexpected '" + std::string(w.substr(0, 40)) + "' in ASCII STL");
    }
  }
  if (in_loop || !ended) return fail(error, name, "truncated ASCII STL (no 'endsolid')");
  if (facets == 0) return fail(error, name, "ASCII STL has no facets");
  weld(corners, out);
  return true;
}

}  // namespace

bool read_stl(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error) {
  out = Mesh{};
  if (size == 0) return fail(error, name, "empty file");
  const auto* u = reinterpret_cast<const unsigned char*>(data);
  // Binary files may also begin with "solid" (some exporters write it into the 80-byte
  // header), so a size that matches the binary layout exactly wins.
  if (size >= 84) {
    uint32_t n;
    std::memcpy(&n, u + 80, 4);
    if (uint64_t(n) * 50 == size - 84) return read_binary(name, u, size, out, error);
  }
  TextCursor c{data, data + size};
  if (c.token() == "solid") return read_ascii(name, data, size, out, error);
  if (size < 84) return fail(error, name, "too short for a binary STL (" + std::to_string(size) + " bytes)");
  return read_binary(name, u, size, out, error);
}

}  // namespace nmsh::io
