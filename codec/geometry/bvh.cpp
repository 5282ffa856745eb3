// TriangleBVH: binned-SAH build over a flat node array, closest-point and line queries.
// All queries are const and allocation-free except `hits`, so any number of threads may
// query one BVH at once.
#include "codec/geometry/bvh.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace nmsh {

namespace {

constexpr int kBins = 16;
constexpr uint32_t kLeafSize = 4;       // a range this small is always a leaf
constexpr uint32_t kMaxLeafSize = 16;   // above this SAH may not choose a leaf
constexpr int kMaxSahDepth = 64;        // deeper: median split, so depth stays < kStackSize
constexpr int kStackSize = 128;

// Plain comparisons, not std::fmin (a libm call here): inputs are finite.
inline Vec3 min3(const Vec3& a, const Vec3& b) {
  return {a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z};
}
inline Vec3 max3(const Vec3& a, const Vec3& b) {
  return {a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z};
}

struct Box {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  void add(const Vec3& p) { lo = min3(lo, p); hi = max3(hi, p); }
  void add(const Box& b) { lo = min3(lo, b.lo); hi = max3(hi, b.hi); }
  bool empty() const { return hi.x < lo.x; }
  double half_area() const {
    if (empty()) return 0;
    const Vec3 d = hi - lo;
    return d.x * d.y + d.y * d.z + d.z * d.x;
  }
};

// Squared distance from p to an axis-aligned box (0 inside). Branch-free: per axis at
// most one of the two gaps is positive (lo <= hi), so the sum is that gap, exactly.
inline double box_dist2(const Vec3& p, const Vec3& lo, const Vec3& hi) {
  const double ex = std::max(lo.x - p.x, 0.0) + std::max(p.x - hi.x, 0.0);
  const double ey = std::max(lo.y - p.y, 0.0) + std::max(p.y - hi.y, 0.0);
  const double ez = std::max(lo.z - p.z, 0.0) + std::max(p.z - hi.z, 0.0);
  return ex * ex + ey * ey + ez * ez;
}

}  // namespace

// box_dist2 of both boxes of a ChildPair, exactly (the same operations in the same order,
// two lanes at a time; a zero's sign may differ, and squaring removes it).
inline void TriangleBVH::pair_dist2(const Vec3& p, const ChildPair& c, double out[2]) {
#if defined(__SSE2__)
  const __m128d zero = _mm_setzero_pd();
  __m128d sum;
  for (int k = 0; k < 3; ++k) {
    const __m128d pk = _mm_set1_pd(p[k]);
    const __m128d below = _mm_max_pd(_mm_sub_pd(_mm_load_pd(c.lo[k]), pk), zero);
    const __m128d above = _mm_max_pd(_mm_sub_pd(pk, _mm_load_pd(c.hi[k])), zero);
    const __m128d e = _mm_add_pd(below, above);
    const __m128d e2 = _mm_mul_pd(e, e);
    sum = k == 0 ? e2 : _mm_add_pd(sum, e2);
  }
  _mm_storeu_pd(out, sum);
#else
  for (int s = 0; s < 2; ++s)
    out[s] = box_dist2(p, {c.lo[0][s], c.lo[1][s], c.lo[2][s]}, {c.hi[0][s], c.hi[1][s], c.hi[2][s]});
#endif
}

