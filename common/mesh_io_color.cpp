#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/mesh_io.h"

namespace nmsh {

bool write_colored_ply(const std::string& path, const Mesh& m, const std::vector<std::array<uint8_t, 3>>& rgb,
                       std::string& error) {
  if (rgb.size() != m.positions.size()) {
    error = path + ": colour count does not match vertex count";
    return false;
  }
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) {
    error = path + ": cannot open for writing: " + std::strerror(errno);
    return false;
  }
  std::fprintf(f,
               "ply\nformat binary_little_endian 1.0\nelement vertex %zu\nproperty float x\nproperty float y\n"
               "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
               "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               m.positions.size(), m.triangles.size());
  std::vector<unsigned char> buf;
  buf.reserve(m.positions.size() * 15 + m.triangles.size() * 13);
  auto put = [&](const void* p, size_t n) { buf.insert(buf.end(), (const unsigned char*)p, (const unsigned char*)p + n); };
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
  const bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  if (std::fclose(f) != 0 || !ok) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace nmsh
