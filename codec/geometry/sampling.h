// Deterministic area-weighted surface sampling, the input of the Metro distance.
// Same mesh, count and seed give the same points on every platform: the generator
// and the arithmetic are our own (no std:: distributions, whose output is unspecified).
#pragma once
#include <cstdint>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

// SplitMix64-seeded xoshiro256**: small, fast and fully specified.
class Rng {
 public:
  explicit Rng(uint64_t seed);
  uint64_t next();
  double uniform();  // in [0, 1), 53 random bits
 private:
  uint64_t s_[4];
};

// About n points on the surface: triangle i gets floor(n * a_i / A) samples plus one more
// with probability equal to the remainder, each uniform in the triangle (sqrt trick).
// The expected total is n; zero-area triangles get none. `faces`, when given, receives
// the triangle of each point. Returns an empty set for a mesh of zero total area.
void sample_surface(const Mesh& mesh, size_t n, uint64_t seed, std::vector<Vec3>& points,
                    std::vector<uint32_t>* faces = nullptr);

// The positions of the vertices used by at least one triangle (each once, in index order):
// tested for the maximum, since the farthest point is often a vertex.
std::vector<Vec3> referenced_vertices(const Mesh& mesh);

// Reorders points along a Morton (Z-order) curve of their bounding box, so consecutive
// points are near each other. Ties keep their input order (deterministic).
void sort_morton(std::vector<Vec3>& points);

}  // namespace nmsh
