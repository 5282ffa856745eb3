// nmdist: Metro-style distance between a reference mesh A and a mesh B.
// Prints per-direction and symmetric max / mean / RMS (as % of A's bounding-box diagonal)
// and PSNR; --json prints one JSON object instead (fractions, not %).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "codec/geometry/distance.h"
#include "common/cli.h"
#include "common/json.h"
#include "common/mesh_io.h"

using namespace nmsh;

namespace {

const char* kUsage =
    "usage: nmdist A B [options]\n"
    "Metro-style distance between reference mesh A and mesh B (PLY, OBJ, OFF, STL).\n"
    "Both surfaces are sampled by area; every vertex is also tested for the maximum.\n"
    "Distances are fractions of A's bounding-box diagonal (the table shows them in %);\n"
    "symmetric = the larger direction; PSNR = 20 log10(diagonal / symmetric RMS).\n"
    "\n"
    "options:\n"
    "  --samples N    area samples per surface (default 1000000)\n"
    "  --seed S       sampling seed (default 1); same inputs and seed give identical numbers\n"
    "  --threads T    worker threads (default 0 = every core); does not change the numbers\n"
    "  --json         print one JSON object on stdout: rms, mean, hausdorff (symmetric,\n"
    "                 fractions of the diagonal), psnr (null when the meshes coincide, i.e.\n"
    "                 infinite), diagonal, samples (requested), seconds, and a_to_b / b_to_a\n"
    "                 objects with max, mean, rms, their *_abs values in mesh units,\n"
    "                 samples, vertices and seconds\n"
    "  --no-validate  accepted for old scripts; nmdist never validates or repairs: it\n"
    "                 measures any triangle soup (degenerate, duplicate or non-manifold\n"
    "                 faces, any number of components) and refuses only unreadable files,\n"
    "                 meshes without triangles and non-finite coordinates\n"    "  -v             also print mesh statistics to stderr\n"
    "  -q, --quiet    print nothing to stderr except errors\n"
    "  -h, --help     show this help and exit\n"
    "exit status: 0 on success, 1 on any error (one line on stderr)\n";

using cli::fail;

std::string json_directed(const DirectedDistance& d) {
  return "{\"max\": " + json_number(d.max) + ", \"mean\": " + json_number(d.mean) + ", \"rms\": " + json_number(d.rms) +
         ", \"max_abs\": " + json_number(d.max_abs) + ", \"mean_abs\": " + json_number(d.mean_abs) +
         ", \"rms_abs\": " + json_number(d.rms_abs) + ", \"samples\": " + std::to_string(d.samples) +
         ", \"vertices\": " + std::to_string(d.vertices) + ", \"seconds\": " + json_number(d.seconds) + "}";
}

void print_row(const char* name, double max, double mean, double rms, const std::string& samples,
               const std::string& vertices, double seconds) {
  std::printf("%-10s %13.6g %13.6g %13.6g %10s %9s %8.3f\n", name, 100 * max, 100 * mean, 100 * rms,
              samples.c_str(), vertices.c_str(), seconds);
}

// Any triangle soup that reads (read_mesh refuses unreadable files, indices out of
// range and non-finite coordinates) and has a triangle; the distance library measures
// degenerate, duplicate and non-manifold faces as they are.
void load(const std::string& path, int verbosity, Mesh& mesh) {
  std::string error;
  if (!read_mesh(path, mesh, error)) fail(error);
  if (!measurable(mesh, &error)) fail(path + ": " + error);
  if (verbosity > 1)
    std::fprintf(stderr, "nmdist: %s: %zu vertices, %zu triangles\n", path.c_str(), mesh.num_vertices(),
                 mesh.num_triangles());
}

}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmdist";
  std::vector<std::string> inputs;
  DistanceOptions opt;
  bool json = false;
  int verbosity = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--samples") {
      opt.samples = size_t(cli::integer(arg, value(), 1, 1000000000));
    } else if (arg == "--seed") {
      opt.seed = uint64_t(cli::integer(arg, value(), 0, INT64_MAX));
    } else if (arg == "--threads") {
      opt.threads = cli::threads(arg, value());
    } else if (arg == "--json") {
      json = true;
    } else if (arg == "--no-validate") {
      // the default now
    } else if (arg == "-v" || arg == "--verbose") {
      verbosity = 2;
    } else if (arg == "-q" || arg == "--quiet") {
      verbosity = 0;
    } else if (arg.size() > 1 && arg[0] == '-') {
      fail("unknown option '" + arg + "' (try --help)");
    } else {
      inputs.push_back(arg);
    }
  }
  if (inputs.size() != 2) fail("expected two meshes A and B, got " + std::to_string(inputs.size()) + " (try --help)");

  Mesh a, b;
  load(inputs[0], verbosity, a);
  load(inputs[1], verbosity, b);
  const DistanceReport r = mesh_distance(a, b, opt);
  if (!(r.diag > 0)) fail(inputs[0] + ": bounding box has zero diagonal");

  if (json) {
    std::printf(
        "{\"a\": %s, \"b\": %s, \"rms\": %s, \"mean\": %s, \"hausdorff\": %s, \"psnr\": %s, "
        "\"rms_abs\": %s, \"mean_abs\": %s, \"hausdorff_abs\": %s, \"diagonal\": %s, \"samples\": %zu, "
        "\"seed\": %llu, \"seconds\": %s, \"a_to_b\": %s, \"b_to_a\": %s}\n",
        json_string(inputs[0]).c_str(), json_string(inputs[1]).c_str(), json_number(r.rms).c_str(),
        json_number(r.mean).c_str(), json_number(r.hausdorff).c_str(), json_number(r.psnr).c_str(),
        json_number(r.rms_abs).c_str(), json_number(r.mean_abs).c_str(), json_number(r.hausdorff_abs).c_str(),
        json_number(r.diag).c_str(), opt.samples, static_cast<unsigned long long>(opt.seed),
        json_number(r.seconds).c_str(), json_directed(r.a_to_b).c_str(), json_directed(r.b_to_a).c_str());
    return 0;
  }
  std::printf("A: %s (%zu vertices, %zu triangles)\nB: %s (%zu vertices, %zu triangles)\n", inputs[0].c_str(),
              a.num_vertices(), a.num_triangles(), inputs[1].c_str(), b.num_vertices(), b.num_triangles());
  std::printf("distances in %% of A's bounding-box diagonal %.9g\n", r.diag);
  std::printf("%-10s %13s %13s %13s %10s %9s %8s\n", "", "max", "mean", "rms", "samples", "vertices", "seconds");
  print_row("A -> B", r.a_to_b.max, r.a_to_b.mean, r.a_to_b.rms, std::to_string(r.a_to_b.samples),
            std::to_string(r.a_to_b.vertices), r.a_to_b.seconds);
  print_row("B -> A", r.b_to_a.max, r.b_to_a.mean, r.b_to_a.rms, std::to_string(r.b_to_a.samples),
            std::to_string(r.b_to_a.vertices), r.b_to_a.seconds);
  print_row("symmetric", r.hausdorff, r.mean, r.rms, "", "", r.seconds);
  if (std::isinf(r.psnr) && r.psnr > 0)
    std::printf("PSNR inf dB (the surfaces coincide)\n");
  else
    std::printf("PSNR %.3f dB\n", r.psnr);
  return 0;
}
