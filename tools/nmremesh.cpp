// nmremesh: the remeshing stage on its own. Parameterizes the input, builds an INM, VNM
// or VVM pyramid and reports per level: vertices, non-normal count, error against the
// input (Metro distance), volume, time.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

#include "codec/encode/pipeline.h"
#include "codec/geometry/distance.h"
#include "codec/remesh/remesher.h"
#include "common/cli.h"
#include "common/json.h"
#include "common/parallel.h"
#include "tools/remesh_flags.h"
#include "common/mesh_io.h"

using namespace nmsh;
using cli::fail;
using cli::number;

namespace {

void usage() {
  std::printf(
      "usage: nmremesh INPUT -o OUT.ply [options]\n"
      "Build a normal-mesh pyramid of INPUT (PLY/OBJ/OFF/STL, or zone-sphere:N / sphere:N)\n"
      "and write its finest level.\n\n"
      "  -o FILE            output mesh (.ply/.obj/.off); required unless --stats only\n"
      "  --method M         inm | vnm | vvm (default vnm)\n"
      "  --levels N         refinement levels (default 0 = automatic)\n"
      "  --aperture A       pierce aperture, fraction of the edge (default 0.2)\n"
      "  --foot-reach F     also accept hits in the aperture around the predicted point's\n"
      "                     foot on the input, up to F apertures from the midpoint\n"
      "                     (default 1.5; 0 = the paper's rule only)\n"
      "  --vnm-levels N     vnm: variational on the finest N levels, interpolating below\n"
      "                     (default 0 = every level, as in the paper; nmenc uses 1)\n"
      "  --feature-angle A  creases: input edges with a dihedral angle above A degrees stay on\n"
      "                     base edges and every level keeps them sharp (default 60; 0 = off)\n"
      "  --base-size N      target base-mesh vertices (default 0 = automatic)\n"
      "  --all-levels       also write OUT.L0.ply ... OUT.Lk.ply\n"
      "  --colors           write vertex colours: base blue, normal grey, non-normal red\n"
      "  --stats FILE.json  per-level figures as JSON (top-level key \"levels\")\n"
      "  --samples N        distance samples per surface (default 300000)\n"
      "  --threads N        worker threads (default 0 = every core); same output for any N\n"
      "  -v, --verbose      progress per level on stderr\n"
      "  --quiet            no table on stdout\n"
      "  -h, --help         this help\n");
}

std::string level_path(const std::string& out, int level) {
  const size_t dot = out.rfind('.');
  const std::string stem = dot == std::string::npos ? out : out.substr(0, dot);
  const std::string ext = dot == std::string::npos ? ".ply" : out.substr(dot);
  return stem + ".L" + std::to_string(level) + ext;
}

}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmremesh";
  std::string input, output, stats_path;
  RemeshOptions ropt;
  PrepareOptions popt;
  bool all_levels = false, quiet = false, colors = false;
  size_t samples = 300000;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (a == "-h" || a == "--help") { usage(); return 0; }
    else if (a == "-o") output = value();
    else if (cli::remesh_flag(a, value, &ropt, &ropt.vnm_levels, &popt)) continue;
    else if (a == "--all-levels") all_levels = true;
    else if (a == "--colors") colors = true;
    else if (a == "--stats") stats_path = value();
    else if (a == "--samples") samples = std::strtoull(value().c_str(), nullptr, 10);
    else if (a == "-v" || a == "--verbose") { ropt.verbose = true; popt.verbose = true; }
    else if (a == "--quiet") quiet = true;
    else if (a == "--threads") threads = cli::threads(a, value());
    else if (!a.empty() && a[0] == '-') fail("unknown option " + a + " (see --help)");
    else if (input.empty()) input = a;
    else fail("more than one input given");
  }
  if (input.empty()) fail("no input mesh (see --help)");
  if (output.empty() && stats_path.empty()) fail("nothing to do: give -o OUT or --stats FILE");
  cli::check_remesh_flags(ropt, ropt.vnm_levels);
  const ThreadLimit thread_limit(threads);

  PreparedInput in;
  std::string err;
  if (!prepare_input(input, popt, &in, &err)) fail(err);
  RemeshResult res;
  if (!remesh(*in.param, *in.bvh, ropt, &res, &err)) fail(input + ": " + err);

  const Mesh& R = in.input();
  const double vol_in = mesh_volume(R);
  DistanceOptions dopt;
  dopt.samples = samples;
  const DistanceReference reference(R, dopt);
  std::vector<std::string> rows;
  if (!quiet)
    std::printf("%s: %zu vertices, base %zu vertices, method %s, param %.2fs, remesh %.2fs\n", input.c_str(),
                R.positions.size(), res.levels[0].positions.size(), method_name(ropt.method), in.param_seconds,
                res.seconds);
  if (!quiet) std::printf("level  vertices  triangles  non-normal      %%   RMS %%diag  Hausdorff %%  volume %%   time s\n");
  for (size_t l = 0; l < res.levels.size(); ++l) {
    const Mesh& S = res.levels[l];
    const DistanceReport d = reference.measure(S);
    const double vol = vol_in != 0 ? 100.0 * mesh_volume(S) / vol_in : 0;
    const size_t nn = l ? res.stats[l - 1].non_normal : 0;
    const double secs = l ? res.stats[l - 1].seconds : 0;
    if (!quiet)
      std::printf("%5zu %9zu %10zu %11zu %6.2f %11.5f %12.5f %9.3f %8.2f\n", l, S.positions.size(), S.triangles.size(),
                  nn, 100.0 * nn / S.positions.size(), 100 * d.rms, 100 * d.hausdorff, vol, secs);
    JsonObject o;
    o.integer("level", l).integer("vertices", S.positions.size()).integer("triangles", S.triangles.size());
    o.integer("non_normal", nn).num("rms", d.rms).num("hausdorff", d.hausdorff).num("psnr", d.psnr);
    o.num("volume_percent", vol).num("seconds", secs);
    if (l)
      o.integer("no_chart", res.stats[l - 1].no_chart)
          .integer("quadrature_skipped", res.stats[l - 1].quadrature_skipped)
          .integer("curve_edges", res.stats[l - 1].curve_edges)
          .integer("on_curve", res.stats[l - 1].on_curve)
          .integer("untangled", res.stats[l - 1].untangled)
          .integer("on_line", res.stats[l - 1].on_line)
          .integer("left_line", res.stats[l - 1].left_line);
    rows.push_back(o.str());
  }
  if (!stats_path.empty()) {
    JsonObject top;
    top.str("input", input).str("method", method_name(ropt.method)).num("aperture", ropt.aperture).num("foot_reach", ropt.foot_reach);
    top.integer("input_vertices", R.positions.size()).integer("base_vertices", res.levels[0].positions.size());
    top.num("param_seconds", in.param_seconds).num("remesh_seconds", res.seconds).add("levels", json_array(rows));
    FILE* f = std::fopen(stats_path.c_str(), "w");
    if (!f) fail(stats_path + ": cannot open for writing");
    std::fprintf(f, "%s\n", top.str().c_str());
    std::fclose(f);
  }
  auto write_level = [&](const std::string& path, size_t l) {
    if (colors) {
      std::vector<std::array<uint8_t, 3>> rgb;
      for (uint8_t k : res.vertex_kind[l])
        rgb.push_back(k == 0 ? std::array<uint8_t, 3>{40, 80, 230}
                             : (k == 1 ? std::array<uint8_t, 3>{200, 200, 200} : std::array<uint8_t, 3>{230, 30, 30}));
      if (!write_colored_ply(path, res.levels[l], rgb, err)) fail(err);
    } else if (!write_mesh(path, res.levels[l], err)) {
      fail(err);
    }
  };
  if (!output.empty()) {
    write_level(output, res.levels.size() - 1);
    if (all_levels)
      for (size_t l = 0; l < res.levels.size(); ++l) write_level(level_path(output, static_cast<int>(l)), l);
  }
  return 0;
}
