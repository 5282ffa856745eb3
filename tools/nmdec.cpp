// nmdec: .nmsh -> mesh. Decodes one level (default: the finest), or streams the file
// in fixed-size pieces and writes every level as it completes; --info prints the
// stream's structure as JSON. Links only the decoder library.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <vector>

#include "common/cli.h"
#include "common/json.h"
#include "common/mesh_io.h"
#include "format/chunk_frame.h"
#include "format/nmsh_decoder.h"

using namespace nmsh;

namespace {

void usage() {
  std::printf(
      "usage: nmdec IN.nmsh -o OUT.ply|obj|off [options]\n"
      "Decode a progressive normal-mesh stream.\n\n"
      "  -o FILE           output mesh (PLY, OBJ or OFF by extension); required unless --info\n"
      "  -f, --force       overwrite existing outputs\n"
      "  --level K         decode level K (0 = base mesh; default: the finest)\n"
      "  --info            print the stream's structure as JSON on stdout (version, levels,\n"
      "                    per-level vertex/edge/triangle counts and chunk bytes)\n"
      "  --incremental N   feed the decoder N bytes at a time (default: off) and write each\n"
      "                    level as it completes: OUT.L0.ply, OUT.L1.ply, ...\n"
      "  --double          write PLY coordinates as float64 (default: float32, or\n"
      "                    float64 where float32 would move a coordinate by more than\n"
      "                    1e-6 of the bounding-box diagonal: a model far from the origin)\n"
      "  --max-vertices N  refuse streams with more than N vertices at a decoded level\n"
      "                    (default: %llu)\n"
      "  --max-triangles N refuse streams with more than N triangles at a decoded level\n"
      "                    (default: %llu)\n"
      "  --max-memory B    refuse streams whose decoding needs more than B bytes (suffix K,\n"
      "                    M, G allowed; default: %lluG)\n"
      "  --threads N       decoding threads (default 0 = every core; the decoder uses at\n"
      "                    most 2, on levels of at least 16384 edges); same output for any N\n"
      "  -v, --verbose     per-level figures on stderr\n"
      "  --quiet           print nothing but errors\n"
      "  -h, --help        this help\n"
      "IN may be '-' for stdin.\n",
      (unsigned long long)NmshLimits{}.max_vertices, (unsigned long long)NmshLimits{}.max_triangles,
      (unsigned long long)(NmshLimits{}.max_memory >> 30));
}

using cli::fail;

// A limit's detail ("... beyond the limit max_vertices = 1000") and the option that raises it.
std::string with_limit_hint(const NmshStreamDecoder& dec) {
  const std::string& d = dec.error_detail();
  if (dec.error() != NmshError::LimitExceeded) return d;
  for (const char* name : {"max_vertices", "max_triangles", "max_memory"})
    if (d.find(name) != std::string::npos) {
      std::string opt = std::string("--") + name;
      for (char& c : opt)
        if (c == '_') c = '-';
      return d + " (raise it with " + opt + ")";
    }
  return d;
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// OUT.ply -> OUT.L3.ply
std::string level_path(const std::string& out, int level) {
  const size_t slash = out.find_last_of('/');
  const size_t dot = out.find_last_of('.');
  const std::string tag = ".L" + std::to_string(level);
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return out + tag;
  return out.substr(0, dot) + tag + out.substr(dot);
}

const char* even_name(EvenUpdate e) {
  return e == EvenUpdate::None ? "none" : e == EvenUpdate::Scalar ? "scalar" : "vector";
}

std::string info_json(const std::string& name, const NmshInfo& info, uint64_t file_bytes) {
  std::vector<std::string> levels;
  for (int l = 0; l <= info.level_count; ++l) {
    const NmshLevelInfo& li = info.levels[l];
    JsonObject o;
    o.integer("level", l).integer("vertices", (long long)li.vertices).integer("edges", (long long)li.edges);
    o.integer("triangles", (long long)li.triangles).integer("bytes", (long long)li.chunk_bytes);
    if (l > 0) {
      o.num("step", li.params.step).num("tangent_step", li.params.tangent_step);
      o.str("even", even_name(li.params.even));
      o.str("odd", li.params.odd == OddCoding::Flagged ? "flagged" : "all_vector");
    }
    levels.push_back(o.str());
  }
  JsonObject src;
  src.integer("vertices", info.source_vertices).integer("triangles", info.source_triangles);
  if (info.version < wire::kCompactFramingVersion) {  // version 6 does not carry the source bounding box
    src.add("bbox_min", json_array({json_number(info.source_bbox_min[0]), json_number(info.source_bbox_min[1]),
                                    json_number(info.source_bbox_min[2])}));
    src.add("bbox_max", json_array({json_number(info.source_bbox_max[0]), json_number(info.source_bbox_max[1]),
                                    json_number(info.source_bbox_max[2])}));
  }
  JsonObject top;
  top.str("file", name).integer("version", info.version).integer("levels", info.level_count);
  top.integer("bytes", (long long)file_bytes).integer("header_bytes", (long long)info.header_bytes);
  top.add("source", src.str()).add("per_level", json_array(levels));
  return top.str();
}

}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmdec";
  std::string input, output;
  NmshLimits limits;
  int level = -1;
  long long incremental = 0;
  bool info = false, force = false, quiet = false, verbose = false, use_double = false, have_input = false;
  int threads = 0;  // 0: every core (the decoder uses at most 2)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else if (a == "-o") {
      output = value();
    } else if (a == "-f" || a == "--force") {
      force = true;
    } else if (a == "--level") {
      level = cli::int_option(a, value(), 0, 30);
    } else if (a == "--info") {
      info = true;
    } else if (a == "--incremental") {
      incremental = cli::integer(a, value(), 1, 1ll << 30);
    } else if (a == "--max-vertices") {
      limits.max_vertices = uint64_t(cli::integer(a, value(), 3, 1ll << 31));
    } else if (a == "--max-triangles") {
      limits.max_triangles = uint64_t(cli::integer(a, value(), 1, 1ll << 31));
    } else if (a == "--max-memory") {
      limits.max_memory = cli::byte_size(a, value(), 1);
    } else if (a == "--double") {
      use_double = true;
    } else if (a == "--threads") {
      threads = cli::threads(a, value());
    } else if (a == "-v" || a == "--verbose") {
      verbose = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a.size() > 1 && a[0] == '-') {
      fail("unknown option '" + a + "' (see --help)");
    } else {
      if (have_input) fail("more than one input ('" + input + "', '" + a + "')");
      input = a;
      have_input = true;
    }
  }
  if (!have_input) fail("no input file (usage: nmdec IN.nmsh -o OUT.ply, see --help)");
  if (output.empty() && !info) fail("no output: give -o OUT.ply|obj|off or --info");
  if (!output.empty()) {
    const MeshFormat fmt = mesh_format_from_path(output);
    if (fmt != MeshFormat::Ply && fmt != MeshFormat::Obj && fmt != MeshFormat::Off)
      fail(output + ": output must end in .ply, .obj or .off");
    if (!force) {
      if (incremental == 0 && exists(output)) fail(output + ": already exists (use -f to overwrite)");
      if (incremental > 0 && exists(level_path(output, 0)))
        fail(level_path(output, 0) + ": already exists (use -f to overwrite)");
    }
  }
  if (quiet) verbose = false;

  FILE* in = input == "-" ? stdin : std::fopen(input.c_str(), "rb");
  if (!in) fail(input + ": cannot open");
  NmshStreamDecoder dec(limits);
  if (level >= 0) dec.set_stop_after_level(level);
  dec.set_threads(threads == 0 ? int(std::thread::hardware_concurrency()) : threads);
  const size_t piece = incremental > 0 ? size_t(incremental) : size_t(1) << 20;
  std::vector<uint8_t> buf(piece);
  std::vector<uint8_t> whole;  // non-incremental: decode from one buffer, zero-copy
  uint64_t total = 0;
  bool finished = false;
  double decode_seconds = 0;
  using clock = std::chrono::steady_clock;

  auto on_level = [&](int k, double seconds) {
    if (verbose)
      std::fprintf(stderr, "nmdec: level %d: %zu vertices, %zu triangles, %llu bytes, %.2f ms\n", k,
                   dec.vertex_count(), dec.triangle_count(),
                   (unsigned long long)dec.info().levels[k].chunk_bytes, seconds * 1e3);
    if (incremental > 0 && !output.empty()) {
      Mesh m;
      dec.copy_mesh(&m);
      std::string err;
      if (!write_mesh(level_path(output, k), m, err, use_double)) fail(err);
    }
  };
  auto feed = [&](const uint8_t* data, size_t n) {
    auto t0 = clock::now();
    for (NmshResult r = dec.append(data, n);; r = dec.append(nullptr, 0)) {
      if (r.status == NmshStatus::HeaderReady) {
        if (level > dec.info().level_count)
          fail(input + ": --level " + std::to_string(level) + " but the stream has levels 0.." +
               std::to_string(dec.info().level_count));
        continue;
      }
      if (r.status == NmshStatus::LevelReady) {
        const double s = std::chrono::duration<double>(clock::now() - t0).count();
        decode_seconds += s;
        on_level(r.level, s);
        t0 = clock::now();
        continue;
      }
      decode_seconds += std::chrono::duration<double>(clock::now() - t0).count();
      if (r.status == NmshStatus::Error) fail(input + ": " + with_limit_hint(dec));
      if (r.status == NmshStatus::Finished) finished = true;
      return;
    }
  };
  if (incremental > 0) {
    size_t n;
    while (!finished && (n = std::fread(buf.data(), 1, piece, in)) > 0) {
      total += n;
      feed(buf.data(), n);
    }
  } else {
    size_t n;
    while ((n = std::fread(buf.data(), 1, piece, in)) > 0) whole.insert(whole.end(), buf.data(), buf.data() + n);
    total = whole.size();
    feed(whole.data(), whole.size());
  }
  const bool read_error = std::ferror(in);
  if (in != stdin) std::fclose(in);
  if (read_error) fail(input + ": read error");
  if (!finished) {
    const NmshResult r = dec.finish();
    if (r.status == NmshStatus::Error) fail(input + ": " + with_limit_hint(dec));
  }

  if (incremental == 0 && !output.empty()) {
    Mesh m;
    if (!dec.take_mesh(&m)) dec.copy_mesh(&m);
    std::string err;
    if (!write_mesh(output, m, err, use_double)) fail(err);
  }
  if (info) std::printf("%s\n", info_json(input, dec.info(), total).c_str());
  if (verbose)
    std::fprintf(stderr, "nmdec: %s: level %d of %d, %llu bytes, decoded in %.2f ms\n", input.c_str(), dec.level(),
                 dec.info().level_count, (unsigned long long)total, decode_seconds * 1e3);
  return 0;
}
