// nmdemo: the main job of README command 1. Reads and validates a mesh, parameterizes
// it, encodes it, then decodes the stream progressively (as if it arrived over a
// network) and prints, per level, the size so far and the error against the input.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>

#include "codec/baseline/draco_codec.h"
#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "common/mesh_io.h"
#include "format/nmsh_decoder.h"
#include "common/cli.h"
#include "common/parallel.h"

using namespace nmsh;
using cli::fail;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string s = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = s.rfind('.');
  return dot == std::string::npos ? s : s.substr(0, dot);
}

}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmdemo";
  std::string input = "corpus/fandisk.obj", out_dir = "out";
  EncodeOptions opt;
  opt.quality = 60;
  size_t piece = 512;
  int threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (a == "-h" || a == "--help") {
      std::printf(
          "usage: nmdemo [MESH] [options]\n"
          "Encode MESH (default corpus/fandisk.obj), decode it progressively, report sizes and errors.\n\n"
          "  --out DIR     where the .nmsh and decoded levels go (default out)\n"
          "  -q Q          quality 0..100 (default 60)\n"
          "  --method M    inm | vnm | vvm (default vnm)\n"
          "  --piece N     bytes per piece fed to the streaming decoder (default 512)\n"
          "  --threads N   worker threads (default 0 = every core); same output for any N\n"
          "  -h, --help    this help\n");
      return 0;
    } else if (a == "--out") out_dir = value();
    else if (a == "-q") opt.quality = cli::number(a, value(), 0, 100);
    else if (a == "--method") {
      const std::string v = value();
      if (!parse_method(v, &opt.remesh.method)) fail("--method must be one of inm, vnm, vvm, got '" + v + "'");
    } else if (a == "--piece") piece = size_t(cli::integer(a, value(), 1, 1ll << 30));
    else if (a == "--threads") threads = cli::threads(a, value());
    else if (a[0] == '-') fail("unknown option " + a + " (see --help)");
    else input = a;
  }
  const ThreadLimit thread_limit(threads);
  ::mkdir(out_dir.c_str(), 0755);

  std::printf("== nmsh demo: %s\n", input.c_str());
  PreparedInput in;
  std::string err;
  if (!prepare_input(input, PrepareOptions{}, &in, &err)) fail(err);
  const Mesh& R = in.mesh;
  const ValidationReport& rep = in.report;
  std::printf("input        %zu vertices, %zu triangles, %zu component(s), genus %d, %zu boundary loop(s); read+validate %.2f s\n",
              R.positions.size(), R.triangles.size(), rep.components, rep.genus, rep.boundary_loops, in.read_seconds);
  for (const std::string& r : rep.repairs) std::printf("repaired     %s\n", r.c_str());
  const ParamStats& ps = in.param->stats();
  std::printf("parameterize base mesh %zu vertices / %zu triangles, %zu folds, %zu unmapped; %.2f s\n",
              in.param->base().positions.size(), in.param->base().triangles.size(), ps.folds, ps.unmapped_vertices,
              in.param_seconds);

  EncodeResult res;
  if (!encode_mesh(in, opt, &res, &err)) fail(input + ": " + err);
  const std::string nmsh_path = out_dir + "/" + stem(input) + ".nmsh";
  FILE* f = std::fopen(nmsh_path.c_str(), "wb");
  if (!f || std::fwrite(res.bytes.data(), 1, res.bytes.size(), f) != res.bytes.size()) fail(nmsh_path + ": write failed");
  std::fclose(f);
  const double bpv = 8.0 * res.bytes.size() / R.positions.size();
  std::printf("encode       %s, q %.0f: %zu levels, %zu bytes = %.3f bits/vertex; %.2f s -> %s\n",
              method_name(opt.remesh.method), opt.quality, res.levels.size() - 1, res.bytes.size(), bpv, res.seconds,
              nmsh_path.c_str());

  // Progressive decode: feed the file in pieces; measure each level as it completes.
  std::printf("\nprogressive decode, %zu-byte pieces; errors against the input (%% of bbox diagonal):\n", piece);
  std::printf("level  vertices  triangles  non-normal  bytes read  bits/vertex    RMS %%  Hausdorff %%  PSNR dB\n");
  DistanceOptions dopt;
  dopt.samples = 300000;
  const DistanceReference reference(R, dopt);
  NmshStreamDecoder dec;
  double decode_seconds = 0;
  size_t fed = 0;
  bool finished = false;
  while (!finished) {
    const size_t n = std::min(piece, res.bytes.size() - fed);
    const double t0 = now();
    NmshResult r = dec.append(res.bytes.data() + fed, n);
    decode_seconds += now() - t0;
    fed += n;
    for (;;) {
      if (r.status == NmshStatus::Error) fail(nmsh_path + ": " + dec.error_detail());
      if (r.status == NmshStatus::Finished) { finished = true; break; }
      if (r.status == NmshStatus::NeedMoreData) {
        if (fed == res.bytes.size()) fail(nmsh_path + ": stream ended before its End chunk");
        break;
      }
      if (r.status == NmshStatus::LevelReady) {
        Mesh m;
        dec.copy_mesh(&m);
        const DistanceReport d = reference.measure(m);
        const size_t nn = r.level > 0 ? res.levels[r.level].non_normal : 0;
        std::printf("%5d %9zu %10zu %11zu %11zu %12.3f %9.4f %12.4f %8.2f\n", r.level, m.positions.size(),
                    m.triangles.size(), nn, fed, 8.0 * fed / R.positions.size(), 100 * d.rms, 100 * d.hausdorff, d.psnr);
        const std::string lp = out_dir + "/" + stem(input) + ".L" + std::to_string(r.level) + ".ply";
        if (!write_mesh(lp, m, err)) fail(err);
      }
      const double t0b = now();
      r = dec.append(nullptr, 0);
      decode_seconds += now() - t0b;
    }
  }
  std::printf("decode time, all levels: %.1f ms; levels written to %s/%s.L*.ply\n", 1000 * decode_seconds,
              out_dir.c_str(), stem(input).c_str());

  // The baseline, measured the same way: Draco 1.5.5, positions only, -cl 10.
  std::printf("\nDraco (positions only, -cl 10), same distance:\n");
  std::printf("   qp      bytes  bits/vertex    RMS %%  Hausdorff %%  PSNR dB  decode ms\n");
  for (int qp : {7, 8, 10, 12}) {
    std::vector<uint8_t> drc;
    Mesh back;
    double enc_s = 0, dec_s = 0;
    if (!draco_encode(R, DracoSettings{qp, 10}, &drc, &enc_s, &err) ||
        !draco_decode(drc.data(), drc.size(), &back, &dec_s, &err))
      fail("draco: " + err);
    const DistanceReport d = reference.measure(back);
    std::printf("%5d %10zu %12.3f %9.4f %12.4f %8.2f %10.2f\n", qp, drc.size(), 8.0 * drc.size() / R.positions.size(),
                100 * d.rms, 100 * d.hausdorff, d.psnr, 1000 * dec_s);
  }
  return 0;
}
