// The MAPS parameterization object behind build_maps_parameterization (parameterization.h).
//
// Charts: hinge charts of base faces (isometric unfolding, see base_charts.h) and, only
// when no hinge chart holds the points, the conformal star of a base vertex.
// evaluate: each base face keeps a uniform grid over the images (in its own frame) of the
// input triangles that overlap it; a query is one cell lookup. invert: the barycentric
// combination of the input triangle's vertex images in a hinge chart holding all three.
// All const methods are free of caches and safe to call from several threads.
#pragma once
#include <memory>

#include "codec/param/base_charts.h"
#include "codec/param/maps_simplify.h"
#include "codec/param/parameterization.h"

namespace nmsh {

class MapsParameterization final : public Parameterization {
 public:
  MapsParameterization(const Mesh& input, SimplifyResult&& simplified);
  // Smooth (if asked), then build the evaluation index and the statistics: relax, then
  // complete (the retry loop checks for folds in between).
  void finish(const ParamOptions& opt);
  void relax(const ParamOptions& opt);
  void complete();

  const Mesh& input() const override { return input_; }
  const Mesh& base() const override { return base_; }
  const std::vector<uint32_t>& base_vertex_origin() const override { return origin_; }
  const std::vector<ParamPoint>& vertex_params() const override { return params_; }
  bool evaluate(const ParamPoint& p, SurfacePoint* on_input, Vec3* position) const override;
  bool invert(const SurfacePoint& s, ParamPoint* p) const override;
  bool chart_for(const ParamPoint* pts, int n, Chart* chart) const override;
  bool triangle_chart(const ParamPoint pts[3], Chart* chart, Vec2 q[3]) const override;
  bool to_plane(const Chart& chart, const ParamPoint& p, Vec2* q) const override;
  bool from_plane(const Chart& chart, Vec2 q, ParamPoint* p) const override;
  const ParamStats& stats() const override { return stats_; }

  const BaseCharts& charts() const { return charts_; }
  ParamStats& mutable_stats() { return stats_; }
  const std::vector<std::array<uint32_t, 2>>& base_feature_edges() const { return base_feature_edges_; }
  // Image of input triangle t: in a hinge chart (its centre in *center), or, when no hinge
  // chart holds its vertices, in a fan chart around a base vertex (*center = kNone, the
  // chart in *fan if given). False if neither exists.
  // Input triangles whose image is folded or that fit in no chart.
  std::vector<uint32_t> bad_triangles() const;
  // Every triangle in `tris` has all three corners fixed for the relaxation (base
  // vertices, boundary and feature points, unmapped vertices).
  bool fixed_for_smoothing(const std::vector<uint32_t>& tris) const;
  // Input triangles whose largest stretch (face units, param_stretch.h) exceeds `limit`.
  std::vector<uint32_t> overstretched_triangles(double limit) const;
  bool triangle_image(uint32_t t, uint32_t* center, std::array<Vec2, 3>* x, Chart* fan = nullptr) const;

 private:
  struct Entry {
    uint32_t tri;
    uint32_t wide;          // 1: image from a chart wider than a hinge or fan (less consistent)
    std::array<Vec2, 3> y;  // the triangle's image in the face's own frame
  };
  struct Grid {
    Vec2 lo;
    double inv_cell = 1;
    int n = 1;                // n x n cells
    uint32_t first_cell = 0;  // into cell_start_
  };
  void measure_distortion(double* median, double* p95, double* max) const;
  void build_index();

  Mesh input_;
  Mesh base_;
  std::vector<uint32_t> origin_;
  std::vector<ParamPoint> params_;
  std::vector<uint8_t> constrained_;
  std::vector<std::array<uint32_t, 2>> base_feature_edges_;
  BaseCharts charts_;
  std::vector<uint32_t> vertex_tri_;  // one incident input triangle per vertex
  std::vector<Entry> entries_;        // grouped by base face
  std::vector<uint32_t> face_first_;  // base face -> first entry (size F+1)
  std::vector<Grid> grids_;
  std::vector<uint32_t> cell_start_, cell_items_;
  ParamStats stats_;
  bool before_measured_ = false;  // relax() measured the *_before statistics
  bool diagnostics_ = true;       // ParamOptions::diagnostics of the last relax()
};

// The fold retry's choice (build_maps_parameterization): marks in `keep` the corners of the
// `bad` input triangles and the vertices within `rings` triangle steps of them, and more
// steps while that adds nothing new; all vertices when nothing new is left to add. Returns
// the number kept. Vertices kept earlier do not grow rings of their own.
size_t keep_around(const Mesh& mesh, const std::vector<uint32_t>& bad, int rings, std::vector<uint8_t>& keep);

}  // namespace nmsh
