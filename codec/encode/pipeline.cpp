#include "codec/encode/pipeline.h"

#include <chrono>

#include "codec/mesh/validate.h"
#include "codec/param/regular_parameterization.h"
#include "common/mesh_io.h"

namespace nmsh {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

bool prepare_input(const std::string& path, const PrepareOptions& opt, PreparedInput* out, std::string* error) {
  out->name = path;
  const auto t0 = std::chrono::steady_clock::now();
  for (const char* prefix : {"zone-sphere:", "sphere:"}) {
    const std::string p(prefix);
    if (path.rfind(p, 0) == 0) {
      const int n = std::atoi(path.c_str() + p.size());
      if (n < 1 || n > 8) {
        *error = path + ": refinement count must be 1..8";
        return false;
      }
      out->param = p == "sphere:" ? std::unique_ptr<Parameterization>(make_sphere(n))
                                  : std::unique_ptr<Parameterization>(make_zone_sphere(n));
      out->mesh = out->param->input();
      out->read_seconds = 0;
      out->param_seconds = seconds_since(t0);
      out->bvh = std::make_unique<TriangleBVH>(out->param->input());
      return true;
    }
  }
  if (!read_mesh(path, out->mesh, *error)) return false;
  if (opt.on_stage) opt.on_stage("validating");
  if (!validate_mesh(path, out->mesh, ValidationOptions{}, out->report, *error)) return false;
  out->read_seconds = seconds_since(t0);
  const auto t1 = std::chrono::steady_clock::now();
  std::string perr;
  if (opt.on_stage) opt.on_stage("parameterizing");
  out->param = build_maps_parameterization(out->mesh, opt.param, perr);
  if (!out->param) {
    *error = path + ": " + perr;
    return false;
  }
  out->param_seconds = seconds_since(t1);
  out->simplified = true;
  out->param_options = opt.param;
  out->bvh = std::make_unique<TriangleBVH>(out->param->input());
  return true;
}

double mesh_volume(const Mesh& m) {
  double v = 0;
  for (const Tri& t : m.triangles)
    v += dot(m.positions[t[0]], cross(m.positions[t[1]], m.positions[t[2]]));
  return v / 6.0;
}

}  // namespace nmsh
