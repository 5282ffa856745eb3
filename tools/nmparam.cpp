// nmparam: build the MAPS parameterization of a mesh over a coarse base mesh and report
// its quality (folds, unmapped vertices, distortion, time); optionally write the base mesh
// and the input coloured by base face.
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "codec/mesh/validate.h"
#include "codec/param/patch_colors.h"
#include "codec/param/parameterization.h"
#include "common/cli.h"
#include "common/parallel.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

const char* kUsage =
    "usage: nmparam INPUT [options]\n"
    "MAPS parameterization of INPUT (PLY, OBJ, OFF, STL) over a coarse base mesh.\n"
    "The input is validated (manifold, oriented) and safely repaired first.\n"
    "\n"
    "options:\n"
    "  --json               print one JSON object on stdout: folds, unmapped_vertices,\n"
    "                       base_vertices, base_faces, seconds, distortion (median, p95, max,\n"
    "                       before/after smoothing; sigma_max/sigma_min per input triangle),\n"
    "                       stretch and area distortion in face units (stretch_l2, stretch_linf_*,\n"
    "                       area_*, *_before), euler characteristics, boundary loops, peak_rss_mb, ...\n"
    "  --base-out FILE      write the base mesh (format from the extension)\n"
    "  --patches-out FILE   write the input as PLY with per-vertex colours by base face\n"
    "  --base-size N        stop simplifying at N base vertices (default 0: automatic, stop\n"
    "                       where the guards stop)\n"
    "  --smooth-iterations N  relaxation sweeps after simplification (default 10; 0: none)\n"
    "  --stretch-rounds N   rounds of stretch-minimizing relaxation after the smoothing\n"
    "                       (default 0: off; lowers the L2 stretch, not the remesh error)\n"
    "  --max-area-ratio R   no base face larger than R x the mean base face area when it is\n"
    "                       created (default 3; 0: no limit)\n"
    "  --feature-angle DEG  dihedral angle above which an edge is a feature kept on base\n"
    "                       edges (default 60; 0: no features)\n"
    "  --threads N          worker threads (default 0 = every core); same output for any N\n"
    "  -v                   progress of the simplification on stderr\n"
    "  -q, --quiet          print nothing but errors\n"
    "  -h, --help           show this help and exit\n"
    "exit status: 0 on success, 1 on any error or if the map has folds or unmapped vertices\n";

// One-line error and exit 1 (common/cli.h); `return fail(...)` keeps main's shape.
[[noreturn]] int fail(const std::string& msg) { cli::fail(msg); }

