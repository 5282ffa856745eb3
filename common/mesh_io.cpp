// Mesh file dispatch (extension or content sniffing), whole-file reading, and the
// writers (binary little-endian PLY, OBJ, OFF). Format parsers: mesh_io_{ply,obj,off,stl}.cpp.
#include "common/mesh_io.h"

#include <bit>
#include <cerrno>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>

#include <sys/stat.h>

#include "common/mesh_io_internal.h"

namespace nmsh {
namespace {

std::string lower_extension(const std::string& path) {
  const size_t slash = path.find_last_of("/\\");
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = char((c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c);
  return ext;
}

// Guess the format from the first bytes when the extension says nothing.
MeshFormat sniff(const char* data, size_t size) {
  size_t i = 0;
  while (i < size && io::is_space(data[i])) ++i;
  std::string_view s(data + i, size - i);
  if (s.starts_with("ply")) return MeshFormat::Ply;
  if (s.starts_with("solid")) return MeshFormat::Stl;
  if (s.starts_with("OFF") || s.starts_with("COFF") || s.starts_with("NOFF")) return MeshFormat::Off;
  if (size >= 84) {
    uint32_t n;
    std::memcpy(&n, data + 80, 4);
    if (uint64_t(n) * 50 == size - 84) return MeshFormat::Stl;
  }
  if (s.starts_with("v ") || s.starts_with("#") || s.starts_with("o ") || s.starts_with("g ") ||
      s.starts_with("mtllib")) return MeshFormat::Obj;
  return MeshFormat::Unknown;
}

const char* format_name(MeshFormat f) {
  switch (f) {
    case MeshFormat::Ply: return "PLY";
    case MeshFormat::Obj: return "OBJ";
    case MeshFormat::Off: return "OFF";
    case MeshFormat::Stl: return "STL";
    default: return "unknown";
  }
}

// Shortest decimal that reads back as the same double (std::to_chars guarantees the
// round trip), so text output is lossless. At most 17 significant digits.
void append_double(std::string& s, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void append_uint(std::string& s, uint64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

template <typename T>
void append_le(std::string& s, T v) {
  static_assert(std::endian::native == std::endian::little, "writer assumes a little-endian host");
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string encode_ply(const Mesh& m, bool dbl) {
  std::string s;
  s.reserve(256 + m.positions.size() * (dbl ? 24 : 12) + m.triangles.size() * 13);
  s += "ply\nformat binary_little_endian 1.0\ncomment written by nmsh\nelement vertex ";
  append_uint(s, m.positions.size());
  s += dbl ? "\nproperty double x\nproperty double y\nproperty double z\n"
           : "\nproperty float x\nproperty float y\nproperty float z\n";
  s += "element face ";
  append_uint(s, m.triangles.size());
  s += "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : m.positions) {
    if (dbl) { append_le(s, p.x); append_le(s, p.y); append_le(s, p.z); }
    else { append_le(s, float(p.x)); append_le(s, float(p.y)); append_le(s, float(p.z)); }
  }
  for (const Tri& t : m.triangles) {
    s.push_back(char(3));
    for (uint32_t i : t) append_le(s, int32_t(i));
  }
  return s;
}

std::string encode_obj(const Mesh& m) {
  std::string s;
  s.reserve(m.positions.size() * 60 + m.triangles.size() * 24);
  s += "# written by nmsh\n";
  for (const Vec3& p : m.positions) {
    s += "v ";
    append_double(s, p.x); s += ' ';
    append_double(s, p.y); s += ' ';
    append_double(s, p.z); s += '\n';
  }
  for (const Tri& t : m.triangles) {
    s += "f ";
    append_uint(s, uint64_t(t[0]) + 1); s += ' ';
    append_uint(s, uint64_t(t[1]) + 1); s += ' ';
    append_uint(s, uint64_t(t[2]) + 1); s += '\n';
  }
  return s;
}

std::string encode_off(const Mesh& m) {
  std::string s;
  s.reserve(m.positions.size() * 60 + m.triangles.size() * 24);
  s += "OFF\n";
  append_uint(s, m.positions.size()); s += ' ';
  append_uint(s, m.triangles.size()); s += " 0\n";
  for (const Vec3& p : m.positions) {
    append_double(s, p.x); s += ' ';
    append_double(s, p.y); s += ' ';
    append_double(s, p.z); s += '\n';
  }
  for (const Tri& t : m.triangles) {
    s += "3 ";
    append_uint(s, t[0]); s += ' ';
    append_uint(s, t[1]); s += ' ';
    append_uint(s, t[2]); s += '\n';
  }
  return s;
}

}  // namespace

MeshFormat mesh_format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "off") return MeshFormat::Off;
  if (ext == "stl") return MeshFormat::Stl;
  return MeshFormat::Unknown;
}

namespace {

// Text saved as UTF-16 (a byte-order mark first, as some Windows tools write OBJ files):
// the same text in 8 bits, or false when it holds characters beyond ASCII.
bool utf16_to_ascii(const char* d, size_t size, std::string& text) {
  const bool le = uint8_t(d[0]) == 0xFF;
  text.clear();
  text.reserve(size / 2);
  for (size_t i = 2; i + 1 < size; i += 2) {
    const unsigned unit = le ? uint8_t(d[i]) | unsigned(uint8_t(d[i + 1])) << 8 : unsigned(uint8_t(d[i])) << 8 | uint8_t(d[i + 1]);
    if (unit >= 0x80) return false;
    text.push_back(char(unit));
  }
  return true;
}

}  // namespace

bool read_mesh_from_memory(const std::string& name, MeshFormat fmt, const void* data, size_t size, Mesh& out,
                           std::string& error) {
  out = Mesh{};
  const char* d = static_cast<const char*>(data);
  if (size == 0 || d == nullptr) return io::fail(error, name, "empty file");
  std::string transcoded;
  if (size >= 2 && ((uint8_t(d[0]) == 0xFF && uint8_t(d[1]) == 0xFE) || (uint8_t(d[0]) == 0xFE && uint8_t(d[1]) == 0xFF))) {
    if (!utf16_to_ascii(d, size, transcoded)) return io::fail(error, name, "UTF-16 text with non-ASCII characters");
    if (transcoded.empty()) return io::fail(error, name, "empty file");
    d = transcoded.data();
    size = transcoded.size();
  }
  if (fmt == MeshFormat::Unknown) fmt = sniff(d, size);
  bool ok = false;
  try {
    switch (fmt) {
      case MeshFormat::Ply: ok = io::read_ply(name, d, size, out, error); break;
      case MeshFormat::Obj: ok = io::read_obj(name, d, size, out, error); break;
      case MeshFormat::Off: ok = io::read_off(name, d, size, out, error); break;
      case MeshFormat::Stl: ok = io::read_stl(name, d, size, out, error); break;
      default: return io::fail(error, name, "unrecognized mesh format (expected PLY, OBJ, OFF or STL)");
    }
  } catch (const std::bad_alloc&) {  // counts are bounded by the file size, but memory may still run out
    ok = io::fail(error, name, "out of memory");
  }
  if (!ok) out = Mesh{};
  return ok;
}

bool read_mesh(const std::string& path, Mesh& out, std::string& error) {
  out = Mesh{};
  const std::string& name = path;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return io::fail(error, name, std::string("cannot open: ") + std::strerror(errno));
  struct stat st;
  if (::fstat(::fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
    std::fclose(f);
    return io::fail(error, name, "is a directory");
  }
  std::string buf;
  try {
    // Reserve from the size of regular files only; read in chunks so pipes work too.
    if (::fstat(::fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) buf.reserve(size_t(st.st_size));
    char chunk[1 << 16];
    for (;;) {
      size_t n = std::fread(chunk, 1, sizeof chunk, f);
      buf.append(chunk, n);
      if (n < sizeof chunk) break;
    }
  } catch (const std::bad_alloc&) {
    std::fclose(f);
    return io::fail(error, name, "out of memory reading the file");
  }
  const bool read_error = std::ferror(f) != 0;
  const int err = errno;
  std::fclose(f);
  if (read_error) return io::fail(error, name, std::string("read error: ") + std::strerror(err));
  return read_mesh_from_memory(name, mesh_format_from_path(path), buf.data(), buf.size(), out, error);
}

// float32 is enough when it moves no coordinate by more than this fraction of the bounding-box
// diagonal (a PSNR ceiling near 120 dB); a model far from the origin needs float64.
constexpr double kFloat32Tolerance = 1e-6;

bool float32_suffices(const Mesh& m) {
  double worst = 0;
  for (const Vec3& p : m.positions)
    for (int k = 0; k < 3; ++k) {
      const float f = float(p[k]);
      if (!std::isfinite(f)) return false;  // beyond float's range
      worst = std::max(worst, std::abs(double(f) - p[k]));
    }
  return worst <= kFloat32Tolerance * bounding_box(m.positions).diagonal();
}

bool write_mesh(const std::string& path, const Mesh& m, std::string& error, bool double_precision) {
  const std::string& name = path;
  const MeshFormat fmt = mesh_format_from_path(path);
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (uint32_t i : m.triangles[t])
      if (i >= m.positions.size())
        return io::fail(error, name, "cannot write: triangle " + std::to_string(t) + " references vertex " +
                                         std::to_string(i) + " out of range (" +
                                         std::to_string(m.positions.size()) + " vertices)");
  std::string bytes;
  try {
    switch (fmt) {
      case MeshFormat::Ply: bytes = encode_ply(m, double_precision || !float32_suffices(m)); break;
      case MeshFormat::Obj: bytes = encode_obj(m); break;
      case MeshFormat::Off: bytes = encode_off(m); break;
      default:
        return io::fail(error, name, std::string("cannot write ") + format_name(fmt) +
                                         " files (use .ply, .obj or .off)");
    }
  } catch (const std::bad_alloc&) {
    return io::fail(error, name, "out of memory");
  }
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return io::fail(error, name, std::string("cannot create: ") + std::strerror(errno));
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) return io::fail(error, name, std::string("write failed: ") + std::strerror(ok ? errno : err));
  return true;
}

}  // namespace nmsh
