#include "codec/param/patch_colors.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

namespace nmsh {

std::array<uint8_t, 3> patch_color(uint32_t f) {
  const double h = std::fmod(0.618033988749895 * double(f), 1.0) * 6.0;
  const double s = 0.55 + 0.35 * double((f * 7u) % 3) / 2.0, v = 0.95 - 0.2 * double((f * 5u) % 2);
  const int i = int(h);
  const double fr = h - i, p = v * (1 - s), q = v * (1 - s * fr), t = v * (1 - s * (1 - fr));
  double r, g, b;
  switch (i % 6) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  return {uint8_t(std::lround(255 * r)), uint8_t(std::lround(255 * g)), uint8_t(std::lround(255 * b))};
}

bool write_ply_with_colors(const std::string& path, const Mesh& m, const std::vector<std::array<uint8_t, 3>>& rgb,
                           std::string& error) {
  if (rgb.size() != m.positions.size()) {
    error = path + ": colour count does not match the vertex count";
    return false;
  }
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "wb"), std::fclose);
  if (!f) {
    error = path + ": cannot open for writing: " + std::strerror(errno);
    return false;
  }
  std::fprintf(f.get(),
               "ply\nformat binary_little_endian 1.0\ncomment nmsh patch colours\nelement vertex %zu\n"
               "property float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
               "property uchar blue\nelement face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               m.positions.size(), m.triangles.size());
  std::vector<unsigned char> buf;
  buf.reserve(m.positions.size() * 15 + m.triangles.size() * 13);
  auto put = [&](const void* p, size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    buf.insert(buf.end(), c, c + n);  // the machine is little-endian (x86-64, aarch64)
  };
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const float xyz[3] = {float(m.positions[i].x), float(m.positions[i].y), float(m.positions[i].z)};
    put(xyz, sizeof xyz);
    put(rgb[i].data(), 3);
  }
  for (const Tri& t : m.triangles) {
    const unsigned char three = 3;
    const int32_t idx[3] = {int32_t(t[0]), int32_t(t[1]), int32_t(t[2])};
    put(&three, 1);
    put(idx, sizeof idx);
  }
  if (std::fwrite(buf.data(), 1, buf.size(), f.get()) != buf.size() || std::fflush(f.get()) != 0) {
    error = path + ": write failed: " + std::strerror(errno);
    return false;
  }
  return true;
}

bool write_patch_ply(const std::string& path, const Parameterization& param, std::string& error) {
  const auto& params = param.vertex_params();
  std::vector<std::array<uint8_t, 3>> rgb(params.size(), {40, 40, 40});
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].face < param.base().triangles.size()) rgb[i] = patch_color(params[i].face);
  return write_ply_with_colors(path, param.input(), rgb, error);
}

}  // namespace nmsh