std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += char(c);
    else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else
      o += char(c);
  }
  return o + "\"";
}


}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmparam";
  std::string input, base_out, patches_out;
  bool json = false, quiet = false;
  int threads = 0;
  ParamOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "-v") {
      opt.verbose = true;
    } else if (a == "-q" || a == "--quiet") {
      quiet = true;
    } else if (a == "--base-out") {
      base_out = value();
    } else if (a == "--patches-out") {
      patches_out = value();
    } else if (a == "--base-size") {
      opt.target_base_vertices = cli::int_option(a, value(), 0, 1 << 30);
    } else if (a == "--smooth-iterations") {
      opt.smooth_iterations = cli::int_option(a, value(), 0, 100000);
      opt.smooth = opt.smooth_iterations > 0;
    } else if (a == "--stretch-rounds") {
      opt.stretch_rounds = cli::int_option(a, value(), 0, 1000);
    } else if (a == "--max-area-ratio") {
      opt.max_base_area_ratio = cli::number(a, value(), 0, 1e300);
    } else if (a == "--feature-angle") {
      opt.feature_angle_deg = cli::number(a, value(), 0, 180);
    } else if (a == "--threads") {
      threads = cli::threads(a, value());
    } else if (!a.empty() && a[0] == '-' && a != "-") {
      return fail("unknown option '" + a + "' (see --help)");
    } else if (input.empty()) {
      input = a;
    } else {
      return fail("more than one input file ('" + input + "' and '" + a + "')");
    }
  }
  if (input.empty()) return fail("no input file (see --help)");
  if (quiet) opt.verbose = false;
  const ThreadLimit thread_limit(threads);

  Mesh mesh;
  std::string err;
  if (!read_mesh(input, mesh, err)) return fail(err);
  ValidationReport vrep;
  if (!validate_mesh(input, mesh, ValidationOptions{}, vrep, err)) return fail(err);
  if (!quiet)
    for (const std::string& r : vrep.repairs) std::fprintf(stderr, "nmparam: %s: repaired: %s\n", input.c_str(), r.c_str());

  auto param = build_maps_parameterization(mesh, opt, err);
  if (!param) return fail(input + ": " + err);
  const ParamStats& st = param->stats();

  if (!base_out.empty() && !write_mesh(base_out, param->base(), err)) return fail(err);
  if (!patches_out.empty() && !write_patch_ply(patches_out, *param, err)) return fail(err);

  const Mesh& base = param->base();
  const long chi_in = vrep.euler_characteristic;
  ValidationReport brep;
  Mesh base_copy = base;
  ValidationOptions no_repair;
  no_repair.repair = false;
  std::string berr;
  const bool base_ok = validate_mesh("base", base_copy, no_repair, brep, berr);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double rss_mb = double(ru.ru_maxrss) / 1024.0;

  if (json) {
    std::string o = "{";
    auto add = [&](const char* k, const std::string& v) { o += (o.size() > 1 ? ", " : "") + quoted(k) + ": " + v; };
    add("input", quoted(input));
    add("vertices", std::to_string(mesh.positions.size()));
    add("faces", std::to_string(mesh.triangles.size()));
    add("folds", std::to_string(st.folds));
    add("unmapped_vertices", std::to_string(st.unmapped_vertices));
    add("base_vertices", std::to_string(st.base_vertices));
    add("base_faces", std::to_string(st.base_faces));
    add("seconds", num(st.seconds));
    add("simplify_seconds", num(st.simplify_seconds));
    add("smooth_seconds", num(st.smooth_seconds));
    add("index_seconds", num(st.index_seconds));
    add("rounds", std::to_string(st.rounds));
    add("feature_edges", std::to_string(st.feature_edges));
    add("no_chart_triangles", std::to_string(st.no_chart_triangles));
    add("fan_chart_triangles", std::to_string(st.fan_chart_triangles));
    add("distortion_measure", quoted("sigma_max/sigma_min of input triangle -> hinge chart"));
    add("distortion_median_before", num(st.distortion_median_before));
    add("distortion_p95_before", num(st.distortion_p95_before));
    add("distortion_max_before", num(st.distortion_max_before));
    add("distortion_median", num(st.distortion_median));
    add("distortion_p95", num(st.distortion_p95));
    add("distortion_max", num(st.distortion_max));
    add("stretch_measure", quoted("face units (every base face the same area); per input triangle singular values "
                                  "G >= g of parameter -> surface, area = G*g; quantiles weighted by 3D area"));
    add("stretch_l2_before", num(st.stretch_l2_before));
    add("stretch_linf_p99_before", num(st.stretch_linf_p99_before));
    add("area_p99_before", num(st.area_p99_before));
    add("area_over4_before", num(st.area_over4_before));
    add("stretch_l2", num(st.stretch_l2));
    add("stretch_linf_median", num(st.stretch_linf_median));
    add("stretch_linf_p99", num(st.stretch_linf_p99));
    add("stretch_linf_max", num(st.stretch_linf_max));
    add("area_median", num(st.area_median));
    add("area_p99", num(st.area_p99));
    add("area_max", num(st.area_max));
    add("area_over4", num(st.area_over4));
    add("stretch_seconds", num(st.stretch_seconds));
    add("fold_retries", std::to_string(st.fold_retries));
    add("kept_for_folds", std::to_string(st.kept_for_folds));
    add("euler_input", std::to_string(chi_in));
    add("euler_base", base_ok ? std::to_string(brep.euler_characteristic) : "null");
    add("boundary_loops_input", std::to_string(vrep.boundary_loops));
    add("boundary_loops_base", base_ok ? std::to_string(brep.boundary_loops) : "null");
    add("peak_rss_mb", num(rss_mb));
    std::printf("%s}\n", o.c_str());
  } else if (!quiet) {
    std::printf("%s: %zu vertices -> base %zu vertices / %zu faces in %.2f s (%d rounds)\n", input.c_str(),
                mesh.positions.size(), st.base_vertices, st.base_faces, st.seconds, st.rounds);
    std::printf("folds %zu, unmapped vertices %zu, triangles in a fan chart %zu / in no chart %zu, feature edges %zu\n",
                st.folds, st.unmapped_vertices, st.fan_chart_triangles, st.no_chart_triangles, st.feature_edges);
    std::printf("distortion (sigma_max/sigma_min): median %.3f p95 %.3f max %.3g before smoothing; "
                "median %.3f p95 %.3f max %.3g after\n",
                st.distortion_median_before, st.distortion_p95_before, st.distortion_max_before, st.distortion_median,
                st.distortion_p95, st.distortion_max);
    std::printf("stretch (face units): L2 %.3f, Linf median %.2f p99 %.2f max %.3g, area median %.2f p99 %.2f, "
                "area > 4 on %.2f%% of the surface; before relaxation: L2 %.3f, Linf p99 %.2f, area p99 %.2f, > 4 %.2f%%\n",
                st.stretch_l2, st.stretch_linf_median, st.stretch_linf_p99, st.stretch_linf_max, st.area_median,
                st.area_p99, 100 * st.area_over4, st.stretch_l2_before, st.stretch_linf_p99_before, st.area_p99_before,
                100 * st.area_over4_before);
    std::printf("euler characteristic input %ld base %d, boundary loops input %zu base %zu, peak RSS %.0f MB\n", chi_in,
                brep.euler_characteristic, vrep.boundary_loops, brep.boundary_loops, rss_mb);
  }
  if (!base_ok) return fail(input + ": base mesh is invalid: " + berr);
  if (brep.euler_characteristic != chi_in || brep.boundary_loops != vrep.boundary_loops)
    return fail(input + ": base mesh topology differs from the input's");
  if (st.no_chart_triangles > 0)
    return fail(input + ": " + std::to_string(st.no_chart_triangles) + " input triangles fit in no chart");
  if (st.folds > 0) return fail(input + ": " + std::to_string(st.folds) + " input triangles fold in the parameterization");
  if (st.unmapped_vertices > 0) return fail(input + ": " + std::to_string(st.unmapped_vertices) + " vertices unmapped");
  return 0;
}
