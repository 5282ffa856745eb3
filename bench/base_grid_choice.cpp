// Each mesh coded as its own base (what nmenc's input-as-base candidate writes), with its
// grid points rounded and chosen (codec/remesh/base_grid_choice.h): bytes of the whole
// stream and PSNR against the mesh over a sweep of grid steps, then the chosen grid's
// bytes relative to rounding's at equal PSNR (log-linear interpolation on both curves).
//
// Not built by CMake; by hand, after a build:
//   g++ -O2 -std=c++20 -I. bench/base_grid_choice.cpp build/libnmsh_encode.a build/libnmsh_remesh.a \
//       build/libnmsh_param.a build/libnmsh_geometry.a build/libnmsh_mesh.a build/libnmsh_decoder.a \
//       build/libnmsh_common.a -ltbb -o /tmp/base_grid_choice
//   /tmp/base_grid_choice [--normal A] [--tangent B] MESH...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "codec/encode/stream_writer.h"
#include "codec/geometry/distance.h"
#include "codec/remesh/base_grid_choice.h"
#include "codec/remesh/grid_alignment.h"
#include "common/mesh_io.h"
#include "format/base_coding.h"
#include "format/header.h"

using namespace nmsh;

namespace {

struct Point {
  double bytes, psnr, hausdorff;
};

// `field` at `psnr` on a curve sorted by step (PSNR rising as the step falls), log-linear.
double at_psnr(const std::vector<Point>& c, double psnr, double Point::*field) {
  for (size_t i = 1; i < c.size(); ++i)
    if ((c[i - 1].psnr - psnr) * (c[i].psnr - psnr) <= 0 && c[i].psnr != c[i - 1].psnr) {
      const double t = (psnr - c[i - 1].psnr) / (c[i].psnr - c[i - 1].psnr);
      return std::exp(std::log(c[i - 1].*field) + t * (std::log(c[i].*field) - std::log(c[i - 1].*field)));
    }
  return NAN;
}

}  // namespace

int main(int argc, char** argv) {
  BaseGridFreedom freedom;
  std::vector<std::string> meshes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--normal") && i + 1 < argc) freedom.normal = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--tangent") && i + 1 < argc) freedom.tangent = std::atof(argv[++i]);
    else meshes.push_back(argv[i]);
  }
  std::printf("freedom: normal %.2f, tangent %.2f steps\n", freedom.normal, freedom.tangent);
  std::printf("%-28s %7s | chosen / rounded bytes at %s | Hausdorff, same\n", "mesh", "V", "70, 76, 82 dB");
  std::vector<double> all[6];
  for (const std::string& path : meshes) {
    Mesh in;
    std::string err;
    if (!read_mesh(path, in, err)) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), err.c_str());
      continue;
    }
    Mesh m;
    std::vector<uint32_t> order;
    if (!coding::base_traversal_order(in.triangles, uint32_t(in.positions.size()), &m.triangles, &order, 5)) {
      std::fprintf(stderr, "%s: not an oriented manifold with every vertex used (nmenc repairs it; this does not)\n",
                   path.c_str());
      continue;
    }
    for (uint32_t v : order) m.positions.push_back(in.positions[v]);
    const BBox box = bounding_box(m.positions);
    const double diag = box.diagonal();
    DistanceOptions dopt;
    dopt.samples = 200000;
    const DistanceReference ref(m, dopt);
    std::vector<Point> curve[2];
    for (double rel = 6e-3; rel > 1.5e-4; rel /= std::sqrt(2.0)) {
      QuantizedBase q;
      q.origin = {wire::round_to_f32(box.lo.x), wire::round_to_f32(box.lo.y), wire::round_to_f32(box.lo.z)};
      q.step = wire::round_to_f32(aligned_grid_step(m, q.origin, wire::round_to_f32(rel * diag)));
      q.triangles = m.triangles;
      for (const Vec3& p : m.positions) {
        const Vec3 d = (p - q.origin) / q.step;
        q.grid.push_back({int32_t(std::lround(d.x)), int32_t(std::lround(d.y)), int32_t(std::lround(d.z))});
      }
      for (int chosen = 0; chosen < 2; ++chosen) {
        QuantizedPyramid P;
        P.base = q;
        if (chosen) choose_base_grid(m, 5, freedom, &P.base);
        std::vector<uint8_t> bytes;
        if (!write_nmsh(P, StreamMetadata{}, &bytes, nullptr, &err)) {
          std::fprintf(stderr, "%s: %s\n", path.c_str(), err.c_str());
          return 1;
        }
        Mesh out{{}, P.base.triangles};
        for (const IVec3& g : P.base.grid)
          out.positions.push_back(P.base.origin + Vec3{double(g[0]), double(g[1]), double(g[2])} * P.base.step);
        const DistanceReport d = ref.measure(out);
        curve[chosen].push_back({double(bytes.size()), d.psnr, d.hausdorff});
      }
    }
    std::printf("%-28s %7zu |", path.substr(path.find_last_of('/') + 1).c_str(), m.positions.size());
    int k = 0;
    for (double Point::*field : {&Point::bytes, &Point::hausdorff}) {
      for (double target : {70.0, 76.0, 82.0}) {
        const double r = at_psnr(curve[1], target, field) / at_psnr(curve[0], target, field);
        std::printf(" %6.3f", r);
        if (std::isfinite(r)) all[k].push_back(r);
        ++k;
      }
      if (k == 3) std::printf(" |");
    }
    std::printf("\n");
  }
  std::printf("%-36s |", "median");
  for (int k = 0; k < 6; ++k) {
    std::vector<double>& v = all[k];
    std::sort(v.begin(), v.end());
    std::printf(" %6.3f%s", v.empty() ? NAN : v[v.size() / 2], k == 2 ? " |" : "");
  }
  std::printf("\n");
}
