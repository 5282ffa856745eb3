// PLY reader: ASCII, binary_little_endian, binary_big_endian. Reads x y z (any numeric
// type) of `vertex` and the `vertex_indices` / `vertex_index` list of `face`; every other
// element and property is skipped by its declared size.
#include <algorithm>
#include <bit>
#include <string_view>

#include "common/mesh_io_internal.h"

namespace nmsh::io {
namespace {

enum class PType : uint8_t { None, I8, U8, I16, U16, I32, U32, F32, F64 };

PType ptype_from_name(std::string_view s) {
  if (s == "char" || s == "int8") return PType::I8;
  if (s == "uchar" || s == "uint8") return PType::U8;
  if (s == "short" || s == "int16") return PType::I16;
  if (s == "ushort" || s == "uint16") return PType::U16;
  if (s == "int" || s == "int32") return PType::I32;
  if (s == "uint" || s == "uint32") return PType::U32;
  if (s == "float" || s == "float32") return PType::F32;
  if (s == "double" || s == "float64") return PType::F64;
  return PType::None;
}

size_t ptype_size(PType t) {
  switch (t) {
    case PType::I8: case PType::U8: return 1;
    case PType::I16: case PType::U16: return 2;
    case PType::I32: case PType::U32: case PType::F32: return 4;
    case PType::F64: return 8;
    default: return 0;
  }
}

bool ptype_is_float(PType t) { return t == PType::F32 || t == PType::F64; }

struct Property {
  std::string name;
  PType type = PType::None;       // scalar type, or the list's item type
  PType count_type = PType::None; // list count type; None for scalars
  bool is_list() const { return count_type != PType::None; }
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
  bool fixed_size() const {
    for (const Property& p : props) if (p.is_list()) return false;
    return true;
  }
  size_t record_size() const {  // binary bytes per record (fixed-size elements)
    size_t s = 0;
    for (const Property& p : props) s += ptype_size(p.type);
    return s;
  }
  size_t min_record_size() const {  // lower bound with every list empty
    size_t s = 0;
    for (const Property& p : props) s += p.is_list() ? ptype_size(p.count_type) : ptype_size(p.type);
    return s;
  }
  int find(std::string_view n) const {
    for (size_t i = 0; i < props.size(); ++i) if (props[i].name == n) return int(i);
    return -1;
  }
};

enum class Format { Ascii, BinLE, BinBE };

// Binary value reader: fixed endianness, bounds already checked by the caller.
template <typename T>
T load(const unsigned char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (swap) {
    if constexpr (sizeof(T) == 2) { uint16_t u; std::memcpy(&u, &v, 2); u = uint16_t((u >> 8) | (u << 8)); std::memcpy(&v, &u, 2); }
    if constexpr (sizeof(T) == 4) { uint32_t u; std::memcpy(&u, &v, 4); u = __builtin_bswap32(u); std::memcpy(&v, &u, 4); }
    if constexpr (sizeof(T) == 8) { uint64_t u; std::memcpy(&u, &v, 8); u = __builtin_bswap64(u); std::memcpy(&v, &u, 8); }
  }
  return v;
}

double load_as_double(const unsigned char* p, PType t, bool swap) {
  switch (t) {
    case PType::I8: return double(int8_t(p[0]));
    case PType::U8: return double(p[0]);
    case PType::I16: return double(load<int16_t>(p, swap));
    case PType::U16: return double(load<uint16_t>(p, swap));
    case PType::I32: return double(load<int32_t>(p, swap));
    case PType::U32: return double(load<uint32_t>(p, swap));
    case PType::F32: return double(load<float>(p, swap));
    case PType::F64: return load<double>(p, swap);
    default: return 0;
  }
}

// Integer value of a list count or index; float-typed indices must be integral.
bool load_as_int(const unsigned char* p, PType t, bool swap, int64_t& v) {
  switch (t) {
    case PType::I8: v = int8_t(p[0]); return true;
    case PType::U8: v = p[0]; return true;
    case PType::I16: v = load<int16_t>(p, swap); return true;
    case PType::U16: v = load<uint16_t>(p, swap); return true;
    case PType::I32: v = load<int32_t>(p, swap); return true;
    case PType::U32: v = load<uint32_t>(p, swap); return true;
    default: {
      double d = load_as_double(p, t, swap);
      if (!(d >= -9e18 && d <= 9e18) || d != std::floor(d)) return false;
      v = int64_t(d);
      return true;
    }
  }
}

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  size_t data_offset = 0;
};

bool parse_header(const std::string& name, const char* data, size_t size, Header& h, std::string& error) {
  TextCursor c{data, data + size};
  // Header lines are short; scan for end_header inside a bounded window first so a
  // garbage file without it fails fast with a clear message.
  auto line_view = [&]() {
    const char* s = c.p;
    while (c.p < c.end && *c.p != '\n') ++c.p;
    std::string_view v(s, size_t(c.p - s));
    if (c.p < c.end) ++c.p;
    ++c.line;
    while (!v.empty() && (v.back() == '\r' || is_blank(v.back()))) v.remove_suffix(1);
    return v;
  };
  if (line_view() != "ply") return fail(error, name, "not a PLY file (missing 'ply' magic)");
  bool have_format = false;
  for (;;) {
    if (c.p >= c.end) return fail(error, name, "PLY header has no end_header");
    size_t lineno = c.line;
    std::string_view line = line_view();
    auto words = [](std::string_view l) {
      std::vector<std::string_view> w;
      size_t i = 0;
      while (i < l.size()) {
        while (i < l.size() && is_space(l[i])) ++i;
        size_t s = i;
        while (i < l.size() && !is_space(l[i])) ++i;
        if (i > s) w.push_back(l.substr(s, i - s));
      }
      return w;
    }(line);
    auto bad = [&](const std::string& what) {
      return fail(error, name, "bad PLY header line " + std::to_string(lineno) + ": " + what);
    };
    if (words.empty()) continue;
    const std::string_view kw = words[0];
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") break;
    if (kw == "format") {
      if (words.size() < 2) return bad("format needs a type");
      if (words[1] == "ascii") h.format = Format::Ascii;
      else if (words[1] == "binary_little_endian") h.format = Format::BinLE;
      else if (words[1] == "binary_big_endian") h.format = Format::BinBE;
      else return bad("unknown format '" + std::string(words[1]) + "'");
      have_format = true;
    } else if (kw == "element") {
      if (words.size() != 3) return bad("element needs a name and a count");
      const char* p = words[2].data();
      int64_t n;
      if (!parse_int64(p, words[2].data() + words[2].size(), n) || p != words[2].data() + words[2].size())
        return bad("element count '" + std::string(words[2]) + "' is not an integer");
      if (n < 0) return bad("negative element count " + std::to_string(n));
      if (uint64_t(n) > kMaxCount) return bad("element count " + std::to_string(n) + " is too large");
      h.elements.push_back({std::string(words[1]), uint64_t(n), {}});
    } else if (kw == "property") {
      if (h.elements.empty()) return bad("property before any element");
      Property prop;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5) return bad("list property needs count type, item type and name");
        prop.count_type = ptype_from_name(words[2]);
        prop.type = ptype_from_name(words[3]);
        prop.name = std::string(words[4]);
        if (prop.count_type == PType::None || prop.type == PType::None) return bad("unknown property type");
        if (ptype_is_float(prop.count_type)) return bad("list count type must be an integer type");
      } else {
        if (words.size() != 3) return bad("property needs a type and a name");
        prop.type = ptype_from_name(words[1]);
        prop.name = std::string(words[2]);
        if (prop.type == PType::None) return bad("unknown property type '" + std::string(words[1]) + "'");
      }
      h.elements.back().props.push_back(prop);
    }
    // Any other line is read as a comment: old exporters wrote free text into the header
    // (Blender 2.4x: "Created by Blender3D 247 ..."), and the data layout is fully given by
    // the format, element and property lines.
  }
  if (!have_format) return fail(error, name, "PLY header has no format line");
  h.data_offset = size_t(c.p - data);
  return true;
}

