// Metro-style distance between two meshes: the project's measuring stick.
//
// Both surfaces are sampled by area (codec/geometry/sampling.h); each sample's distance to
// the other surface is exact (closest point through a TriangleBVH). Every used vertex is
// also tested, for the maximum only. Per direction: max (one-sided Hausdorff), mean and RMS
// over the area samples. Symmetric values take the larger direction. Fractions are of A's
// bounding-box diagonal; PSNR = 20 log10(diag / symmetric RMS), +infinity when RMS is 0.
//
// Repeatable: the same meshes and options give bit-identical numbers, for any thread count
// (samples are processed in fixed chunks, reduced in chunk order).
// Distances below rounding noise (16 ulps of the largest coordinate magnitude of the two
// meshes) count as 0, so a mesh measured against itself gives exactly 0 and PSNR infinity.
// Measures any triangle soup: degenerate (zero-area, repeated-corner), duplicate and
// non-manifold faces, unused vertices, any number of components; a zero-area source is
// measured by its vertices only. What it cannot measure is checked by measurable():
// no vertices, no triangles, an index out of range, a non-finite coordinate.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "common/mesh.h"

namespace nmsh {

struct DistanceOptions {
  size_t samples = 1000000;  // area samples per surface (expected count)
  uint64_t seed = 1;
  int threads = 0;  // 0: every core (common/parallel.h)
  // Test every vertex too (for the maximum only). Off: the maximum is over area samples
  // only (a lower bound); mean, RMS and PSNR are unchanged, and B's vertices are not
  // queried (the rate controller's trials: half the queries at 5 levels over a small input).
  bool vertex_max = true;
};

struct DirectedDistance {
  // Fractions of A's bounding-box diagonal.
  double max = 0, mean = 0, rms = 0;
  // The same in mesh units.
  double max_abs = 0, mean_abs = 0, rms_abs = 0;
  size_t samples = 0;   // area samples (mean, RMS and max)
  size_t vertices = 0;  // vertices tested (max only; 0 without vertex_max)
  double seconds = 0;   // time of the queries in this direction
};

struct DistanceReport {
  DirectedDistance a_to_b;  // samples of A, distances to B
  DirectedDistance b_to_a;
  // Symmetric: the larger of the two directions; fractions of diag.
  double hausdorff = 0, mean = 0, rms = 0;
  double hausdorff_abs = 0, mean_abs = 0, rms_abs = 0;
  double psnr = 0;     // dB; +infinity when rms is 0
  double diag = 0;     // A's bounding-box diagonal
  double seconds = 0;  // wall time of the whole measurement (BVH, sampling, queries)
};

// True if mesh_distance can measure `m`; else false with a one-line reason.
bool measurable(const Mesh& m, std::string* why);

DistanceReport mesh_distance(const Mesh& a, const Mesh& b, const DistanceOptions& options = {});

// Reference mesh A prepared once (its BVH, samples and vertices) to measure many meshes
// against it, e.g. every level of a pyramid: measure(b) returns exactly the numbers of
// mesh_distance(a, b, options) without rebuilding A's side. Keeps a reference to `a`
// (must outlive this object, unchanged). measure() is const but not meant to be called
// concurrently (it already uses options.threads).
class TriangleBVH;

class DistanceReference {
 public:
  explicit DistanceReference(const Mesh& a, const DistanceOptions& options = {});
  // The same with A's BVH already built (`bvh` over `a`, e.g. the encoder's over its
  // input): the numbers are the same, A's side only samples.
  DistanceReference(const Mesh& a, std::shared_ptr<const TriangleBVH> bvh, const DistanceOptions& options = {});
  ~DistanceReference();
  DistanceReference(const DistanceReference&) = delete;
  DistanceReference& operator=(const DistanceReference&) = delete;
  DistanceReport measure(const Mesh& b) const;
  // The PSNR of A's samples against B alone (one direction of measure(b), about half its
  // queries): never below measure(b).psnr, which takes the larger RMS of both directions.
  double psnr_upper_bound(const Mesh& b) const;
  // The same bound when it is at least `below`; else a value v with bound <= v < below,
  // found as soon as the samples measured so far prove the bound is below `below` (their
  // squared distances only add up), and *early is set. A choice that only asks whether
  // the bound clears `below` gets the same answer at a fraction of the queries when the
  // surface is far from it (a coarse pyramid level against a fine target).
  double psnr_upper_bound(const Mesh& b, double below, bool* early) const;
  double diagonal() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nmsh
