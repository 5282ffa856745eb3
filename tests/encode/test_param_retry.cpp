// The fold retry of build_maps_parameterization (codec/param/maps_parameterization.cpp):
// a first map whose every bad triangle has three fixed corners goes back to the
// simplification without being relaxed, because the relaxation cannot change which
// triangles are bad then. Checked here on the real case that takes that path (horse).
#include <doctest/doctest.h>

#include <string>

#include "codec/mesh/validate.h"
#include "codec/param/maps_parameterization.h"
#include "common/mesh_io.h"

using namespace nmsh;

TEST_CASE("shared corpus: horse's first map folds only at fixed corners, and the relaxation leaves exactly those triangles bad") {
  Mesh mesh;
  std::string err;
  REQUIRE_MESSAGE(read_mesh(std::string(NMSH_SHARED_CORPUS_DIR) + "/horse.ply", mesh, err), err);
  ValidationReport rep;
  REQUIRE_MESSAGE(validate_mesh("horse", mesh, ValidationOptions{}, rep, err), err);
  // The options build_maps_parameterization passes on its first attempt.
  const ParamOptions po;
  SimplifyOptions so;
  so.target_vertices = po.target_base_vertices;
  so.feature_angle_deg = po.feature_angle_deg;
  so.max_area_ratio = po.max_base_area_ratio;
  SimplifyResult sr;
  REQUIRE_MESSAGE(maps_simplify(mesh, so, sr, err), err);
  MapsParameterization p(mesh, std::move(sr));
  const std::vector<uint32_t> before = p.bad_triangles();
  REQUIRE(!before.empty());
  CHECK(p.fixed_for_smoothing(before));
  // Most triangles have a free corner: the test is not vacuous.
  size_t free_corner = 0;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) free_corner += !p.fixed_for_smoothing({t});
  CHECK(free_corner > mesh.triangles.size() / 2);
  p.relax(po);
  CHECK(p.bad_triangles() == before);
}