namespace {

// Closest point on segment [a, b] to p, as parameter s in [0, 1].
inline double segment_param(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = norm2(ab);
  if (!(len2 > 0)) return 0;
  return std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
}

// Zero-area triangle: the closest of its three edges (which contain every point of it).
PointTriangle closest_on_degenerate(const Vec3& p, const Vec3* v) {
  PointTriangle best{v[0], {1, 0, 0}, norm2(p - v[0])};
  for (int e = 0; e < 3; ++e) {
    const int i = e, j = (e + 1) % 3;
    const double s = segment_param(p, v[i], v[j]);
    const Vec3 q = v[i] + (v[j] - v[i]) * s;
    const double d2 = norm2(p - q);
    if (d2 < best.dist2) {
      best.point = q;
      best.dist2 = d2;
      best.b[0] = best.b[1] = best.b[2] = 0;
      best.b[i] = 1 - s;
      best.b[j] += s;
    }
  }
  return best;
}

inline PointTriangle make_result(const Vec3& p, const Vec3& a, const Vec3& ab, const Vec3& ac, double v, double w) {
  PointTriangle r;
  r.point = a + ab * v + ac * w;
  r.b[0] = 1 - v - w;
  r.b[1] = v;
  r.b[2] = w;
  r.dist2 = norm2(p - r.point);
  return r;
}

// num / den where den > 0 in exact arithmetic; 0 when rounding made it vanish.
inline double safe_ratio(double num, double den) { return den > 0 ? std::clamp(num / den, 0.0, 1.0) : 0.0; }

// Zero-area test of closest_point_on_triangle (the BVH stores it per triangle).
inline bool zero_area(const Vec3& a, const Vec3& b, const Vec3& c) { return !(norm2(cross(b - a, c - a)) > 0); }

// Inline body of closest_point_on_triangle, so the BVH query loop can inline it;
// `flat` = zero_area(a, b, c).
inline PointTriangle point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, bool flat) {
  const Vec3 ab = b - a, ac = c - a;
  if (flat) {
    const Vec3 v[3] = {a, b, c};
    return closest_on_degenerate(p, v);
  }
  // Voronoi regions of the vertices, then edges, then the face (Ericson 5.1.5).
  const Vec3 ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return make_result(p, a, ab, ac, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return make_result(p, a, ab, ac, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return make_result(p, a, ab, ac, safe_ratio(d1, d1 - d3), 0);
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return make_result(p, a, ab, ac, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return make_result(p, a, ab, ac, 0, safe_ratio(d2, d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    // Edge bc: point = b + s (c - b) = a + (1-s) ab + s ac.
    const double s = safe_ratio(d4 - d3, (d4 - d3) + (d5 - d6));
    return make_result(p, a, ab, ac, 1 - s, s);
  }
  const double denom = va + vb + vc;
  if (!(denom > 0)) {  // only through rounding on an almost flat triangle
    const Vec3 v[3] = {a, b, c};
    return closest_on_degenerate(p, v);
  }
  const double v = vb / denom, w = vc / denom;
  return make_result(p, a, ab, ac, v, w);
}

}  // namespace

PointTriangle closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return point_triangle(p, a, b, c, zero_area(a, b, c));
}

bool line_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c,
                   double& t, double bary[3]) {
  constexpr double kBaryEps = 1e-9;
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 pvec = cross(d, e2);
  const double det = dot(e1, pvec);
  // Relative test: |det| = |d| |e1 x e2| |cos angle(d, normal)|.
  const double scale = std::sqrt(norm2(d) * norm2(cross(e1, e2)));
  if (!(std::fabs(det) > 1e-12 * scale) || !(scale > 0)) return false;
  const double inv = 1.0 / det;
  const Vec3 tvec = o - a;
  const double u = dot(tvec, pvec) * inv;
  if (u < -kBaryEps || u > 1 + kBaryEps) return false;
  const Vec3 qvec = cross(tvec, e1);
  const double v = dot(d, qvec) * inv;
  if (v < -kBaryEps || u + v > 1 + kBaryEps) return false;
  t = dot(e2, qvec) * inv;
  bary[0] = 1 - u - v;
  bary[1] = u;
  bary[2] = v;
  return std::isfinite(t);
}

// Builds the nodes and order_ from per-triangle boxes and centroids. Large ranges build their
// two halves at once (TBB tasks); the nodes are numbered as the serial depth-first build
// numbers them (a node's two children next to each other, allocated when it splits; a
// subtree's descendants contiguous, the left subtree's first), so the layout, and with it
// every query's answer, is the same for any thread count. The queries read the nodes as
// ChildPairs (to_pairs).
struct BVHBuilder {
  struct Node {
    Vec3 lo, hi;
    uint32_t first;  // leaf: first index into order_; inner: index of left child
    uint32_t count;  // leaf: number of triangles (>0); inner: 0 (right child = first + 1)
  };
  TriangleBVH& bvh;
  std::vector<Box> tri_box;
  std::vector<Vec3> centroid;

  explicit BVHBuilder(TriangleBVH& b) : bvh(b) {}

  // Below this many triangles a subtree builds on one thread (about a millisecond).
  static constexpr uint32_t kParallelTriangles = 1 << 15;
  static constexpr int kParallelDepth = 6;  // up to 64 subtrees at once

  void build() {
    const Mesh& m = bvh.mesh_;
    const uint32_t n = static_cast<uint32_t>(m.triangles.size());
    tri_box.resize(n);
    centroid.resize(n);
    bvh.order_.resize(n);
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 4096), [&](const tbb::blocked_range<uint32_t>& r) {
      for (uint32_t t = r.begin(); t < r.end(); ++t) {
        Box b;
        for (int k = 0; k < 3; ++k) b.add(m.positions[m.triangles[t][k]]);
        tri_box[t] = b;
        centroid[t] = (b.lo + b.hi) * 0.5;
        bvh.order_[t] = t;
      }
    });
    bvh.pairs_.clear();
    bvh.empty_ = n == 0;
    if (n == 0) return;
    to_pairs(build_range(0, n, 0));
    copy_triangles();
  }

  // The query layout: one ChildPair per inner node. Children are allocated in pairs at
  // (1, 2), (3, 4), ... (both builds number them so), so inner node i's pair is
  // (nodes[i].first - 1) / 2, and the pairs keep the depth-first order of the nodes.
  void to_pairs(const std::vector<Node>& nodes) {
    const auto pair_of = [](const Node& nd) { return (nd.first - 1) / 2; };
    bvh.pairs_.assign((nodes.size() - 1) / 2, TriangleBVH::ChildPair{});
    for (const Node& nd : nodes) {
      if (nd.count > 0) continue;
      TriangleBVH::ChildPair& c = bvh.pairs_[pair_of(nd)];
      for (int s = 0; s < 2; ++s) {
        const Node& ch = nodes[nd.first + s];
        for (int k = 0; k < 3; ++k) {
          c.lo[k][s] = ch.lo[k];
          c.hi[k][s] = ch.hi[k];
        }
        c.first[s] = ch.count > 0 ? ch.first : pair_of(ch);
        c.count[s] = ch.count;
      }
    }
    bvh.root_lo_ = nodes[0].lo;
    bvh.root_hi_ = nodes[0].hi;
    bvh.root_first_ = nodes[0].count > 0 ? nodes[0].first : pair_of(nodes[0]);
    bvh.root_count_ = nodes[0].count;
  }

  // The subtree over order_[first, first+count): its root at index 0, its descendants
  // numbered from 1 in the serial order.
  std::vector<Node> build_range(uint32_t first, uint32_t count, int depth) {
    if (count < kParallelTriangles || depth >= kParallelDepth) return build_serial(first, count, depth);
    Box bounds;
    for (uint32_t i = first; i < first + count; ++i) bounds.add(tri_box[bvh.order_[i]]);
    const uint32_t left_count = split(first, count, bounds, depth);
    if (left_count == 0) return build_serial(first, count, depth);  // a leaf (recomputes the bounds)
    std::vector<Node> L, R;
    tbb::parallel_invoke([&] { L = build_range(first, left_count, depth + 1); },
                         [&] { R = build_range(first + left_count, count - left_count, depth + 1); });
    // Serial numbering: root, its children (1, 2), the left subtree's descendants from 3,
    // then the right one's.
    std::vector<Node> out(1 + L.size() + R.size());
    out[0] = {bounds.lo, bounds.hi, 1, 0};
    const auto place = [&](const std::vector<Node>& sub, uint32_t root, uint32_t base) {
      const auto at = [&](uint32_t i) { return i == 0 ? root : base + i - 1; };
      for (uint32_t i = 0; i < sub.size(); ++i) {
        Node nd = sub[i];
        if (nd.count == 0) nd.first = at(nd.first);
        out[at(i)] = nd;
      }
    };
    place(L, 1, 3);
    place(R, 2, 3 + static_cast<uint32_t>(L.size()) - 1);
    return out;
  }

  // Iterative depth-first build of one range (the serial order build_range reproduces).
  std::vector<Node> build_serial(uint32_t first, uint32_t count, int depth) {
    std::vector<Node> nodes;
    nodes.reserve(2 * static_cast<size_t>(count) / kLeafSize + 2);
    nodes.push_back({});
    struct Work { uint32_t node, first, count; int depth; };
    std::vector<Work> work{{0, first, count, depth}};
    while (!work.empty()) {
      const Work w = work.back();
      work.pop_back();
      Box bounds;
      for (uint32_t i = w.first; i < w.first + w.count; ++i) bounds.add(tri_box[bvh.order_[i]]);
      nodes[w.node].lo = bounds.lo;
      nodes[w.node].hi = bounds.hi;
      const uint32_t left_count = w.count <= kLeafSize ? 0 : split(w.first, w.count, bounds, w.depth);
      if (left_count == 0) {
        nodes[w.node].first = w.first;
        nodes[w.node].count = w.count;
        continue;
      }
      const uint32_t left = static_cast<uint32_t>(nodes.size());
      nodes.push_back({});
      nodes.push_back({});
      nodes[w.node].first = left;
      nodes[w.node].count = 0;
      work.push_back({left + 1, w.first + left_count, w.count - left_count, w.depth + 1});
      work.push_back({left, w.first, left_count, w.depth + 1});
    }
    return nodes;
  }

  // Partitions order_[first, first+count) and returns the size of the left part, or 0
  // to make a leaf. Binned SAH on centroids; median split when SAH cannot separate.
  uint32_t split(uint32_t first, uint32_t count, const Box& bounds, int depth) {
    uint32_t* ids = bvh.order_.data() + first;
    Box cbox;
    for (uint32_t i = 0; i < count; ++i) cbox.add(centroid[ids[i]]);
    int axis = 0;
    const Vec3 ext = cbox.hi - cbox.lo;
    if (ext.y > ext[axis]) axis = 1;
    if (ext.z > ext[axis]) axis = 2;
    if (!(ext[axis] > 0)) return median_split(ids, count, axis);  // all centroids coincide
    if (depth >= kMaxSahDepth) return median_split(ids, count, axis);

    double best_cost = static_cast<double>(count);  // leaf cost (intersection cost 1, traversal ~1)
    int best_axis = -1, best_bin = -1;
    // The bins of all three axes in one pass over the triangles (min/max and counts: the
    // same bins in any order).
    Box bins[3][kBins];
    uint32_t bin_counts[3][kBins] = {};
    double axis_scale[3];
    for (int a = 0; a < 3; ++a) axis_scale[a] = ext[a] > 0 ? kBins / ext[a] : 0.0;
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t t = ids[i];
      const Box& tb = tri_box[t];
      for (int a = 0; a < 3; ++a) {
        if (!(ext[a] > 0)) continue;
        const int b = bin_of(centroid[t][a], cbox.lo[a], axis_scale[a]);
        bins[a][b].add(tb);
        ++bin_counts[a][b];
      }
    }
    for (int a = 0; a < 3; ++a) {
      if (!(ext[a] > 0)) continue;
      const Box* bin_box = bins[a];
      const uint32_t* bin_count = bin_counts[a];
      // Sweep: right-side areas/counts first, then left side while evaluating cuts.
      double right_area[kBins];
      uint32_t right_count[kBins];
      Box acc;
      uint32_t cnt = 0;
      for (int b = kBins - 1; b > 0; --b) {
        acc.add(bin_box[b]);
        cnt += bin_count[b];
        right_area[b] = acc.half_area();
        right_count[b] = cnt;
      }
      acc = Box();
      cnt = 0;
      const double inv_area = 1.0 / std::max(bounds.half_area(), 1e-300);
      for (int b = 0; b < kBins - 1; ++b) {
        acc.add(bin_box[b]);
        cnt += bin_count[b];
        if (cnt == 0 || right_count[b + 1] == 0) continue;
        const double cost = 1.0 + (acc.half_area() * cnt + right_area[b + 1] * right_count[b + 1]) * inv_area;
        if (cost < best_cost) { best_cost = cost; best_axis = a; best_bin = b; }
      }
    }
    if (best_axis < 0) {
      if (count <= kMaxLeafSize) return 0;
      return median_split(ids, count, axis);
    }
    const double scale = kBins / ext[best_axis];
    uint32_t* mid = std::partition(ids, ids + count, [&](uint32_t t) {
      return bin_of(centroid[t][best_axis], cbox.lo[best_axis], scale) <= best_bin;
    });
    const uint32_t left = static_cast<uint32_t>(mid - ids);
    if (left == 0 || left == count) return median_split(ids, count, axis);
    return left;
  }

  static int bin_of(double c, double lo, double scale) {
    const int b = static_cast<int>((c - lo) * scale);
    return std::clamp(b, 0, kBins - 1);
  }

  uint32_t median_split(uint32_t* ids, uint32_t count, int axis) {
    const uint32_t half = count / 2;
    std::nth_element(ids, ids + half, ids + count, [&](uint32_t a, uint32_t b) {
      const double ca = centroid[a][axis], cb = centroid[b][axis];
      return ca < cb || (ca == cb && a < b);  // total order: deterministic layout
    });
    return half;
  }

  // Leaf-ordered copy of the corner positions: queries read contiguous memory.
  void copy_triangles() {
    const Mesh& m = bvh.mesh_;
    bvh.corners_.resize(3 * bvh.order_.size());
    bvh.flat_.resize(bvh.order_.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, bvh.order_.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i < r.end(); ++i) {
        for (int k = 0; k < 3; ++k) bvh.corners_[3 * i + k] = m.positions[m.triangles[bvh.order_[i]][k]];
        bvh.flat_[i] = zero_area(bvh.corners_[3 * i], bvh.corners_[3 * i + 1], bvh.corners_[3 * i + 2]);
      }
    });
    bvh.scale_ = bvh.empty_ ? 0.0 : norm(bvh.root_hi_ - bvh.root_lo_);
  }
};

