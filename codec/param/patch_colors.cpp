#include "codec/param/patch_colors.h"

#include <cmath>
#include <cstdio>

#include "common/mesh_io.h"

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

bool write_patch_ply(const std::string& path, const Parameterization& param, std::string& error) {
  const auto& params = param.vertex_params();
  std::vector<std::array<uint8_t, 3>> rgb(params.size(), {40, 40, 40});
  for (size_t i = 0; i < params.size(); ++i)
    if (params[i].face < param.base().triangles.size()) rgb[i] = patch_color(params[i].face);
  return write_colored_ply(path, param.input(), rgb, error);
}

}  // namespace nmsh
