// nmenc: mesh -> .nmsh. Parameterize, remesh into a normal-mesh pyramid, quantize in
// closed loop, entropy-code.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "codec/encode/encoder.h"
#include "format/coefficient_coding.h"
#include "common/cli.h"
#include "common/json.h"
#include "tools/remesh_flags.h"

using namespace nmsh;
using cli::fail;
using cli::number;

namespace {

constexpr double kDefaultQuality = 60;

void usage() {
  std::printf(
      "usage: nmenc INPUT -o OUT.nmsh [options]\n"
      "Encode a triangle mesh (PLY/OBJ/OFF/STL) as a progressive normal-mesh stream.\n\n"
      "  -o FILE             output file, '-' for stdout (required)\n"
      "  -f, --force         overwrite an existing output\n"
      "  -q Q                quality 0..100 (default %.0f; nominal PSNR 40 + 0.6*Q dB)\n"
      "  --target-psnr DB    search the smallest file reaching this PSNR (overrides -q)\n"
      "  --target-size BYTES search the best quality within this size (overrides -q)\n"
      "  --method M          inm | vnm | vvm (default vnm)\n"
      "  --levels N          refinement levels (default 0 = automatic)\n"
      "  --aperture A        pierce aperture, fraction of the edge (default 0.2)\n"
      "  --foot-reach F      also accept hits in the aperture around the predicted point's\n"
      "                      foot on the input, up to F apertures from the midpoint\n"
      "                      (default 1.5; 0 = the paper's rule only)\n"
      "  --vnm-levels N      vnm: variational on the finest N levels, interpolating below\n"
      "                      (default 1; 0 = every level, as in the paper)\n"
      "  --base-size N       target base-mesh vertices (default 0 = automatic)\n"
      "  --predictor P       odd offsets from: auto (butterfly or midpoint per level,\n"
      "                      whichever is cheaper), butterfly, midpoint (default auto)\n"
      "  --format-version V  2, or 1 for old decoders (midpoint predictor only; default 2)\n"
      "  --step S            expert: quantization step in model units (overrides -q)\n"
      "  --stats FILE.json   per-level figures: vertices, faces, non-normal, bytes, RMS,\n"
      "                      Hausdorff vs the input, time (measuring errors takes time)\n"
      "  -v, --verbose       progress and per-level figures on stderr\n"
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
  bool force = false, quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") { usage(); return 0; }
    else if (a == "-o") output = value();
    else if (a == "-f" || a == "--force") force = true;
    else if (a == "-q") opt.quality = number(a, value());
    else if (a == "--target-psnr") opt.target_psnr = number(a, value());
    else if (a == "--target-size") opt.target_size = static_cast<uint64_t>(number(a, value()));
    else if (cli::remesh_flag(a, value, &opt.remesh, &opt.vnm_levels, &popt)) continue;
    else if (a == "--predictor") {
      const std::string p = value();
      if (p == "auto") { opt.remesh.predictor = OddPredictor::Butterfly; opt.remesh.adaptive_predictor = true; }
      else if (p == "butterfly") { opt.remesh.predictor = OddPredictor::Butterfly; opt.remesh.adaptive_predictor = false; }
      else if (p == "midpoint") opt.remesh.predictor = OddPredictor::Midpoint;
      else fail("--predictor must be auto, butterfly or midpoint");
    } else if (a == "--format-version") {
      opt.format_version = cli::int_option(a, value(), 1, 2);
      if (opt.format_version != 1 && opt.format_version != 2) fail("--format-version must be 1 or 2");
    }
    else if (a == "--step") { opt.remesh.step = number(a, value()); opt.explicit_steps = true; }
    else if (a == "--stats") stats_path = value();
    else if (a == "-v" || a == "--verbose") { opt.verbose = true; popt.verbose = true; }
    else if (a == "--quiet") quiet = true;
    else if (a.size() > 1 && a[0] == '-') fail("unknown option " + a + " (see --help)");
    else if (input.empty()) input = a;
    else fail("more than one input given");
  }
  if (input.empty()) fail("no input mesh (see --help)");
  if (output.empty()) fail("no output: give -o OUT.nmsh (or -o - for stdout)");
  if (opt.quality < 0 || opt.quality > 100) fail("-q must be in 0..100");
  cli::check_remesh_flags(opt.remesh, opt.vnm_levels);
  if (opt.explicit_steps && !(opt.remesh.step > 0)) fail("--step must be positive");
  if (opt.target_psnr < 0 || (opt.target_psnr > 0 && opt.target_size > 0))
    fail("give at most one of --target-psnr and --target-size");
  struct stat st;
  if (output != "-" && !force && stat(output.c_str(), &st) == 0) fail(output + " exists (use -f to overwrite)");
  const bool progress = opt.verbose || (!quiet && isatty(STDERR_FILENO));
  if (progress) std::fprintf(stderr, "nmenc: parameterizing %s ...\n", input.c_str());

  PreparedInput in;
  std::string err;
  if (!prepare_input(input, popt, &in, &err)) fail(err);
  for (const std::string& r : in.report.repairs)
    if (!quiet) std::fprintf(stderr, "nmenc: repaired: %s\n", r.c_str());
  if (progress) std::fprintf(stderr, "nmenc: remeshing and coding ...\n");
  opt.level_errors = !stats_path.empty();
  EncodeResult res;
  if (!encode_mesh(in, opt, &res, &err)) fail(input + ": " + err);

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
      o.integer("non_normal", s.non_normal).integer("bytes", s.bytes).integer("cumulative_bytes", s.cumulative_bytes);
      o.num("rms", s.rms).num("hausdorff", s.hausdorff).num("psnr", s.psnr).num("seconds", s.seconds);
      o.add("coded_bits", bits.str());  // per stream, range-coder cost
      rows.push_back(o.str());
    }
    JsonObject top;
    top.str("input", input).str("method", method_name(opt.remesh.method)).integer("bytes", res.bytes.size());
    top.integer("input_vertices", in.mesh.positions.size());
    top.num("bits_per_vertex", 8.0 * res.bytes.size() / in.mesh.positions.size()).num("step", res.step);
    top.num("param_seconds", in.param_seconds).num("encode_seconds", res.seconds).add("levels", json_array(rows));
    FILE* f = std::fopen(stats_path.c_str(), "w");
    if (!f) fail(stats_path + ": cannot open for writing");
    std::fprintf(f, "%s\n", top.str().c_str());
    std::fclose(f);
  }
  if (!quiet && output != "-")
    std::fprintf(stderr, "nmenc: %s -> %s: %zu bytes, %.3f bits/vertex, %zu levels, %.2fs\n", input.c_str(),
                 output.c_str(), res.bytes.size(), 8.0 * res.bytes.size() / in.mesh.positions.size(),
                 res.levels.size() - 1, in.param_seconds + res.seconds);
  return 0;
}
