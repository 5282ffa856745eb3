// Area-weighted sampling, vertex extraction and Morton ordering.
#include "codec/geometry/sampling.h"

#include <algorithm>
#include <cmath>

namespace nmsh {

namespace {

uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

inline uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

// Spreads the low 21 bits of v so that there are two zero bits between each.
inline uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

Rng::Rng(uint64_t seed) {
  for (uint64_t& s : s_) s = splitmix64(seed);
}

uint64_t Rng::next() {
  const uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

void sample_surface(const Mesh& mesh, size_t n, uint64_t seed, std::vector<Vec3>& points,
                    std::vector<uint32_t>* faces) {
  points.clear();
  if (faces) faces->clear();
  const size_t nt = mesh.triangles.size();
  std::vector<double> area(nt);
  double total = 0;
  for (size_t t = 0; t < nt; ++t) {
    area[t] = 0.5 * norm(triangle_area_vector(mesh, static_cast<uint32_t>(t)));
    if (!std::isfinite(area[t])) area[t] = 0;
    total += area[t];
  }
  if (!(total > 0) || n == 0) return;
  points.reserve(n + n / 64 + 16);
  if (faces) faces->reserve(points.capacity());
  Rng rng(seed);
  const double per_area = static_cast<double>(n) / total;
  for (size_t t = 0; t < nt; ++t) {
    const double expected = area[t] * per_area;
    size_t k = static_cast<size_t>(expected);
    if (rng.uniform() < expected - static_cast<double>(k)) ++k;
    const Tri& f = mesh.triangles[t];
    const Vec3 a = mesh.positions[f[0]], b = mesh.positions[f[1]], c = mesh.positions[f[2]];
    for (size_t i = 0; i < k; ++i) {
      const double s = std::sqrt(rng.uniform()), r = rng.uniform();
      points.push_back(a * (1 - s) + b * (s * (1 - r)) + c * (s * r));
      if (faces) faces->push_back(static_cast<uint32_t>(t));
    }
  }
}

std::vector<Vec3> referenced_vertices(const Mesh& mesh) {
  std::vector<char> used(mesh.positions.size(), 0);
  for (const Tri& f : mesh.triangles)
    for (uint32_t v : f)
      if (v < used.size()) used[v] = 1;
  std::vector<Vec3> out;
  for (size_t v = 0; v < used.size(); ++v)
    if (used[v]) out.push_back(mesh.positions[v]);
  return out;
}

void sort_morton(std::vector<Vec3>& points) {
  if (points.size() < 2) return;
  const BBox box = bounding_box(points);
  const Vec3 ext = box.hi - box.lo;
  const double m = std::max({ext.x, ext.y, ext.z});
  const double scale = m > 0 ? 2097151.0 / m : 0.0;  // 21 bits per axis
  struct Key { uint64_t code; size_t index; };
  std::vector<Key> keys(points.size()), tmp(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3 q = (points[i] - box.lo) * scale;
    const auto cell = [](double x) { return static_cast<uint64_t>(std::clamp(x, 0.0, 2097151.0)); };
    keys[i] = {spread3(cell(q.x)) | spread3(cell(q.y)) << 1 | spread3(cell(q.z)) << 2, i};
  }
  // Stable LSD radix sort by the 63-bit code, 6 passes of 11 bits: linear time, and
  // equal codes keep their input order.
  constexpr int kBits = 11, kDigits = 1 << kBits;
  for (int shift = 0; shift < 63; shift += kBits) {
    std::vector<size_t> count(kDigits + 1, 0);
    for (const Key& k : keys) ++count[((k.code >> shift) & (kDigits - 1)) + 1];
    for (int d = 0; d < kDigits; ++d) count[d + 1] += count[d];
    for (const Key& k : keys) tmp[count[(k.code >> shift) & (kDigits - 1)]++] = k;
    keys.swap(tmp);
  }
  std::vector<Vec3> sorted(points.size());
  for (size_t i = 0; i < keys.size(); ++i) sorted[i] = points[keys[i].index];
  points.swap(sorted);
}

}  // namespace nmsh
