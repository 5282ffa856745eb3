// nmdist: Metro-style distance between a reference mesh A and a mesh B.
// Prints per-direction and symmetric max / mean / RMS (as % of A's bounding-box diagonal)
// and PSNR; --json prints one JSON object instead (fractions, not %).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "codec/geometry/distance.h"
#include "codec/mesh/validate.h"
#include "common/mesh_io.h"
#include "common/json.h"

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
    "  --no-validate  skip topology checks (manifoldness, orientation): measure any mesh\n"
    "                 that reads; by default both meshes are validated and safely repaired\n"
    "                 (repairs, e.g. merged duplicate vertices, are noted on stderr)\n"
    "  -v             also print mesh statistics to stderr\n"
    "  -q, --quiet    print nothing to stderr except errors\n"
    "  -h, --help     show this help and exit\n"
    "exit status: 0 on success, 1 on any error (one line on stderr)\n";

int fail(const std::string& msg) {
  std::fprintf(stderr, "nmdist: error: %s\n", msg.c_str());
  return 1;
}

bool parse_u64(const char* s, uint64_t& out) {
  if (!s || !*s || *s == '-') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (errno || *end) return false;
  out = v;
  return true;
}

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

bool load(const std::string& path, bool validate, int verbosity, Mesh& mesh, std::string& error) {
  if (!read_mesh(path, mesh, error)) return false;
  if (mesh.triangles.empty()) {
    error = path + ": no triangles";
    return false;
  }
  if (!validate) return true;
  ValidationOptions vopt;
  ValidationReport report;
  if (!validate_mesh(path, mesh, vopt, report, error)) return false;
  if (verbosity > 0 && !report.repairs.empty()) {
    for (const std::string& r : report.repairs) std::fprintf(stderr, "nmdist: %s: repaired: %s\n", path.c_str(), r.c_str());
  }
  if (verbosity > 1)
    std::fprintf(stderr, "nmdist: %s: %zu vertices, %zu triangles, %zu components, genus %d, %zu boundary loops\n",
                 path.c_str(), mesh.num_vertices(), mesh.num_triangles(), report.components, report.genus,
                 report.boundary_loops);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs;
  DistanceOptions opt;
  bool json = false, validate = true;
  int verbosity = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](uint64_t& out, uint64_t lo, uint64_t hi) {
      if (i + 1 >= argc) return false;
      return parse_u64(argv[++i], out) && out >= lo && out <= hi;
    };
    uint64_t v = 0;
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--samples") {
      if (!value(v, 1, 1000000000)) return fail("--samples needs an integer in [1, 1000000000]");
      opt.samples = v;
    } else if (arg == "--seed") {
      if (!value(v, 0, UINT64_MAX)) return fail("--seed needs a non-negative integer");
      opt.seed = v;
    } else if (arg == "--threads") {
      if (!value(v, 0, 1024)) return fail("--threads needs an integer in [0, 1024] (0: every core)");
      opt.threads = static_cast<int>(v);
    } else if (arg == "--json") {
      json = true;
    } else if (arg == "--no-validate") {
      validate = false;
    } else if (arg == "-v" || arg == "--verbose") {
      verbosity = 2;
    } else if (arg == "-q" || arg == "--quiet") {
      verbosity = 0;
    } else if (arg.size() > 1 && arg[0] == '-') {
      return fail("unknown option '" + arg + "' (try --help)");
    } else {
      inputs.push_back(arg);
    }
  }
  if (inputs.size() != 2) return fail("expected two meshes A and B, got " + std::to_string(inputs.size()) + " (try --help)");

  Mesh a, b;
  std::string error;
  if (!load(inputs[0], validate, verbosity, a, error)) return fail(error);
  if (!load(inputs[1], validate, verbosity, b, error)) return fail(error);
  const DistanceReport r = mesh_distance(a, b, opt);
  if (!(r.diag > 0)) return fail(inputs[0] + ": bounding box has zero diagonal");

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