// Roles of one element's properties for the reader.
struct Roles {
  int x = -1, y = -1, z = -1;  // vertex element
  int indices = -1;            // face element
};

// ---------------------------------------------------------------------------- binary

bool read_binary(const std::string& name, const Header& h, const char* data, size_t size, Mesh& out,
                 std::string& error) {
  const bool swap = (h.format == Format::BinBE) != (std::endian::native == std::endian::big);
  const unsigned char* p = reinterpret_cast<const unsigned char*>(data) + h.data_offset;
  const unsigned char* end = reinterpret_cast<const unsigned char*>(data) + size;
  uint64_t num_vertices = 0;
  for (const Element& e : h.elements) if (e.name == "vertex") num_vertices = e.count;
  std::vector<int64_t> poly;

  for (const Element& e : h.elements) {
    const size_t remaining = size_t(end - p);
    const size_t min_rec = e.min_record_size();
    // Reject impossible counts before allocating anything for them.
    if (min_rec > 0 && e.count > remaining / min_rec)
      return fail(error, name, "truncated binary data: element '" + e.name + "' declares " + std::to_string(e.count) +
                                   " records of at least " + std::to_string(min_rec) + " bytes but only " +
                                   std::to_string(remaining) + " bytes remain");
    if (e.name == "vertex" && e.fixed_size()) {
      const int ix = e.find("x"), iy = e.find("y"), iz = e.find("z");
      if (ix < 0 || iy < 0 || iz < 0) return fail(error, name, "vertex element lacks x, y or z");
      size_t off[3] = {0, 0, 0};
      PType ty[3] = {e.props[ix].type, e.props[iy].type, e.props[iz].type};
      size_t o = 0;
      for (size_t i = 0; i < e.props.size(); ++i) {
        if (int(i) == ix) off[0] = o;
        if (int(i) == iy) off[1] = o;
        if (int(i) == iz) off[2] = o;
        o += ptype_size(e.props[i].type);
      }
      const size_t rec = o;
      out.positions.resize(e.count);
      const bool fast = !swap && ty[0] == PType::F32 && ty[1] == PType::F32 && ty[2] == PType::F32;
      for (uint64_t i = 0; i < e.count; ++i, p += rec) {
        Vec3 v;
        if (fast) {
          float f[3];
          std::memcpy(&f[0], p + off[0], 4);
          std::memcpy(&f[1], p + off[1], 4);
          std::memcpy(&f[2], p + off[2], 4);
          v = {f[0], f[1], f[2]};
        } else {
          v = {load_as_double(p + off[0], ty[0], swap), load_as_double(p + off[1], ty[1], swap),
               load_as_double(p + off[2], ty[2], swap)};
        }
        if (!check_finite(name, v, i, error)) return false;
        out.positions[i] = v;
      }
      continue;
    }
    const int ilist = (e.name == "face") ? std::max(e.find("vertex_indices"), e.find("vertex_index")) : -1;
    if (e.name == "face") {
      if (ilist < 0 || !e.props[ilist].is_list())
        return fail(error, name, "face element has no vertex_indices list");
      out.triangles.reserve(e.count);
    }
    if (e.name == "vertex") {
      // A vertex element with list properties: read generically below.
      if (e.find("x") < 0 || e.find("y") < 0 || e.find("z") < 0)
        return fail(error, name, "vertex element lacks x, y or z");
      out.positions.resize(e.count);
    }
    if (ilist < 0 && e.name != "vertex" && e.fixed_size()) {  // skip whole element
      p += e.count * e.record_size();  // bounded: count*rec <= remaining checked above
      continue;
    }
    for (uint64_t r = 0; r < e.count; ++r) {
      double xyz[3] = {0, 0, 0};
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& prop = e.props[k];
        if (!prop.is_list()) {
          const size_t s = ptype_size(prop.type);
          if (size_t(end - p) < s)
            return fail(error, name, "truncated binary data in element '" + e.name + "' at record " +
                                         std::to_string(r) + " of " + std::to_string(e.count));
          if (e.name == "vertex") {
            if (prop.name == "x") xyz[0] = load_as_double(p, prop.type, swap);
            else if (prop.name == "y") xyz[1] = load_as_double(p, prop.type, swap);
            else if (prop.name == "z") xyz[2] = load_as_double(p, prop.type, swap);
          }
          p += s;
          continue;
        }
        const size_t cs = ptype_size(prop.count_type), is = ptype_size(prop.type);
        int64_t n;
        if (size_t(end - p) < cs || !load_as_int(p, prop.count_type, swap, n))
          return fail(error, name, "truncated binary data in element '" + e.name + "' at record " +
                                       std::to_string(r) + " of " + std::to_string(e.count));
        p += cs;
        if (n < 0) return fail(error, name, "negative list length " + std::to_string(n) + " in element '" +
                                                e.name + "' record " + std::to_string(r));
        if (uint64_t(n) > size_t(end - p) / is)
          return fail(error, name, "truncated binary data in element '" + e.name + "' at record " +
                                       std::to_string(r) + " of " + std::to_string(e.count));
        if (int(k) == ilist) {
          poly.resize(size_t(n));
          for (int64_t j = 0; j < n; ++j, p += is)
            if (!load_as_int(p, prop.type, swap, poly[size_t(j)]))
              return fail(error, name, "face " + std::to_string(r) + " has a non-integer vertex index");
          if (!add_polygon(name, poly.data(), poly.size(), num_vertices, out.triangles, error,
                           r))
            return false;
        } else {
          p += size_t(n) * is;
        }
      }
      if (e.name == "vertex") {
        Vec3 v{xyz[0], xyz[1], xyz[2]};
        if (!check_finite(name, v, r, error)) return false;
        out.positions[r] = v;
      }
    }
  }
  return true;
}

