// Test pyramids for the stream tests: small bases (octahedron, icosahedron, an open
// square, two separate components), refined 2-5 levels with coefficients that either
// fit a bumpy sphere in closed loop (what a remesher produces) or are random, with
// non-normal flags and every EvenUpdate / OddCoding mode.
#pragma once
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "format/base_coding.h"
#include "format/pyramid.h"
#include "format/reconstruct.h"
#include "format/refine.h"

namespace nmsh::testing {

// Torus: a 4 x 4 grid on a torus (genus 1), whose version-2 traversal must close the
// handle with explicit apex indices. PinchedOctahedra: two octahedra sharing one vertex,
// so the second traversal seed starts from an explicit (already seen) index.
enum class BaseShape { Octahedron, Icosahedron, OpenSquare, TwoOctahedra, Torus, PinchedOctahedra };

struct PyramidSpec {
  BaseShape shape = BaseShape::Icosahedron;
  int levels = 3;
  EvenUpdate even = EvenUpdate::None;
  OddCoding odd = OddCoding::Flagged;
  OddPredictor predictor = OddPredictor::Midpoint;
  int version = 3;  // >= 2: base put into that version's traversal order
  bool random = false;          // random coefficients instead of a surface fit
  double step = 1.0 / 1024;     // normal step of every level
  double tangent_factor = 4;    // tangent step = factor x step (1: version 6 writes one step)
  double non_normal = 0.05;     // fraction of flagged odd vertices made non-normal
  bool curve = false;           // version 7: flagged levels use the curve predictor, and every
                                // boundary edge's vertex is non-normal (chains along the rims)
  uint32_t seed = 1;
};

inline void base_shape(BaseShape s, std::vector<Vec3>* P, std::vector<Tri>* T) {
  const std::vector<Tri> octa = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                 {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  const std::vector<Vec3> octa_p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  switch (s) {
    case BaseShape::Octahedron:
      *P = octa_p;
      *T = octa;
      return;
    case BaseShape::TwoOctahedra: {
      *P = octa_p;
      *T = octa;
      for (const Vec3& p : octa_p) P->push_back(p * 0.5 + Vec3{3, 0.25, 0});
      for (const Tri& t : octa) T->push_back({t[0] + 6, t[1] + 6, t[2] + 6});
      return;
    }
    case BaseShape::OpenSquare:
      *P = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0, 0, 0.2}};
      *T = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
      return;
    case BaseShape::PinchedOctahedra: {
      // The second octahedron's vertex 1 (at -x) is the first one's vertex 0 (at +x).
      *P = octa_p;
      *T = octa;
      std::vector<uint32_t> id(6);
      for (uint32_t i = 0; i < 6; ++i) {
        if (i == 1) {
          id[i] = 0;
          continue;
        }
        id[i] = uint32_t(P->size());
        P->push_back(octa_p[i] * 0.5 + Vec3{1.5, 0, 0});
      }
      // Starting from a triangle at the shared vertex, so the second seed names it.
      for (size_t k = 0; k < octa.size(); ++k) {
        const Tri& t = octa[(k + 1) % octa.size()];
        T->push_back({id[t[0]], id[t[1]], id[t[2]]});
      }
      return;
    }
    case BaseShape::Torus: {
      P->clear();
      T->clear();
      const int n = 4;
      const double pi = 3.14159265358979323846;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const double u = 2 * pi * i / n, v = 2 * pi * j / n;
          P->push_back({(2 + 0.7 * std::cos(v)) * std::cos(u), (2 + 0.7 * std::cos(v)) * std::sin(u), 0.7 * std::sin(v)});
        }
      auto at = [&](int i, int j) { return uint32_t(((i + n) % n) * n + (j + n) % n); };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          T->push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
          T->push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
      return;
    }
    case BaseShape::Icosahedron: {
      const double g = (1 + std::sqrt(5.0)) / 2;
      *P = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
            {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
      for (Vec3& p : *P) p = p / norm(p);
      *T = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
            {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
            {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
      return;
    }
  }
}

// Radius of the target surface in direction d (unit): a sphere with bumps.
inline double target_radius(const Vec3& d) { return 1.0 + 0.08 * std::sin(3 * d.x) * std::cos(2 * d.y) + 0.03 * d.z; }

inline QuantizedPyramid make_pyramid(const PyramidSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> unif(0, 1);
  auto laplace = [&](double scale) {
    const double u = unif(rng) - 0.5;
    return int32_t(std::lround(-scale * std::copysign(std::log(1 - 2 * std::fabs(u) + 1e-300), u)));
  };
  QuantizedPyramid P;
  std::vector<Vec3> pos;
  base_shape(spec.shape, &pos, &P.base.triangles);
  if (spec.version >= 2) {
    std::vector<Tri> ordered;
    std::vector<uint32_t> order;
    coding::base_traversal_order(P.base.triangles, uint32_t(pos.size()), &ordered, &order, spec.version);
    std::vector<Vec3> moved;
    for (uint32_t v : order) moved.push_back(pos[v]);
    P.base.triangles = ordered;
    pos = moved;
  }
  P.base.origin = {-2, -2, -2};
  P.base.step = 1.0 / 256;
  for (const Vec3& p : pos)
    P.base.grid.push_back({int32_t(std::lround((p.x + 2) * 256)), int32_t(std::lround((p.y + 2) * 256)),
                           int32_t(std::lround((p.z + 2) * 256))});
  LevelTopology topo;
  std::string err;
  build_base_topology(P.base.triangles, uint32_t(P.base.grid.size()), &topo, &err);
  LevelGeometry geom;
  reconstruct_base(P.base, topo, &geom);
  for (int l = 0; l < spec.levels; ++l) {
    const uint32_t V = topo.vertex_count, E = topo.edge_count();
    QuantizedLevel q;
    q.params.step = spec.step;
    q.params.tangent_step = spec.step * spec.tangent_factor;
    q.params.even = spec.even;
    q.params.odd = spec.odd;
    q.params.predictor = spec.predictor;
    q.params.curve = spec.curve && spec.odd == OddCoding::Flagged;
    OddPrediction pred;
    predict_odd(topo, geom.positions, q.params.predictor, &pred);
    q.non_normal.assign(E, spec.odd == OddCoding::AllVector ? 1 : 0);
    q.odd_scalar.assign(E, 0);
    q.odd_vector.assign(E, IVec3{0, 0, 0});
    for (uint32_t e = 0; e < E; ++e) {
      int32_t s;
      if (spec.random) {
        s = laplace(40.0 / (1 << l));
      } else {
        // Closed loop: offset along the predicted normal onto the target surface.
        double t = 0;
        for (int it = 0; it < 6; ++it) {
          const Vec3 x = pred.point[e] + pred.normal[e] * t;
          const double r = norm(x);
          const Vec3 d = x / r;
          t += (target_radius(d) - r) / std::fmax(0.2, dot(d, pred.normal[e]));
        }
        s = int32_t(std::lround((t - pred.offset[e]) / spec.step));
      }
      if (spec.odd == OddCoding::Flagged && unif(rng) < spec.non_normal) q.non_normal[e] = 1;
      if (q.params.curve && topo.edge_faces[e][1] == kNoFace) q.non_normal[e] = 1;
      if (q.non_normal[e]) q.odd_vector[e] = {s, laplace(2), laplace(2)};
      else q.odd_scalar[e] = s;
    }
    if (spec.even == EvenUpdate::Scalar) {
      q.even_scalar.resize(V);
      for (auto& v : q.even_scalar) v = laplace(spec.random ? 8 : 1);
    } else if (spec.even == EvenUpdate::Vector) {
      q.even_vector.resize(V);
      for (auto& v : q.even_vector) v = {laplace(spec.random ? 8 : 1), laplace(1), laplace(1)};
    }
    LevelGeometry fine;
    apply_level(topo, geom, pred, q, &fine);
    LevelTopology fine_topo;
    refine_topology(topo, &fine_topo);
    topo = std::move(fine_topo);
    geom = std::move(fine);
    P.levels.push_back(std::move(q));
  }
  return P;
}

}  // namespace nmsh::testing