TriangleBVH::TriangleBVH(const Mesh& mesh) : mesh_(mesh) {
  BVHBuilder builder(*this);
  builder.build();
}

TriangleBVH::Closest TriangleBVH::closest_point(const Vec3& p, double max_dist2) const {
  Closest best;
  if (empty_ || !is_finite(p)) return best;  // a NaN point would visit every node
  double best_d2 = max_dist2;
  // Each entry keeps its box distance, computed when it was pushed: a popped node is
  // pruned against the bound as it is now without measuring its box a second time.
  struct Entry {
    uint32_t first, count;  // as ChildPair::first/count
    double d2;
  };
  Entry stack[kStackSize];
  int sp = 0;
  stack[sp++] = {root_first_, root_count_, box_dist2(p, root_lo_, root_hi_)};
  while (sp > 0) {
    const Entry top = stack[--sp];
    if (top.d2 > best_d2) continue;
    if (top.count > 0) {
      for (uint32_t i = top.first; i < top.first + top.count; ++i) {
        const PointTriangle r = point_triangle(p, corners_[3 * i], corners_[3 * i + 1], corners_[3 * i + 2], flat_[i]);
        // <= so that a query whose bound equals the answer still finds it; the
        // first face reaching the minimum wins, in a fixed traversal order.
        if (r.dist2 < best.dist2 && r.dist2 <= best_d2) {
          best_d2 = r.dist2;
          best.dist2 = r.dist2;
          best.face = order_[i];
          best.point = r.point;
          for (int k = 0; k < 3; ++k) best.b[k] = r.b[k];
        }
      }
      continue;
    }
    // Visit the nearer child first; push it last.
    const ChildPair& c = pairs_[top.first];
    double d[2];
    pair_dist2(p, c, d);
    const int near = d[0] <= d[1] ? 0 : 1, far = 1 - near;
    if (d[far] <= best_d2) stack[sp++] = {c.first[far], c.count[far], d[far]};
    if (d[near] <= best_d2) stack[sp++] = {c.first[near], c.count[near], d[near]};
  }
  return best;
}

