// The encoder-side pipeline shared by the tools and benchmarks: read and validate a
// mesh, parameterize it over a base mesh, build the BVH the remesher pierces with.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "codec/geometry/bvh.h"
#include "codec/mesh/validate.h"
#include "codec/param/parameterization.h"

namespace nmsh {

struct PreparedInput {
  std::string name;
  Mesh mesh;                                     // validated (and safely repaired) input
  ValidationReport report;                       // topology figures and repairs
  std::unique_ptr<Parameterization> param;       // over `mesh` (or its own generated input)
  std::shared_ptr<const TriangleBVH> bvh;        // over param->input() (shared by inputs over the same mesh)
  double read_seconds = 0, param_seconds = 0;
  // How `param` was built: a MAPS simplification with these options (the encoder may build
  // another base from them), or false for a generated input's analytic parameterization.
  bool simplified = false;
  ParamOptions param_options;
  const Mesh& input() const { return param->input(); }
};

struct PrepareOptions {
  ParamOptions param;
  bool verbose = false;
  std::function<void(const char* stage)> on_stage;  // "validating", "parameterizing" (progress)
};

// Read `path` and prepare it. "zone-sphere:N" / "sphere:N" name generated inputs with an
// analytic parameterization (N refinements of an icosahedron). False with a one-line
// message naming the file and the problem.
bool prepare_input(const std::string& path, const PrepareOptions& opt, PreparedInput* out, std::string* error);

// Signed volume of a closed mesh (divergence theorem).
double mesh_volume(const Mesh& m);

}  // namespace nmsh
