// nmenc: mesh -> .nmsh. Parameterize, remesh into a normal-mesh pyramid, quantize in
// closed loop, entropy-code.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "codec/encode/encoder.h"
#include "format/coefficient_coding.h"
#include "common/cli.h"
#include "common/json.h"
#include "common/parallel.h"
#include "common/progress.h"
#include "tools/remesh_flags.h"

using namespace nmsh;
using cli::fail;
using cli::number;

namespace {

constexpr double kDefaultQuality = 60;

std::string fmt_db(double db) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f dB", db);
  return b;
}

void usage() {
  std::printf(
      "usage: nmenc INPUT -o OUT.nmsh [options]\n"
      "Encode a triangle mesh (PLY/OBJ/OFF/STL) as a progressive normal-mesh stream.\n\n"
      "  -o FILE             output file, '-' for stdout (required)\n"
      "  -f, --force         overwrite an existing output\n"
      "  -q Q                quality 0..100 (default %.0f): a nominal PSNR of 40 + 0.6*Q dB\n"
      "                      (Q 60 = 76 dB), delivered within 1.5 dB, or the mesh's ceiling\n"
      "                      when it cannot reach it (said on stderr); where PSNR jumps with\n"
      "                      the step (small CAD parts), a file above it rather than below\n"
      "  --target-psnr DB    the smallest file reaching DB against the input (overrides -q);\n"
      "                      exit 1, nothing written, if no setting reaches it\n"
      "  --target-size BYTES the highest-PSNR file within BYTES (overrides -q); exit 1,\n"
      "                      nothing written, if no file is that small\n"
      "  --best-effort       a target out of reach writes the closest file with a warning\n"
      "                      (default off)\n"
      "  --no-input-base     keep a simplified base mesh: by default, with automatic levels,\n"
      "                      the input itself is also tried as the base mesh and kept when it\n"
      "                      is the smaller file (small or faceted inputs at high quality)\n"
      "  --no-larger-base    keep the simplifier's base size: by default, with automatic\n"
      "                      levels and base size, a base 2.5 x larger with one level fewer\n"
      "                      is also tried when one encode says it may be smaller, and kept\n"
      "                      when it is (about twice the encode time where it is tried)\n"
      "  --max-vertices N    at most N vertices at the finest level (default 0 = automatic:\n"
      "                      4 x the input's, at least 524288; fewer when the target needs fewer,\n"
      "                      or when a finer pyramid cannot beat the input coded as its own base)\n"
      "  --method M          inm | vnm | vvm (default vnm)\n"
      "  --levels N          refinement levels (default 0 = chosen by the rate controller)\n"
      "  --aperture A        pierce aperture, fraction of the edge (default 0.2)\n"
      "  --foot-reach F      also accept hits in the aperture around the predicted point's\n"
      "                      foot on the input, up to F apertures from the midpoint\n"
      "                      (default 1.5; 0 = the paper's rule only)\n"
      "  --vnm-levels N      vnm: variational on the finest N levels, interpolating below\n"
      "                      (default 1; 0 = every level, as in the paper)\n"
      "  --feature-angle A   creases: input edges with a dihedral angle above A degrees stay on\n"
      "                      base edges and every level keeps them sharp (default 60; 0 = off)\n"
      "  --base-size N       target base-mesh vertices (default 0 = automatic)\n"
      "  --predictor P       odd offsets from: auto (butterfly or midpoint per level,\n"
      "                      whichever is cheaper), butterfly, midpoint (default auto)\n"
      "  --format-version V  7, or 6, 5, 4, 3, 2, 1 for old decoders (before 7: no curve predictor;\n"
      "                      1: midpoint predictor only; default 7)\n"
      "  --step S            expert: one encode at this finest step in model units, no rate\n"
      "                      control (not with -q or a target; levels: --levels or automatic)\n"
      "  --stats FILE.json   per-level figures: vertices, faces, non-normal, bytes, RMS,\n"
      "                      Hausdorff vs the input, time (measuring errors takes time),\n"
      "                      the rate controller's trials, counts of the input repairs\n"
      "  --threads N         worker threads (default 0 = every core); same output for any N\n"
      "  -v, --verbose       progress, the rate controller's trials, per-level figures\n"
      "  --quiet             print nothing but errors\n"
      "  -h, --help          this help\n",
      kDefaultQuality);
}

}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmenc";
  std::string input, output, stats_path;
  EncodeOptions opt;
  opt.quality = kDefaultQuality;
  PrepareOptions popt;
  popt.param.diagnostics = false;  // nmenc reports no distortion figures
  bool force = false, quiet = false, best_effort = false, set_q = false;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (a == "-h" || a == "--help") { usage(); return 0; }
    else if (a == "-o") output = value();
    else if (a == "-f" || a == "--force") force = true;
    else if (a == "-q") { opt.quality = number(a, value()); set_q = true; }
    else if (a == "--target-psnr") opt.target_psnr = number(a, value());
    else if (a == "--target-size") {
      const double b = number(a, value());
      if (!(b >= 1 && b <= 1e15 && b == std::floor(b))) fail("--target-size must be a whole number of bytes >= 1");
      opt.target_size = static_cast<uint64_t>(b);
    } else if (a == "--max-vertices") {
      const double n = number(a, value());
      if (!(n >= 0 && n <= 1e12 && n == std::floor(n))) fail("--max-vertices must be a whole number >= 0");
      opt.max_vertices = static_cast<uint64_t>(n);
    } else if (a == "--best-effort") best_effort = true;
    else if (a == "--no-input-base") opt.try_input_base = false;
    else if (a == "--no-larger-base") opt.larger_base_factor = 0;
    else if (cli::remesh_flag(a, value, &opt.remesh, &opt.vnm_levels, &popt)) continue;
    else if (a == "--predictor") {
      const std::string p = value();
      if (p == "auto") { opt.remesh.predictor = OddPredictor::Butterfly; opt.remesh.adaptive_predictor = true; }
      else if (p == "butterfly") { opt.remesh.predictor = OddPredictor::Butterfly; opt.remesh.adaptive_predictor = false; }
      else if (p == "midpoint") opt.remesh.predictor = OddPredictor::Midpoint;
      else fail("--predictor must be auto, butterfly or midpoint");
    } else if (a == "--format-version") {
      opt.format_version = cli::int_option(a, value(), 1, 7);
    }
    else if (a == "--step") { opt.remesh.step = number(a, value()); opt.explicit_steps = true; }
    else if (a == "--stats") stats_path = value();
    else if (a == "-v" || a == "--verbose") { opt.verbose = true; popt.verbose = true; }
    else if (a == "--quiet") quiet = true;
    else if (a == "--threads") threads = cli::threads(a, value());
    else if (a.size() > 1 && a[0] == '-') fail("unknown option " + a + " (see --help)");
    else if (input.empty()) input = a;
    else fail("more than one input given");
  }
  if (input.empty()) fail("no input mesh (see --help)");
  const ThreadLimit thread_limit(threads);
  if (output.empty()) fail("no output: give -o OUT.nmsh (or -o - for stdout)");
  if (opt.quality < 0 || opt.quality > 100) fail("-q must be in 0..100");
  cli::check_remesh_flags(opt.remesh, opt.vnm_levels);
  if (opt.explicit_steps && !(opt.remesh.step > 0)) fail("--step must be positive");
  if (opt.target_psnr < 0 || opt.target_psnr > 200) fail("--target-psnr must be in (0, 200] dB");
  if (opt.target_psnr > 0 && opt.target_size > 0) fail("give at most one of --target-psnr and --target-size");
  if (opt.explicit_steps && (opt.target_psnr > 0 || opt.target_size > 0 || set_q))
    fail("--step fixes the quantization: it cannot be combined with -q, --target-psnr or --target-size");
  struct stat st;
  if (output != "-" && !force && stat(output.c_str(), &st) == 0) fail(output + " exists (use -f to overwrite)");
  // Progress: stage shares measured on igea (2 cores): reading 3 %, validating 2 %,
  // parameterizing 65 %, remeshing 27 % (every search pass alike), writing 3 %.
  Progress progress("nmenc", !quiet && (opt.verbose || isatty(STDERR_FILENO)));
  const int passes = opt.target_psnr > 0 || opt.target_size > 0 ? 10 : 1;
  const double remesh_end = stats_path.empty() ? 0.97 : 0.85;
  int pass = -1;
  progress.stage("reading " + input, 0);
  popt.on_stage = [&](const char* stage) { progress.stage(stage, std::string(stage) == "validating" ? 0.03 : 0.05); };
  opt.remesh.on_level = [&](int level, int levels) {
    if (level == 1) pass = std::min(pass + 1, passes - 1);
    const double span = (remesh_end - 0.7) / passes;
    progress.stage("remesh level " + std::to_string(level) + "/" + std::to_string(levels) +
                       (passes > 1 ? " (search pass " + std::to_string(pass + 1) + ")" : ""),
                   0.7 + span * (pass + Progress::level_share(level, levels)));
  };

  PreparedInput in;
  std::string err;
  record_for_larger_base(opt, &popt);
  if (!prepare_input(input, popt, &in, &err)) fail(err);
  for (const std::string& r : in.report.repairs)
    if (!quiet) std::fprintf(stderr, "nmenc: repaired: %s\n", r.c_str());
  opt.level_errors = !stats_path.empty();
  EncodeResult res;
  if (!encode_mesh(in, opt, &res, &err)) fail(input + ": " + err);
  const RateReport& rate = res.rate;
  if (!rate.reached) {
    if (!best_effort) fail(input + ": " + rate.message + " (--best-effort writes that file)");
    std::fprintf(stderr, "nmenc: warning: %s; writing that file (--best-effort)\n", rate.message.c_str());
  } else if (rate.at_ceiling && !quiet) {
    std::fprintf(stderr, "nmenc: note: -q %g asks for %.1f dB, above this mesh's ceiling of %.2f dB (%d levels); "
                 "wrote %.2f dB\n", opt.quality, rate.target, rate.ceiling_psnr, rate.ceiling_levels, rate.psnr);
  }

  progress.stage("writing " + output, remesh_end);
  if (output == "-") {
    if (std::fwrite(res.bytes.data(), 1, res.bytes.size(), stdout) != res.bytes.size()) fail("write to stdout failed");
  } else {
    const std::string tmp = output + ".tmp";
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) fail(output + ": cannot open for writing");
    const bool ok = std::fwrite(res.bytes.data(), 1, res.bytes.size(), f) == res.bytes.size();
    if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), output.c_str()) != 0) {
      std::remove(tmp.c_str());
      fail(output + ": write failed");
    }
  }
  if (!stats_path.empty()) {
    std::vector<std::string> rows;
    for (const EncodeLevelStats& s : res.levels) {
      JsonObject o, bits;
      if (size_t(s.level) < res.stream.levels.size())
        for (int k = 0; k < coding::kStreamCount; ++k)
          if (res.stream.levels[s.level].symbols[k] > 0)
            bits.num(coding::stream_name(coding::Stream(k)), res.stream.levels[s.level].coded_bits[k]);
      o.integer("level", s.level).integer("vertices", s.vertices).integer("faces", s.triangles);
      o.integer("non_normal", s.non_normal).integer("curve_predictor", s.curve_predictor ? 1 : 0);
      o.integer("bytes", s.bytes).integer("cumulative_bytes", s.cumulative_bytes);
      o.num("rms", s.rms).num("hausdorff", s.hausdorff).num("psnr", s.psnr).num("seconds", s.seconds);
      o.add("coded_bits", bits.str());  // per stream, range-coder cost
      rows.push_back(o.str());
    }
    JsonObject top;
    top.str("input", input).str("method", method_name(opt.remesh.method)).integer("bytes", res.bytes.size());
    top.integer("input_vertices", in.mesh.positions.size());
    top.num("bits_per_vertex", 8.0 * res.bytes.size() / in.mesh.positions.size()).num("step", res.step);
    top.num("param_seconds", in.param_seconds).num("encode_seconds", res.seconds);
    if (!rate.trials.empty()) {
      std::vector<std::string> trials;
      for (const RateTrial& t : rate.trials) {
        JsonObject o;
        o.integer("levels", t.levels).num("step", t.step).integer("bytes", t.bytes);
        if (t.psnr >= 0) o.num("psnr", t.psnr);
        o.add("probe", t.probe ? "true" : "false");
        trials.push_back(o.str());
      }
      JsonObject rc;
      rc.str("goal", rate_goal_name(rate.goal)).num("target", rate.target);
      if (rate.goal == RateGoal::Quality) rc.num("quality", opt.quality).num("aimed_psnr", rate.aimed_psnr);
      rc.add("reached", rate.reached ? "true" : "false").add("at_ceiling", rate.at_ceiling ? "true" : "false");
      rc.num("psnr", rate.psnr).integer("levels", rate.levels).num("step", rate.step);
      rc.add("input_base", res.input_base ? "true" : "false");
      rc.add("larger_base", res.larger_base ? "true" : "false").integer("base_vertices", res.levels.empty() ? 0 : res.levels.front().vertices);
      rc.num("ceiling_psnr", rate.ceiling_psnr).integer("ceiling_levels", rate.ceiling_levels);
      rc.integer("vertex_cap", rate.vertex_cap).integer("level_cap", rate.level_cap);
      if (rate.rival_vertex_limit) rc.integer("rival_vertex_limit", rate.rival_vertex_limit);
      rc.integer("encoded_vertices", res.encoded_vertices);  // every trial's finest level: the work done
      rc.integer("trial_count", rate.trials.size()).add("trials", json_array(trials));
      top.add("rate_control", rc.str());
    }
    JsonObject repairs;  // per-kind counts of the input repairs (codec/mesh/repair.h), all 0 if none
    for (const auto& [kind, count] : in.report.counts.fields()) repairs.integer(kind, static_cast<long long>(count));
    top.add("repairs", repairs.str());
    top.add("levels", json_array(rows));
    FILE* f = std::fopen(stats_path.c_str(), "w");
    if (!f) fail(stats_path + ": cannot open for writing");
    std::fprintf(f, "%s\n", top.str().c_str());
    std::fclose(f);
  }
  if (!quiet && output != "-")
    std::fprintf(stderr, "nmenc: %s -> %s: %zu bytes, %.3f bits/vertex, %zu levels, %s%zu trials, %.2fs\n",
                 input.c_str(), output.c_str(), res.bytes.size(), 8.0 * res.bytes.size() / in.mesh.positions.size(),
                 res.levels.size() - 1, rate.psnr >= 0 ? (fmt_db(rate.psnr) + ", ").c_str() : "",
                 rate.trials.size(), in.param_seconds + res.seconds);
  return 0;
}