namespace {

// Does the line o + t*d (t in [t0, t1]) meet the box padded by `pad`? Handles d[k] == 0.
inline bool line_hits_box(const Vec3& o, const Vec3& inv, const Vec3& d, double t0, double t1,
                          const Vec3& lo, const Vec3& hi, double pad) {
  for (int k = 0; k < 3; ++k) {
    const double l = lo[k] - pad, h = hi[k] + pad;
    if (d[k] == 0) {
      if (o[k] < l || o[k] > h) return false;
      continue;
    }
    double ta = (l - o[k]) * inv[k], tb = (h - o[k]) * inv[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

// line_hits_box of both boxes of a ChildPair, two lanes at a time, with the same
// comparisons: a NaN slab bound (0 * inf) is ignored as std::max/min ignore it there, and
// once t0 > t1 it stays so (t0 only grows, t1 only shrinks), so not returning early gives
// the same answers.
inline void TriangleBVH::line_hits_pair(const Vec3& o, const Vec3& inv, const Vec3& d, double t0, double t1,
                                        const ChildPair& c, double pad, bool out[2]) {
#if defined(__SSE2__)
  const __m128d vpad = _mm_set1_pd(pad);
  __m128d lo_t = _mm_set1_pd(t0), hi_t = _mm_set1_pd(t1);
  __m128d outside = _mm_setzero_pd();  // all ones in a lane that a zero-direction axis rules out
  for (int k = 0; k < 3; ++k) {
    const __m128d l = _mm_sub_pd(_mm_load_pd(c.lo[k]), vpad), h = _mm_add_pd(_mm_load_pd(c.hi[k]), vpad);
    const __m128d ok = _mm_set1_pd(o[k]);
    if (d[k] == 0) {
      outside = _mm_or_pd(outside, _mm_or_pd(_mm_cmplt_pd(ok, l), _mm_cmpgt_pd(ok, h)));
      continue;
    }
    const __m128d ik = _mm_set1_pd(inv[k]);
    const __m128d ta = _mm_mul_pd(_mm_sub_pd(l, ok), ik), tb = _mm_mul_pd(_mm_sub_pd(h, ok), ik);
    // if (ta > tb) swap: near = ta > tb ? tb : ta, far = ta > tb ? ta : tb.
    const __m128d near = _mm_min_pd(tb, ta), far = _mm_max_pd(ta, tb);
    lo_t = _mm_max_pd(near, lo_t);  // std::max(t0, near): near when t0 < near
    hi_t = _mm_min_pd(far, hi_t);   // std::min(t1, far): far when far < t1
  }
  const int miss = _mm_movemask_pd(_mm_or_pd(outside, _mm_cmpgt_pd(lo_t, hi_t)));
  out[0] = !(miss & 1);
  out[1] = !(miss & 2);
#else
  for (int s = 0; s < 2; ++s)
    out[s] = line_hits_box(o, inv, d, t0, t1, {c.lo[0][s], c.lo[1][s], c.lo[2][s]},
                           {c.hi[0][s], c.hi[1][s], c.hi[2][s]}, pad);
#endif
}

namespace {

bool share_vertex(const Tri& a, const Tri& b) {
  for (uint32_t x : a)
    for (uint32_t y : b)
      if (x == y) return true;
  return false;
}

double min_bary(const TriangleBVH::LineHit& h) { return std::min({h.b[0], h.b[1], h.b[2]}); }

}  // namespace

void TriangleBVH::intersect_line(const Vec3& origin, const Vec3& dir, double tmin, double tmax,
                                 std::vector<LineHit>& hits) const {
  hits.clear();
  if (empty_ || !(norm2(dir) > 0) || !is_finite(origin) || !is_finite(dir) || tmin > tmax) return;
  const Vec3 inv{1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z};
  // Boxes are padded a little so that hits accepted by the barycentric epsilon
  // (just outside a triangle) are never culled by the traversal.
  const double pad = 1e-9 * scale_ + 1e-300;
  // A node's box is tested before it is pushed (the root's here): the order in which
  // leaves are visited is that of testing each box as it is popped.
  struct Entry {
    uint32_t first, count;  // as ChildPair::first/count
  };
  Entry stack[kStackSize];
  int sp = 0;
  if (line_hits_box(origin, inv, dir, tmin, tmax, root_lo_, root_hi_, pad)) stack[sp++] = {root_first_, root_count_};
  while (sp > 0) {
    const Entry top = stack[--sp];
    if (top.count == 0) {
      const ChildPair& c = pairs_[top.first];
      bool hit[2];
      line_hits_pair(origin, inv, dir, tmin, tmax, c, pad, hit);
      for (int s = 1; s >= 0; --s)  // the right child below the left one: the left is visited first
        if (hit[s]) stack[sp++] = {c.first[s], c.count[s]};
      continue;
    }
    for (uint32_t i = top.first; i < top.first + top.count; ++i) {
      LineHit h;
      if (line_triangle(origin, dir, corners_[3 * i], corners_[3 * i + 1], corners_[3 * i + 2], h.t, h.b) &&
          h.t >= tmin && h.t <= tmax) {
        h.face = order_[i];
        hits.push_back(h);
      }
    }
  }
  // A line through a shared edge or vertex hits every face around it at the same t:
  // keep one hit per such cluster (the one deepest inside its face).
  std::sort(hits.begin(), hits.end(), [](const LineHit& a, const LineHit& b) {
    return a.t < b.t || (a.t == b.t && a.face < b.face);
  });
  const double ttol = 1e-9 * scale_ / norm(dir);
  size_t kept = 0, cluster = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    if (kept > 0 && hits[i].t - hits[kept - 1].t > ttol) cluster = kept;
    bool merged = false;
    for (size_t j = cluster; j < kept; ++j) {
      if (!share_vertex(mesh_.triangles[hits[j].face], mesh_.triangles[hits[i].face])) continue;
      if (min_bary(hits[i]) > min_bary(hits[j])) hits[j] = hits[i];
      merged = true;
      break;
    }
    if (!merged) hits[kept++] = hits[i];
  }
  hits.resize(kept);
  std::stable_sort(hits.begin(), hits.end(),
                   [](const LineHit& a, const LineHit& b) { return std::fabs(a.t) < std::fabs(b.t); });
}

}  // namespace nmsh
