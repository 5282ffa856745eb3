// Test-mesh generators (see generators.h).
#include "codec/mesh/generators.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace nmsh {

Mesh icosphere(int subdivisions, double radius) {
  subdivisions = std::clamp(subdivisions, 0, 10);
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Mesh m;
  m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  // Guard the table: every face must point away from the centre.
  for (Tri& f : m.triangles) {
    const Vec3 c = m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]];
    if (dot(triangle_area_vector(m, uint32_t(&f - m.triangles.data())), c) < 0) std::swap(f[1], f[2]);
  }
  for (Vec3& p : m.positions) p = p / norm(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<uint64_t, uint32_t> mid;
    mid.reserve(m.triangles.size() * 2);
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const uint64_t key = a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
      auto [it, inserted] = mid.try_emplace(key, uint32_t(m.positions.size()));
      if (inserted) {
        const Vec3 p = m.positions[a] + m.positions[b];
        m.positions.push_back(p / norm(p));
      }
      return it->second;
    };
    std::vector<Tri> next;
    next.reserve(m.triangles.size() * 4);
    for (const Tri& f : m.triangles) {
      const uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    m.triangles.swap(next);
  }
  for (Vec3& p : m.positions) p = p * radius;
  return m;
}

Mesh torus(double R, double r, int nu, int nv) {
  nu = std::max(nu, 3);
  nv = std::max(nv, 3);
  Mesh m;
  m.positions.reserve(size_t(nu) * nv);
  for (int i = 0; i < nu; ++i) {
    const double u = 2 * std::numbers::pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2 * std::numbers::pi * j / nv;
      m.positions.push_back({(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  }
  auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
  // dp/du x dp/dv points out of the tube, so (i,j) -> (i+1,j) -> (i+1,j+1) is outward.
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

Mesh uv_sphere(int segments, int rings, double radius) {
  const int S = std::max(segments, 3), R = std::max(rings, 2);
  Mesh m;
  m.positions.reserve(size_t(S) * (R - 1) + 2);
  m.positions.push_back({0, 0, radius});
  for (int j = 1; j < R; ++j) {
    const double th = std::numbers::pi * j / R;
    for (int i = 0; i < S; ++i) {
      const double ph = 2 * std::numbers::pi * i / S;
      m.positions.push_back({radius * std::sin(th) * std::cos(ph), radius * std::sin(th) * std::sin(ph), radius * std::cos(th)});
    }
  }
  const uint32_t south = uint32_t(m.positions.size());
  m.positions.push_back({0, 0, -radius});
  auto id = [&](int j, int i) { return uint32_t(1 + (j - 1) * S + (i % S)); };
  // Rings run north to south and segments CCW seen from +z: (j, i) -> (j+1, i) -> (j+1, i+1) is outward.
  for (int i = 0; i < S; ++i) m.triangles.push_back({0, id(1, i), id(1, i + 1)});
  for (int j = 1; j + 1 < R; ++j)
    for (int i = 0; i < S; ++i) {
      m.triangles.push_back({id(j, i), id(j + 1, i), id(j + 1, i + 1)});
      m.triangles.push_back({id(j, i), id(j + 1, i + 1), id(j, i + 1)});
    }
  for (int i = 0; i < S; ++i) m.triangles.push_back({south, id(R - 1, i + 1), id(R - 1, i)});
  return m;
}

Mesh grid(int nx, int ny, double width, double height) {
  nx = std::max(nx, 1);
  ny = std::max(ny, 1);
  Mesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.positions.push_back({width * i / nx, height * j / ny, 0.0});
  auto id = [&](int i, int j) { return uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

Mesh cube(double side, int n) {
  n = std::max(n, 1);
  Mesh m;
  // Vertices are keyed by integer lattice coordinates so the six faces share their edges
  // exactly; coordinates come from the integers, so shared points are bit-identical.
  std::unordered_map<uint64_t, uint32_t> index;
  auto vertex = [&](int ix, int iy, int iz) {
    const uint64_t key = (uint64_t(ix) << 42) | (uint64_t(iy) << 21) | uint64_t(iz);
    auto [it, inserted] = index.try_emplace(key, uint32_t(m.positions.size()));
    if (inserted) {
      auto c = [&](int k) { return -0.5 * side + side * k / n; };
      m.positions.push_back({c(ix), c(iy), c(iz)});
    }
    return it->second;
  };
  // Per face: fixed axis and its value, and axes U, V with U x V = outward normal.
  struct Face { int fixed, value, u, v; };
  const Face faces[6] = {{0, n, 1, 2}, {0, 0, 2, 1}, {1, n, 2, 0}, {1, 0, 0, 2}, {2, n, 0, 1}, {2, 0, 1, 0}};
  for (const Face& f : faces) {
    auto at = [&](int a, int b) {
      int c[3];
      c[f.fixed] = f.value;
      c[f.u] = a;
      c[f.v] = b;
      return vertex(c[0], c[1], c[2]);
    };
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        m.triangles.push_back({at(a, b), at(a + 1, b), at(a + 1, b + 1)});
        m.triangles.push_back({at(a, b), at(a + 1, b + 1), at(a, b + 1)});
      }
  }
  return m;
}

void add_closed_cone(Mesh& m, Vec3 apex, double dir) {
  const uint32_t a = uint32_t(m.positions.size());
  m.positions.push_back(apex);
  m.positions.push_back(apex + Vec3{0, 0, dir});
  for (int i = 0; i < 6; ++i) {
    const double t = 2 * std::numbers::pi * i / 6;
    m.positions.push_back(apex + Vec3{std::cos(t), std::sin(t), dir});
  }
  for (uint32_t i = 0; i < 6; ++i) {
    const uint32_t r0 = a + 2 + i, r1 = a + 2 + (i + 1) % 6;
    if (dir > 0) {
      m.triangles.push_back({a, r1, r0});      // side, facing out and down
      m.triangles.push_back({a + 1, r0, r1});  // cap, facing up
    } else {
      m.triangles.push_back({a, r0, r1});
      m.triangles.push_back({a + 1, r1, r0});
    }
  }
}

}  // namespace nmsh