// ---------------------------------------------------------------------------- ascii

bool read_ascii(const std::string& name, const Header& h, const char* data, size_t size, Mesh& out,
                std::string& error) {
  TextCursor c{data + h.data_offset, data + size};
  c.line += size_t(std::count(data, data + h.data_offset, '\n'));  // messages name the file's line
  uint64_t num_vertices = 0;
  for (const Element& e : h.elements) if (e.name == "vertex") num_vertices = e.count;
  std::vector<int64_t> poly;
  for (const Element& e : h.elements) {
    // Each value takes at least one character plus a separator.
    const size_t remaining = size_t(c.end - c.p);
    const size_t min_vals = std::max<size_t>(1, e.props.size());
    if (e.count > (remaining + 1) / (2 * min_vals))
      return fail(error, name, "truncated ASCII data: element '" + e.name + "' declares " + std::to_string(e.count) +
                                   " records but the file is only " + std::to_string(size) + " bytes");
    const bool is_vertex = e.name == "vertex";
    const int ilist = (e.name == "face") ? std::max(e.find("vertex_indices"), e.find("vertex_index")) : -1;
    if (is_vertex) {
      if (e.find("x") < 0 || e.find("y") < 0 || e.find("z") < 0)
        return fail(error, name, "vertex element lacks x, y or z");
      out.positions.resize(e.count);
    }
    if (e.name == "face") {
      if (ilist < 0 || !e.props[ilist].is_list())
        return fail(error, name, "face element has no vertex_indices list");
      out.triangles.reserve(e.count);
    }
    for (uint64_t r = 0; r < e.count; ++r) {
      auto trunc = [&]() {
        return fail(error, name, (c.eof() ? "truncated ASCII data" : "bad number") + std::string(" in element '") +
                                     e.name + "' at record " + std::to_string(r) + " of " + std::to_string(e.count) +
                                     " (line " + std::to_string(c.line) + ")");
      };
      double xyz[3] = {0, 0, 0};
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& prop = e.props[k];
        if (!prop.is_list()) {
          double v;
          if (!c.next_double(v)) return trunc();
          if (is_vertex) {
            if (prop.name == "x") xyz[0] = v;
            else if (prop.name == "y") xyz[1] = v;
            else if (prop.name == "z") xyz[2] = v;
          }
          continue;
        }
        int64_t n;
        if (!c.next_int(n)) return trunc();
        if (n < 0) return fail(error, name, "negative list length " + std::to_string(n) + " in element '" +
                                                e.name + "' record " + std::to_string(r));
        if (uint64_t(n) > size_t(c.end - c.p)) return trunc();
        if (int(k) == ilist) {
          poly.resize(size_t(n));
          for (int64_t j = 0; j < n; ++j)
            if (!c.next_int(poly[size_t(j)])) return trunc();
          if (!add_polygon(name, poly.data(), poly.size(), num_vertices, out.triangles, error,
                           r))
            return false;
        } else {
          double v;
          for (int64_t j = 0; j < n; ++j)
            if (!c.next_double(v)) return trunc();
        }
      }
      if (is_vertex) {
        Vec3 v{xyz[0], xyz[1], xyz[2]};
        if (!check_finite(name, v, r, error)) return false;
        out.positions[r] = v;
      }
    }
  }
  return true;
}

}  // namespace

bool read_ply(const std::string& name, const char* data, size_t size, Mesh& out, std::string& error) {
  Header h;
  if (!parse_header(name, data, size, h, error)) return false;
  bool have_vertex = false;
  for (const Element& e : h.elements) {
    if (e.name == "vertex") {
      if (have_vertex) return fail(error, name, "PLY has two vertex elements");
      have_vertex = true;
    }
  }
  if (!have_vertex) return fail(error, name, "PLY has no vertex element");
  out = Mesh{};
  return h.format == Format::Ascii ? read_ascii(name, h, data, size, out, error)
                                   : read_binary(name, h, data, size, out, error);
}

}  // namespace nmsh::io
