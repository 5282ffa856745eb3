// nmbench: rate-distortion and speed of nmsh against Draco on a set of meshes.
//
// Per mesh: nmsh as a user gets it (nmenc's rate controller at a sweep of --target-psnr:
// the headline curve), nmsh at a levels x quality grid under the fixed quality mapping (the
// "oracle": its lower envelope picks the best setting per PSNR after the fact, which no user
// gets; parameterized once per mesh for both) and Draco (positions only) at several
// quantization bits and compression levels. Every decoded
// mesh is measured against the original input with the project distance (one prepared
// DistanceReference per mesh, so both codecs get identical sampling). Writes one CSV/JSON row
// per (mesh, codec, setting), a per-mesh summary (BD-rate, size ratios at equal PSNR, speed
// at equal PSNR), one SVG plot per mesh and a markdown report; prints the summary table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include "codec/baseline/bd_rate.h"
#include "codec/baseline/draco_codec.h"
#include "codec/baseline/svg_plot.h"
#include "codec/encode/encoder.h"
#include "common/parallel.h"
#include "codec/geometry/distance.h"
#include "common/cli.h"
#include "common/json.h"
#include "common/mesh_io.h"
#include "format/nmsh_decoder.h"

using namespace nmsh;
using cli::fail;
using cli::number;
namespace fs = std::filesystem;

namespace {

// nmsh's PSNR currently saturates near the remesh error (about 58-64 dB on the corpus) by
// q50, so the grid is denser at low qualities; Draco gets qp 6 and 7 beyond the required
// 8..16 so that both curves share a PSNR range at all.
const char* kDefaultQualities = "0,10,20,30,40,50,60,75,90";
const char* kDefaultTargets = "55,60,65,70,75,80,85";
const char* kDefaultQSweep = "20,40,60,80";
const char* kDefaultLevels = "auto-1,auto";
const char* kDefaultDracoBits = "6,7,8,9,10,11,12,14,16";
const char* kDefaultDracoLevels = "10,7";
constexpr int kDefaultRuns = 3;
constexpr size_t kDefaultSamples = 300000;
const double kEqualPsnr[] = {60, 70, 80};
constexpr double kSpeedPsnr = 70;  // speed is compared at the settings nearest this PSNR

// Khodakovsky & Guskov 2002, normal-mesh coder, dinosaur (14k vertices): (bits/vertex, dB).
const std::pair<double, double> kKhodakovskyGuskov[] = {{0.31, 45}, {0.70, 54}, {1.74, 62}, {10.3, 75}};

void usage() {
  std::printf(
      "usage: nmbench [DIR | MESH ...] [options]\n"
      "Rate-distortion and speed of nmsh against Draco (positions only). Every decoded mesh\n"
      "is measured against the original input with the project's Metro-style distance.\n"
      "Inputs: mesh files, or folders (every .ply/.obj/.off/.stl in them). Default:\n"
      "../shared/corpus when present (from the current directory, else from the binary's\n"
      "repository), else corpus/.\n\n"
      "  --out DIR          output folder (default nmbench-out): results.csv/.json,\n"
      "                     summary.csv/.json, summary.md, MESH.svg\n"
      "  --targets LIST     nmenc --target-psnr sweep, dB: the headline curve (default %s)\n"
      "  --q-sweep LIST     nmenc -q values checked against their nominal PSNR (default %s;\n"
      "                     none = skip)\n"
      "  --rates LIST       oracle grid: qualities 0..100 under the fixed mapping (default %s)\n"
      "  --levels LIST      oracle grid: refinement levels, numbers or auto, auto-K, auto+K\n"
      "                     (default %s; auto = finest level about the input's triangles;\n"
      "                     none = no oracle grid)\n"
      "  --method M         nmsh remesher inm | vnm | vvm (default vnm)\n"
      "  --draco-qp LIST    Draco position quantization bits (default %s)\n"
      "  --draco-cl LIST    Draco compression levels (default %s; the first is the BD-rate reference)\n"
      "  --runs N           timing runs per setting, median reported (default %d)\n"
      "  --samples N        distance area samples per surface (default %zu)\n"
      "  --quick            smoke run: targets 60,70, qualities 30,80, levels auto, Draco qp\n"
      "                     8,11,14 at cl 10, 1 run, 50000 samples (explicit options still win)\n"
      "  --no-svg           do not write plots\n"
      "  --oracle-from FILE take the oracle grid's rows of the meshes in an earlier results.csv\n"
      "                     from it instead of encoding them (default: encode the grid)\n"
      "  --from-csv FILE    no measuring: rebuild summaries, tables and plots from an earlier\n"
      "                     results.csv (parameterization times are not in it)\n"
      "  --threads N        worker threads (default 0 = every core); same output for any N\n"
      "  -v, --verbose      more progress (per-setting timings)\n"
      "  --quiet            no progress on stderr (progress is on by default: runs are long)\n"
      "  -h, --help         this help\n",
      kDefaultTargets, kDefaultQSweep, kDefaultQualities, kDefaultLevels, kDefaultDracoBits, kDefaultDracoLevels, kDefaultRuns, kDefaultSamples);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  size_t a = 0;
  while (a <= s.size()) {
    const size_t b = std::min(s.find(',', a), s.size());
    if (b > a) out.push_back(s.substr(a, b - a));
    a = b + 1;
  }
  return out;
}

std::vector<double> number_list(const std::string& opt, const std::string& v) {
  std::vector<double> out;
  for (const std::string& t : split(v)) out.push_back(number(opt, t));
  if (out.empty()) fail(opt + " needs a comma-separated list, got '" + v + "'");
  return out;
}

// A --levels entry: absolute, or relative to the automatic level count.
struct LevelSpec {
  bool relative = false;
  int value = 0;
  std::string text;
};

std::vector<LevelSpec> level_list(const std::string& v) {
  std::vector<LevelSpec> out;
  if (v == "none") return out;
  for (const std::string& t : split(v)) {
    LevelSpec s;
    s.text = t;
    if (t.rfind("auto", 0) == 0) {
      s.relative = true;
      const std::string rest = t.substr(4);
      if (!rest.empty()) {
        if (rest[0] != '+' && rest[0] != '-') fail("--levels: bad entry '" + t + "' (use auto, auto-1, auto+1 or N)");
        s.value = cli::int_option("--levels", rest, -10, 10);
      }
    } else {
      s.value = cli::int_option("--levels", t, 1, 10);
      if (s.value < 1 || s.value > 10) fail("--levels: level counts must be 1..10, got '" + t + "'");
    }
    out.push_back(s);
  }
  if (out.empty()) fail("--levels needs a list (or none)");
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool is_mesh_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e == ".ply" || e == ".obj" || e == ".off" || e == ".stl";
}

std::string default_input_dir(const char* argv0) {
  std::vector<fs::path> candidates = {"../shared/corpus"};
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(argv0, ec);
  // The binary sits in <repo>/<build dir>/: look beside the repository too.
  if (!exe.empty()) candidates.push_back(exe.parent_path().parent_path().parent_path() / "shared/corpus");
  candidates.push_back("corpus");
  if (!exe.empty()) candidates.push_back(exe.parent_path().parent_path() / "corpus");
  for (const fs::path& c : candidates)
    if (fs::is_directory(c, ec)) return c.lexically_normal().string();
  return "";
}

std::vector<std::string> collect_inputs(const std::vector<std::string>& args) {
  std::vector<std::string> files;
  for (const std::string& a : args) {
    std::error_code ec;
    if (fs::is_directory(a, ec)) {
      std::vector<std::string> in_dir;
      for (const auto& e : fs::directory_iterator(a, ec))
        if (e.is_regular_file() && is_mesh_file(e.path())) in_dir.push_back(e.path().string());
      if (ec) fail(a + ": cannot list folder: " + ec.message());
      std::sort(in_dir.begin(), in_dir.end());
      if (in_dir.empty()) fail(a + ": no .ply/.obj/.off/.stl files in folder");
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else if (fs::exists(a, ec)) {
      files.push_back(a);
    } else {
      fail(a + ": no such file or folder");
    }
  }
  return files;
}

// One measured (mesh, codec, setting).
struct Row {
  std::string mesh, codec, setting;
  size_t input_vertices = 0, input_triangles = 0;
  int levels = -1, qp = -1, cl = -1;
  double quality = NAN;
  uint64_t bytes = 0;
  double bpv = NAN, rms_pct = NAN, hausdorff_pct = NAN, psnr = NAN;
  double encode_s = NAN, decode_s = NAN, decode_tris_per_s = NAN;
  size_t out_vertices = 0, out_triangles = 0;
  std::string error;
  bool ok() const { return error.empty(); }
};

// Per mesh.
struct MeshSummary {
  std::string mesh, path, error;
  size_t vertices = 0, triangles = 0;
  double read_s = NAN, param_s = NAN;
  size_t base_vertices = 0;
  int auto_levels = -1;
  // Headline: nmenc's own choices (codec nmsh-auto) vs Draco.
  BdRate bd, bd_pw, bd_cl2;           // nmsh vs Draco at the reference cl (cubic, piecewise), vs the second cl
  BdRate bd_qp8;                      // vs the reference cl at qp >= 8 only (the settings)
  double kg_bpv[4] = {NAN, NAN, NAN, NAN};  // nmsh bits/vertex at the K&G anchor PSNRs
  double ratio[3] = {NAN, NAN, NAN};  // nmsh / Draco(ref cl) bytes at kEqualPsnr
  // nmsh's Hausdorff distance over Draco's at the same PSNR, for nmenc's file nearest each
  // kEqualPsnr (within kHausdorffWindowDb; Draco's interpolated on its qp curve).
  double hausdorff_ratio[3] = {NAN, NAN, NAN};
  double hausdorff_psnr[3] = {NAN, NAN, NAN};
  double nmsh_psnr_lo = NAN, nmsh_psnr_hi = NAN, draco_psnr_lo = NAN, draco_psnr_hi = NAN;
  int targets = 0, targets_reached = 0;  // --target-psnr sweep
  // The oracle: lower envelope of the level x quality grid (codec nmsh).
  BdRate bd_oracle;
  double ratio_oracle[3] = {NAN, NAN, NAN};
  double oracle_psnr_lo = NAN, oracle_psnr_hi = NAN;
  const Row* nmsh_speed = nullptr;    // settings nearest kSpeedPsnr
  const Row* draco_speed = nullptr;
  double seconds = 0;
};

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return o + "\"";
}

std::string num(double x, int prec = 9) {
  if (!std::isfinite(x)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", prec, x);
  return b;
}

std::string fixed(double x, int prec) {
  if (!std::isfinite(x)) return "n/a";
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  return b;
}

std::string int_or_empty(long long v) { return v < 0 ? "" : std::to_string(v); }

const char* kRowColumns =
    "mesh,codec,setting,input_vertices,input_triangles,levels,quality,draco_qp,draco_cl,bytes,bits_per_vertex,"
    "rms_pct_diag,hausdorff_pct_diag,psnr_db,encode_s,decode_s,decode_tris_per_s,out_vertices,out_triangles,error";

std::string row_csv(const Row& r) {
  std::string s = csv_field(r.mesh) + "," + r.codec + "," + csv_field(r.setting) + "," +
                  std::to_string(r.input_vertices) + "," + std::to_string(r.input_triangles) + "," +
                  int_or_empty(r.levels) + "," + num(r.quality) + "," + int_or_empty(r.qp) + "," +
                  int_or_empty(r.cl) + ",";
  if (r.ok()) {
    s += std::to_string(r.bytes) + "," + num(r.bpv) + "," + num(r.rms_pct) + "," + num(r.hausdorff_pct) + "," +
         num(r.psnr) + "," + num(r.encode_s) + "," + num(r.decode_s) + "," + num(r.decode_tris_per_s) + "," +
         std::to_string(r.out_vertices) + "," + std::to_string(r.out_triangles) + ",";
  } else {
    s += ",,,,,,,,,,";
  }
  return s + csv_field(r.error);
}

std::string row_json(const Row& r) {
  JsonObject o;
  o.str("mesh", r.mesh).str("codec", r.codec).str("setting", r.setting);
  o.integer("input_vertices", r.input_vertices).integer("input_triangles", r.input_triangles);
  if (r.levels >= 0) o.integer("levels", r.levels);
  if (std::isfinite(r.quality)) o.num("quality", r.quality);
  if (r.qp >= 0) o.integer("draco_qp", r.qp).integer("draco_cl", r.cl);
  if (r.ok()) {
    o.integer("bytes", r.bytes).num("bits_per_vertex", r.bpv).num("rms_pct_diag", r.rms_pct);
    o.num("hausdorff_pct_diag", r.hausdorff_pct).num("psnr_db", r.psnr).num("encode_s", r.encode_s);
    o.num("decode_s", r.decode_s).num("decode_tris_per_s", r.decode_tris_per_s);
    o.integer("out_vertices", r.out_vertices).integer("out_triangles", r.out_triangles);
  } else {
    o.str("error", r.error);
  }
  return o.str();
}

// Parses results.csv as written above (RFC 4180 quoting), for --from-csv.
bool read_rows_csv(const std::string& path, std::vector<Row>* rows, std::string* error) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    *error = path + ": cannot open";
    return false;
  }
  std::string text;
  char buf[65536];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  std::vector<std::vector<std::string>> records(1, std::vector<std::string>(1));
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    std::string& field = records.back().back();
    if (quoted) {
      if (ch == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (ch == '"') quoted = false;
      else field += ch;
    } else if (ch == '"') quoted = true;
    else if (ch == ',') records.back().emplace_back();
    else if (ch == '\n') records.emplace_back(1);
    else if (ch != '\r') field += ch;
  }
  if (records.back().size() == 1 && records.back()[0].empty()) records.pop_back();
  if (records.empty() || records[0].size() != 20 || records[0][0] != "mesh" || records[0][19] != "error") {
    *error = path + ": not an nmbench results.csv (header differs)";
    return false;
  }
  auto d = [](const std::string& v) { return v.empty() ? NAN : std::strtod(v.c_str(), nullptr); };
  auto i = [](const std::string& v) { return v.empty() ? -1 : std::atoi(v.c_str()); };
  for (size_t k = 1; k < records.size(); ++k) {
    const std::vector<std::string>& c = records[k];
    if (c.size() != 20) {
      *error = path + ": line " + std::to_string(k + 1) + " has " + std::to_string(c.size()) + " fields, want 20";
      return false;
    }
    Row r;
    r.mesh = c[0], r.codec = c[1], r.setting = c[2];
    r.input_vertices = std::strtoull(c[3].c_str(), nullptr, 10);
    r.input_triangles = std::strtoull(c[4].c_str(), nullptr, 10);
    r.levels = i(c[5]), r.quality = d(c[6]), r.qp = i(c[7]), r.cl = i(c[8]);
    r.bytes = std::strtoull(c[9].c_str(), nullptr, 10);
    r.bpv = d(c[10]), r.rms_pct = d(c[11]), r.hausdorff_pct = d(c[12]), r.psnr = d(c[13]);
    r.encode_s = d(c[14]), r.decode_s = d(c[15]), r.decode_tris_per_s = d(c[16]);
    r.out_vertices = std::strtoull(c[17].c_str(), nullptr, 10);
    r.out_triangles = std::strtoull(c[18].c_str(), nullptr, 10);
    r.error = c[19];
    rows->push_back(r);
  }
  return true;
}

struct Config {
  std::vector<double> targets, q_sweep;
  std::vector<double> qualities;
  std::vector<LevelSpec> levels;
  std::vector<int> draco_bits, draco_levels;
  RemeshMethod method = RemeshMethod::VNM;
  int runs = kDefaultRuns;
  size_t samples = kDefaultSamples;
  bool svg = true, progress = true, verbose = false;
  std::string oracle_from;        // take the oracle grid's rows from this earlier results.csv
  std::vector<Row> oracle_rows;   // ... read from it
};

void progress(const Config& c, const char* fmt_, const std::string& a, const std::string& b = "") {
  if (!c.progress) return;
  std::fprintf(stderr, fmt_, a.c_str(), b.c_str());
  std::fflush(stderr);
}

void fill_distance(const DistanceReference& ref, const Mesh& decoded, Row* r) {
  const DistanceReport d = ref.measure(decoded);
  r->rms_pct = 100 * d.rms;
  r->hausdorff_pct = 100 * d.hausdorff;
  r->psnr = d.psnr;
  r->out_vertices = decoded.positions.size();
  r->out_triangles = decoded.triangles.size();
  r->decode_tris_per_s = r->decode_s > 0 ? decoded.triangles.size() / r->decode_s : NAN;
}

std::string codec_name(int cl) { return "draco-cl" + std::to_string(cl); }

void run_draco(const Config& c, const Mesh& input, const DistanceReference& ref, const std::string& name,
               std::vector<Row>* rows) {
  for (int cl : c.draco_levels)
    for (int qp : c.draco_bits) {
      Row r;
      r.mesh = name;
      r.codec = codec_name(cl);
      r.setting = "qp" + std::to_string(qp) + " cl" + std::to_string(cl);
      r.input_vertices = input.positions.size();
      r.input_triangles = input.triangles.size();
      r.qp = qp;
      r.cl = cl;
      std::vector<double> enc_t, dec_t;
      std::vector<uint8_t> bytes;
      Mesh decoded;
      std::string err;
      for (int k = 0; k < c.runs && r.ok(); ++k) {
        double t = 0;
        std::vector<uint8_t> b;
        if (!draco_encode(input, DracoSettings{qp, cl}, &b, &t, &err)) r.error = err;
        else if (k > 0 && b != bytes) r.error = "draco: encoding is not repeatable";
        bytes = std::move(b);
        enc_t.push_back(t);
      }
      for (int k = 0; k < c.runs && r.ok(); ++k) {
        double t = 0;
        if (!draco_decode(bytes.data(), bytes.size(), &decoded, &t, &err)) r.error = err;
        dec_t.push_back(t);
      }
      if (r.ok()) {
        r.bytes = bytes.size();
        r.bpv = 8.0 * bytes.size() / input.positions.size();
        r.encode_s = median(enc_t);
        r.decode_s = median(dec_t);
        fill_distance(ref, decoded, &r);
        if (c.verbose)
          std::fprintf(stderr, "  %s %s: %zu B, %.3f bpv, %.2f dB, enc %.4fs dec %.4fs\n", name.c_str(),
                       r.setting.c_str(), bytes.size(), r.bpv, r.psnr, r.encode_s, r.decode_s);
      }
      rows->push_back(r);
    }
}

// Encodes (c.runs times: repeatable bytes, median time), decodes, checks the decoder
// against the encoder's reconstruction and measures the decoded mesh into *r.
void encode_and_check(const Config& c, const PreparedInput& in, const EncodeOptions& opt, const Mesh& input,
                      const DistanceReference& ref, double extra_seconds, Row* r, EncodeResult* res) {
  std::vector<double> enc_t, dec_t;
  std::vector<uint8_t> first;
  std::string err;
  for (int k = 0; k < c.runs && r->ok(); ++k) {
    *res = EncodeResult();
    const auto t0 = std::chrono::steady_clock::now();
    if (!encode_mesh(in, opt, res, &err)) r->error = err;
    enc_t.push_back(extra_seconds + seconds_since(t0));
    if (k == 0) first = res->bytes;
    else if (r->ok() && res->bytes != first) r->error = "nmsh: encoding is not repeatable";
  }
  Mesh decoded;
  for (int k = 0; k < c.runs && r->ok(); ++k) {
    std::string detail;
    const auto t0 = std::chrono::steady_clock::now();
    const NmshError e = decode_nmsh(res->bytes.data(), res->bytes.size(), -1, &decoded, nullptr, &detail);
    dec_t.push_back(seconds_since(t0));
    if (e != NmshError::None)
      r->error = std::string("nmsh: decode failed: ") + nmsh_error_message(e) + (detail.empty() ? "" : ": " + detail);
  }
  if (r->ok() && !res->remesh.levels.empty()) {
    // The decoder must reproduce the encoder's reconstruction bit for bit.
    const Mesh& rec = res->remesh.levels.back();
    bool same = rec.triangles == decoded.triangles && rec.positions.size() == decoded.positions.size();
    for (size_t i = 0; same && i < rec.positions.size(); ++i)
      same = rec.positions[i].x == decoded.positions[i].x && rec.positions[i].y == decoded.positions[i].y &&
             rec.positions[i].z == decoded.positions[i].z;
    if (!same) r->error = "nmsh: decoded mesh differs from the encoder's reconstruction";
  }
  if (r->ok()) {
    r->bytes = res->bytes.size();
    r->bpv = 8.0 * res->bytes.size() / input.positions.size();
    r->encode_s = median(enc_t);
    r->decode_s = median(dec_t);
    fill_distance(ref, decoded, r);
    if (c.verbose)
      std::fprintf(stderr, "  %s %s: %zu B, %.3f bpv, %.2f dB, enc %.3fs dec %.4fs\n", r->mesh.c_str(),
                   r->setting.c_str(), res->bytes.size(), r->bpv, r->psnr, r->encode_s, r->decode_s);
  }
}

void run_nmsh(const Config& c, const std::string& path, const Mesh& input, const DistanceReference& ref,
              MeshSummary* ms, std::vector<Row>* rows) {
  auto error_row = [&](const std::string& setting, const std::string& e) {
    Row r;
    r.mesh = ms->mesh;
    r.codec = "nmsh";
    r.setting = setting;
    r.input_vertices = input.positions.size();
    r.input_triangles = input.triangles.size();
    r.error = e;
    rows->push_back(r);
  };
  PreparedInput in;
  std::string err;
  PrepareOptions popt;
  record_for_larger_base(EncodeOptions{}, &popt);  // as nmenc: the second base resumes the simplification
  if (!prepare_input(path, popt, &in, &err)) {
    ms->error = err;
    error_row("prepare", err);
    return;
  }
  ms->read_s = in.read_seconds;
  ms->param_s = in.param_seconds;
  ms->base_vertices = in.param->base().positions.size();
  ms->auto_levels = auto_levels(in.param->base().triangles.size(), in.input().triangles.size());
  progress(c, "nmbench: %s: parameterized in %s s\n", ms->mesh, fixed(in.param_seconds, 2));
  {
    // Parameterization is done once per mesh: its own row (encode_s = its time, levels =
    // the automatic level count, out_vertices = base-mesh vertices), not a curve point.
    Row p;
    p.mesh = ms->mesh;
    p.codec = "nmsh-param";
    p.setting = "parameterize";
    p.input_vertices = input.positions.size();
    p.input_triangles = input.triangles.size();
    p.levels = ms->auto_levels;
    p.encode_s = in.param_seconds;
    p.out_vertices = ms->base_vertices;
    p.out_triangles = in.param->base().triangles.size();
    rows->push_back(p);
  }

  std::vector<int> levels;
  for (const LevelSpec& s : c.levels) {
    const int l = s.relative ? ms->auto_levels + s.value : s.value;
    if (l < 1) continue;  // auto-1 on a mesh whose automatic level is 1
    if (std::find(levels.begin(), levels.end(), l) == levels.end()) levels.push_back(l);
  }
  if (levels.empty() && !c.levels.empty())
    error_row("levels", "no valid level count (automatic level " + std::to_string(ms->auto_levels) + ")");
  // Headline: what nmenc --target-psnr P writes (the rate controller chooses levels and
  // step). Its encode time includes the parameterization, as a user waits for both.
  // The sweep shares its ceiling probes (one per level count); the target nearest the speed
  // PSNR runs first, cold, so that its time is a whole nmenc run.
  RateProbeCache probes;
  // A controlled nmenc run (the probes shared) as a row of `codec`.
  auto controlled_row = [&](const char* codec, EncodeOptions opt, Row* r, EncodeResult* res, size_t* encoded) {
    r->mesh = ms->mesh;
    r->codec = codec;
    r->input_vertices = input.positions.size();
    r->input_triangles = input.triangles.size();
    opt.remesh.method = c.method;
    opt.probe_cache = &probes;
    encode_and_check(c, in, opt, input, ref, in.param_seconds, r, res);
    *encoded = 0;
    for (const RateTrial& t : res->rate.trials) *encoded += !t.cached;
  };
  std::vector<double> targets = c.targets;
  std::stable_sort(targets.begin(), targets.end(), [](double a, double b) {
    return std::fabs(a - kSpeedPsnr) < std::fabs(b - kSpeedPsnr) && std::fabs(a - kSpeedPsnr) < 1e-9;
  });
  for (double P : targets) {
    Row r;
    EncodeOptions opt;
    opt.target_psnr = P;
    EncodeResult res;
    size_t encoded = 0;
    controlled_row("nmsh-auto", opt, &r, &res, &encoded);
    char set[96];
    std::snprintf(set, sizeof set, "target %g dB: L%d, %zu trials", P, res.rate.levels, encoded);
    r.setting = set;
    r.levels = res.rate.levels;
    ++ms->targets;
    if (r.ok() && !res.rate.reached) r.error = "out of reach: " + res.rate.message;
    if (r.ok()) ++ms->targets_reached;
    if (c.verbose || !r.ok())
      progress(c, "nmbench: %s: %s\n", ms->mesh, r.setting + ": " + (r.ok() ? fixed(r.psnr, 2) + " dB, " +
                                                                              std::to_string(r.bytes) + " B" : r.error));
    rows->push_back(r);
  }
  // What -q delivers against its nominal PSNR (the same probes).
  for (double q : c.q_sweep) {
    Row r;
    r.quality = q;
    EncodeOptions opt;
    opt.quality = q;
    EncodeResult res;
    size_t encoded = 0;
    controlled_row("nmsh-q", opt, &r, &res, &encoded);
    char set[128];
    std::snprintf(set, sizeof set, "q %g: L%d, %zu trials", q, res.rate.levels, encoded);
    r.setting = set;
    if (res.rate.at_ceiling) {
      std::snprintf(set, sizeof set, ", ceiling %.2f dB", res.rate.ceiling_psnr);
      r.setting += set;
    }
    r.levels = res.rate.levels;
    rows->push_back(r);
  }
  // Oracle: the fixed quality mapping at each level count; the envelope picks afterwards.
  bool reused = false;
  for (const Row& r : c.oracle_rows)
    if (r.mesh == ms->mesh && r.codec == "nmsh") {
      rows->push_back(r);
      reused = true;
    }
  if (reused) {
    progress(c, "nmbench: %s: oracle grid rows taken from %s\n", ms->mesh, c.oracle_from);
    return;
  }
  for (int L : levels)
    for (double q : c.qualities) {
      Row r;
      r.mesh = ms->mesh;
      r.codec = "nmsh";
      char set[64];
      std::snprintf(set, sizeof set, "L%d q%g", L, q);
      r.setting = set;
      r.input_vertices = input.positions.size();
      r.input_triangles = input.triangles.size();
      r.levels = L;
      r.quality = q;
      EncodeOptions opt;
      opt.remesh.method = c.method;
      opt.remesh.levels = L;
      opt.quality = q;
      opt.fixed_quality = true;
      EncodeResult res;
      encode_and_check(c, in, opt, input, ref, 0, &r, &res);
      if (!r.ok()) progress(c, "nmbench: %s: nmsh failed: %s\n", ms->mesh, r.error);
      rows->push_back(r);
    }
}

std::vector<RdPoint> curve(const std::vector<Row>& rows, const std::string& mesh, const std::string& codec,
                           int min_qp = 0) {
  std::vector<RdPoint> c;
  for (const Row& r : rows)
    if (r.mesh == mesh && r.codec == codec && r.ok() && (r.qp < 0 || r.qp >= min_qp)) c.push_back({r.bpv, r.psnr});
  return c;
}

// Draco's Hausdorff distance at `psnr`, log-linear between the qp settings around it.
double hausdorff_at_psnr(const std::vector<Row>& rows, const std::string& mesh, const std::string& codec, double psnr) {
  std::vector<std::pair<double, double>> c;  // (PSNR, Hausdorff %)
  for (const Row& r : rows)
    if (r.mesh == mesh && r.codec == codec && r.ok() && std::isfinite(r.psnr) && r.hausdorff_pct > 0)
      c.push_back({r.psnr, r.hausdorff_pct});
  std::sort(c.begin(), c.end());
  for (size_t i = 1; i < c.size(); ++i)
    if (c[i - 1].first <= psnr && psnr <= c[i].first && c[i].first > c[i - 1].first) {
      const double t = (psnr - c[i - 1].first) / (c[i].first - c[i - 1].first);
      return std::exp((1 - t) * std::log(c[i - 1].second) + t * std::log(c[i].second));
    }
  return NAN;
}

constexpr double kHausdorffWindowDb = 2;

const Row* nearest_psnr(const std::vector<Row>& rows, const std::string& mesh, const std::string& codec) {
  const Row* best = nullptr;
  for (const Row& r : rows)
    if (r.mesh == mesh && r.codec == codec && r.ok() && std::isfinite(r.psnr) &&
        (!best || std::fabs(r.psnr - kSpeedPsnr) < std::fabs(best->psnr - kSpeedPsnr)))
      best = &r;
  return best;
}

void summarize(const Config& c, const std::vector<Row>& rows, MeshSummary* ms) {
  const std::string ref = codec_name(c.draco_levels[0]);
  const std::vector<RdPoint> n = curve(rows, ms->mesh, "nmsh-auto"), d = curve(rows, ms->mesh, ref);
  const std::vector<RdPoint> o = curve(rows, ms->mesh, "nmsh");
  ms->bd_oracle = bd_rate(d, o);
  for (int k = 0; k < 3; ++k) {
    const auto ro = rate_at_psnr(o, kEqualPsnr[k]), rd = rate_at_psnr(d, kEqualPsnr[k]);
    if (ro && rd) ms->ratio_oracle[k] = *ro / *rd;
  }
  if (const auto eo = rd_envelope(o); !eo.empty()) ms->oracle_psnr_lo = eo.front().psnr, ms->oracle_psnr_hi = eo.back().psnr;
  if (ms->targets == 0)  // from a CSV: count the sweep's rows
    for (const Row& r : rows)
      if (r.mesh == ms->mesh && r.codec == "nmsh-auto") ++ms->targets, ms->targets_reached += r.ok();
  ms->bd = bd_rate(d, n);
  ms->bd_pw = bd_rate_piecewise(d, n);
  ms->bd_qp8 = bd_rate(curve(rows, ms->mesh, ref, 8), n);
  for (int k = 0; k < 4; ++k)
    if (const auto b = rate_at_psnr(n, kKhodakovskyGuskov[k].second)) ms->kg_bpv[k] = *b;
  if (c.draco_levels.size() > 1) ms->bd_cl2 = bd_rate(curve(rows, ms->mesh, codec_name(c.draco_levels[1])), n);
  for (int k = 0; k < 3; ++k) {
    const auto rn = rate_at_psnr(n, kEqualPsnr[k]), rd = rate_at_psnr(d, kEqualPsnr[k]);
    if (rn && rd) ms->ratio[k] = *rn / *rd;
  }
  const auto en = rd_envelope(n), ed = rd_envelope(d);
  if (!en.empty()) ms->nmsh_psnr_lo = en.front().psnr, ms->nmsh_psnr_hi = en.back().psnr;
  if (!ed.empty()) ms->draco_psnr_lo = ed.front().psnr, ms->draco_psnr_hi = ed.back().psnr;
  for (int k = 0; k < 3; ++k) {
    const Row* best = nullptr;
    for (const Row& r : rows)
      if (r.mesh == ms->mesh && r.codec == "nmsh-auto" && r.ok() && std::isfinite(r.psnr) &&
          std::fabs(r.psnr - kEqualPsnr[k]) <= kHausdorffWindowDb &&
          (!best || std::fabs(r.psnr - kEqualPsnr[k]) < std::fabs(best->psnr - kEqualPsnr[k])))
        best = &r;
    if (best) {
      ms->hausdorff_psnr[k] = best->psnr;
      ms->hausdorff_ratio[k] = best->hausdorff_pct / hausdorff_at_psnr(rows, ms->mesh, ref, best->psnr);
    }
  }
  ms->nmsh_speed = nearest_psnr(rows, ms->mesh, "nmsh-auto");
  ms->draco_speed = nearest_psnr(rows, ms->mesh, ref);
}

void write_plot(const Config& c, const std::vector<Row>& rows, const MeshSummary& ms, const fs::path& out) {
  static const char* kLevelColors[] = {"#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"};
  static const char* kDracoColors[] = {"#1f77b4", "#17becf", "#2ca02c", "#7f7f7f"};
  std::vector<PlotSeries> series;
  auto sorted = [](std::vector<std::pair<double, double>> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  {
    PlotSeries s;
    s.label = "nmsh: nmenc --target-psnr (what users get)";
    s.color = "#d62728";
    s.marker = PlotMarker::Circle;
    for (const Row& r : rows)
      if (r.mesh == ms.mesh && r.codec == "nmsh-auto" && r.ok()) s.xy.push_back({r.bpv, r.psnr});
    s.xy = sorted(s.xy);
    series.push_back(s);
  }
  std::map<int, std::vector<std::pair<double, double>>> by_level;
  for (const Row& r : rows)
    if (r.mesh == ms.mesh && r.codec == "nmsh" && r.ok()) by_level[r.levels].push_back({r.bpv, r.psnr});
  int k = 1;
  for (auto& [L, pts] : by_level) {
    PlotSeries s;
    s.label = "oracle grid: nmsh -q at " + std::to_string(L) + " levels";
    s.color = kLevelColors[k++ % 5];
    s.xy = sorted(pts);
    s.dashed = true;
    s.marker = PlotMarker::Circle;
    series.push_back(s);
  }
  k = 0;
  for (int cl : c.draco_levels) {
    PlotSeries s;
    s.label = "Draco -cl " + std::to_string(cl);
    s.color = kDracoColors[k % 4];
    s.dashed = k++ > 0;
    s.marker = PlotMarker::Square;
    for (const Row& r : rows)
      if (r.mesh == ms.mesh && r.codec == codec_name(cl) && r.ok()) s.xy.push_back({r.bpv, r.psnr});
    s.xy = sorted(s.xy);
    series.push_back(s);
  }
  PlotSeries kg;
  kg.label = "K&G 2002 (dinosaur)";
  kg.color = "#000000";
  kg.line = false;
  kg.marker = PlotMarker::Diamond;
  for (auto p : kKhodakovskyGuskov) kg.xy.push_back(p);
  series.push_back(kg);
  PlotOptions po;
  po.title = ms.mesh + " (" + std::to_string(ms.vertices) + " vertices): PSNR vs rate";
  po.x_label = "bits per input vertex (log scale)";
  po.y_label = "PSNR (dB, bbox diagonal / symmetric RMS)";
  std::string err;
  if (!write_svg_plot((out / (ms.mesh + ".svg")).string(), series, po, &err)) fail(err);
}

std::string summary_json(const Config& c, const MeshSummary& m) {
  JsonObject o;
  o.str("mesh", m.mesh).str("path", m.path).integer("vertices", m.vertices).integer("triangles", m.triangles);
  if (!m.error.empty()) o.str("nmsh_error", m.error);
  o.num("param_s", m.param_s).integer("base_vertices", m.base_vertices).integer("auto_levels", m.auto_levels);
  o.str("bd_reference", codec_name(c.draco_levels[0]));
  o.num("bd_rate_pct", m.bd.ok ? m.bd.percent : NAN).num("bd_rate_piecewise_pct", m.bd_pw.ok ? m.bd_pw.percent : NAN);
  o.num("bd_psnr_lo", m.bd.ok ? m.bd.psnr_lo : NAN).num("bd_psnr_hi", m.bd.ok ? m.bd.psnr_hi : NAN);
  if (!m.bd.ok) o.str("bd_rate_why", m.bd.why);
  o.num("bd_rate_qp8_pct", m.bd_qp8.ok ? m.bd_qp8.percent : NAN);
  o.num("bd_qp8_psnr_lo", m.bd_qp8.ok ? m.bd_qp8.psnr_lo : NAN).num("bd_qp8_psnr_hi", m.bd_qp8.ok ? m.bd_qp8.psnr_hi : NAN);
  for (int k = 0; k < 4; ++k) o.num("nmsh_bpv_at_" + num(kKhodakovskyGuskov[k].second) + "db", m.kg_bpv[k]);
  if (c.draco_levels.size() > 1)
    o.num("bd_rate_vs_" + codec_name(c.draco_levels[1]) + "_pct", m.bd_cl2.ok ? m.bd_cl2.percent : NAN);
  for (int k = 0; k < 3; ++k) o.num("size_ratio_at_" + num(kEqualPsnr[k]) + "db", m.ratio[k]);
  for (int k = 0; k < 3; ++k) o.num("hausdorff_ratio_at_" + num(kEqualPsnr[k]) + "db", m.hausdorff_ratio[k]);
  o.num("nmsh_psnr_lo", m.nmsh_psnr_lo).num("nmsh_psnr_hi", m.nmsh_psnr_hi);
  o.integer("targets", m.targets).integer("targets_reached", m.targets_reached);
  o.num("oracle_bd_rate_pct", m.bd_oracle.ok ? m.bd_oracle.percent : NAN);
  for (int k = 0; k < 3; ++k) o.num("oracle_size_ratio_at_" + num(kEqualPsnr[k]) + "db", m.ratio_oracle[k]);
  o.num("oracle_psnr_lo", m.oracle_psnr_lo).num("oracle_psnr_hi", m.oracle_psnr_hi);
  o.num("draco_psnr_lo", m.draco_psnr_lo).num("draco_psnr_hi", m.draco_psnr_hi);
  if (m.nmsh_speed) o.str("nmsh_speed_setting", m.nmsh_speed->setting);
  if (m.draco_speed) o.str("draco_speed_setting", m.draco_speed->setting);
  return o.str();
}

std::string pct(double x) { return std::isfinite(x) ? fixed(x, 1) + " %" : "n/a"; }
std::string ratio_str(double x) { return std::isfinite(x) ? fixed(100 * x, 1) + " %" : "n/a"; }

struct Tables {
  std::string rd_md, speed_md, rd_txt, speed_txt, kg_md, max_md;
};

Tables make_tables(const Config& c, const std::vector<MeshSummary>& ms) {
  Tables t;
  const std::string ref = "Draco -cl " + std::to_string(c.draco_levels[0]);
  t.rd_md = "| mesh | V | BD-rate vs " + ref + " | common PSNR range | size @60 dB | @70 dB | @80 dB | targets reached | "
            "nmsh PSNR range | oracle BD-rate | oracle @60 | @70 | @80 | Draco PSNR range |\n"
            "|---|---:|---:|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---|\n";
  t.kg_md = "| mesh | V | bpv @45 dB | @54 dB | @62 dB | @75 dB |\n|---|---:|---:|---:|---:|---:|\n"
            "| K&G 2002, dinosaur | 14,000 | 0.31 | 0.70 | 1.74 | 10.3 |\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-22s %8s %9s %7s %7s %7s %7s  %-11s | %9s %7s %7s %7s\n", "mesh", "V", "BD-rate",
                "@60dB", "@70dB", "@80dB", "reached", "nmsh dB", "oracle BD", "@60", "@70", "@80");
  t.rd_txt = line;
  std::vector<double> bds, bdo, rs[3], ro[3];
  auto range = [](double lo, double hi) {
    return std::isfinite(lo) ? fixed(lo, 1) + "-" + fixed(hi, 1) : std::string("n/a");
  };
  size_t measured = 0;
  std::string refused;
  for (const MeshSummary& m : ms) {
    if (!m.error.empty()) {
      t.rd_md += "| " + m.mesh + " (**refused** by nmsh) | " + std::to_string(m.vertices) +
                 " | n/a | | | | | | | | | | | " + range(m.draco_psnr_lo, m.draco_psnr_hi) + " |\n";
      refused += "- " + m.mesh + ": " + m.error + "\n";
      std::snprintf(line, sizeof line, "%-22s %8zu  refused: %s\n", m.mesh.c_str(), m.vertices, m.error.c_str());
      t.rd_txt += line;
      continue;
    }
    ++measured;
    if (m.bd.ok) bds.push_back(m.bd.percent);
    if (m.bd_oracle.ok) bdo.push_back(m.bd_oracle.percent);
    t.kg_md += "| " + m.mesh + " | " + std::to_string(m.vertices);
    for (double b : m.kg_bpv) t.kg_md += " | " + fixed(b, 2);
    t.kg_md += " |\n";
    for (int k = 0; k < 3; ++k) {
      if (std::isfinite(m.ratio[k])) rs[k].push_back(m.ratio[k]);
      if (std::isfinite(m.ratio_oracle[k])) ro[k].push_back(m.ratio_oracle[k]);
    }
    const std::string bd = m.bd.ok ? pct(m.bd.percent) : "n/a", bdor = m.bd_oracle.ok ? pct(m.bd_oracle.percent) : "n/a";
    const std::string reached = std::to_string(m.targets_reached) + "/" + std::to_string(m.targets);
    t.rd_md += "| " + m.mesh + " | " + std::to_string(m.vertices) + " | " + bd + " | " +
               (m.bd.ok ? range(m.bd.psnr_lo, m.bd.psnr_hi) : m.bd.why) + " | " + ratio_str(m.ratio[0]) + " | " +
               ratio_str(m.ratio[1]) + " | " + ratio_str(m.ratio[2]) + " | " + reached + " | " +
               range(m.nmsh_psnr_lo, m.nmsh_psnr_hi) + " | " + bdor + " | " + ratio_str(m.ratio_oracle[0]) + " | " +
               ratio_str(m.ratio_oracle[1]) + " | " + ratio_str(m.ratio_oracle[2]) + " | " +
               range(m.draco_psnr_lo, m.draco_psnr_hi) + " |\n";
    std::snprintf(line, sizeof line, "%-22s %8zu %9s %7s %7s %7s %7s  %-11s | %9s %7s %7s %7s\n", m.mesh.c_str(),
                  m.vertices, bd.c_str(), ratio_str(m.ratio[0]).c_str(), ratio_str(m.ratio[1]).c_str(),
                  ratio_str(m.ratio[2]).c_str(), reached.c_str(), range(m.nmsh_psnr_lo, m.nmsh_psnr_hi).c_str(),
                  bdor.c_str(), ratio_str(m.ratio_oracle[0]).c_str(), ratio_str(m.ratio_oracle[1]).c_str(),
                  ratio_str(m.ratio_oracle[2]).c_str());
    t.rd_txt += line;
  }
  auto count = [](const std::vector<double>& v, size_t n) {
    return " (" + std::to_string(v.size()) + "/" + std::to_string(n) + ")";
  };
  const size_t n = measured;
  t.rd_md += "| **median** | | **" + pct(median(bds)) + "**" + count(bds, n) + " | | " + ratio_str(median(rs[0])) +
             count(rs[0], n) + " | **" + ratio_str(median(rs[1])) + "**" + count(rs[1], n) + " | " +
             ratio_str(median(rs[2])) + count(rs[2], n) + " | | | " + pct(median(bdo)) + count(bdo, n) + " | " +
             ratio_str(median(ro[0])) + " | " + ratio_str(median(ro[1])) + " | " + ratio_str(median(ro[2])) + " | |\n";
  if (!refused.empty()) t.rd_md += "\nRefused by nmsh (Draco still measured; no nmsh figures):\n\n" + refused;

  t.max_md = "| mesh | @60 dB | @70 dB | @80 dB |\n|---|---:|---:|---:|\n";
  std::vector<double> hr[3];
  auto times = [](double x) { return std::isfinite(x) ? fixed(x, 2) + "x" : std::string("n/a"); };
  for (const MeshSummary& m : ms) {
    if (!m.error.empty()) continue;
    t.max_md += "| " + m.mesh;
    for (int k = 0; k < 3; ++k) {
      t.max_md += " | " + times(m.hausdorff_ratio[k]) +
                  (std::isfinite(m.hausdorff_ratio[k]) ? " (" + fixed(m.hausdorff_psnr[k], 1) + " dB)" : "");
      if (std::isfinite(m.hausdorff_ratio[k])) hr[k].push_back(m.hausdorff_ratio[k]);
    }
    t.max_md += " |\n";
  }
  t.max_md += "| **median** | " + times(median(hr[0])) + " | **" + times(median(hr[1])) + "** | " + times(median(hr[2])) + " |\n";
  std::snprintf(line, sizeof line, "%-22s %8s %9s %7s %7s %7s %7s  %-11s | %9s %7s %7s %7s\n", "median", "",
                pct(median(bds)).c_str(), ratio_str(median(rs[0])).c_str(), ratio_str(median(rs[1])).c_str(),
                ratio_str(median(rs[2])).c_str(), "", "", pct(median(bdo)).c_str(), ratio_str(median(ro[0])).c_str(),
                ratio_str(median(ro[1])).c_str(), ratio_str(median(ro[2])).c_str());
  t.rd_txt += line;

  t.speed_md = "| mesh | param s | nmsh setting | PSNR | encode s | decode s | Mtri/s | " + ref +
               " setting | PSNR | encode s | decode s | Mtri/s | enc ratio | dec ratio |\n"
               "|---|---:|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|\n";
  std::snprintf(line, sizeof line, "%-14s %7s | %-10s %6s %8s %8s %7s | %-10s %6s %8s %8s %7s\n", "mesh", "param s",
                "nmsh", "dB", "enc s", "dec s", "Mtri/s", "draco", "dB", "enc s", "dec s", "Mtri/s");
  t.speed_txt = line;
  for (const MeshSummary& m : ms) {
    if (!m.error.empty()) continue;
    const Row *a = m.nmsh_speed, *b = m.draco_speed;
    auto cells = [](const Row* r) -> std::vector<std::string> {
      if (!r) return {"n/a", "n/a", "n/a", "n/a", "n/a"};
      return {r->setting, fixed(r->psnr, 1), fixed(r->encode_s, 3), fixed(r->decode_s, 4),
              fixed(r->decode_tris_per_s / 1e6, 2)};
    };
    const auto ca = cells(a), cb = cells(b);
    const std::string er = a && b ? fixed(a->encode_s / b->encode_s, 1) + "x" : "n/a";
    const std::string dr = a && b ? fixed(a->decode_s / b->decode_s, 2) + "x" : "n/a";
    t.speed_md += "| " + m.mesh + " | " + fixed(m.param_s, 2);
    for (const auto& s : ca) t.speed_md += " | " + s;
    for (const auto& s : cb) t.speed_md += " | " + s;
    t.speed_md += " | " + er + " | " + dr + " |\n";
    std::snprintf(line, sizeof line, "%-14s %7s | %-10s %6s %8s %8s %7s | %-10s %6s %8s %8s %7s\n", m.mesh.c_str(),
                  fixed(m.param_s, 2).c_str(), ca[0].c_str(), ca[1].c_str(), ca[2].c_str(), ca[3].c_str(),
                  ca[4].c_str(), cb[0].c_str(), cb[1].c_str(), cb[2].c_str(), cb[3].c_str(), cb[4].c_str());
    t.speed_txt += line;
  }
  return t;
}

// What -q delivered (the benchmark's own distance) against 40 + 0.6 q dB: within 1.5 dB,
// or at the ceiling the controller reported (within 1.5 dB of it); and rising with q.
std::string q_table(const Config& c, const std::vector<Row>& rows, const std::vector<MeshSummary>& ms) {
  if (c.q_sweep.empty()) return "";
  std::string md = "| mesh |";
  for (double q : c.q_sweep) md += " -q " + num(q) + " (" + num(nominal_psnr(q)) + " dB) |";
  md += " within 1.5 dB or at ceiling | rises with q |\n|---|";
  for (size_t k = 0; k < c.q_sweep.size(); ++k) md += "---:|";
  md += "---|---|\n";
  int ok_meshes = 0, rise_meshes = 0, n = 0;
  for (const MeshSummary& m : ms) {
    if (!m.error.empty()) continue;
    ++n;
    md += "| " + m.mesh + " |";
    int within = 0, cells = 0;
    bool rises = true;
    double prev = -1;
    for (double q : c.q_sweep) {
      const Row* r = nullptr;
      for (const Row& x : rows)
        if (x.mesh == m.mesh && x.codec == "nmsh-q" && x.quality == q) r = &x;
      if (!r || !r->ok()) {
        md += " failed |";
        rises = false;
        continue;
      }
      ++cells;
      double ceiling = NAN;
      if (const size_t at = r->setting.find("ceiling "); at != std::string::npos)
        ceiling = std::strtod(r->setting.c_str() + at + 8, nullptr);
      const bool good = std::fabs(r->psnr - nominal_psnr(q)) <= 1.5 ||
                        (std::isfinite(ceiling) && std::fabs(r->psnr - ceiling) <= 1.5);
      within += good;
      if (prev >= 0 && r->psnr < prev) rises = false;
      prev = r->psnr;
      md += " " + fixed(r->psnr, 1) + (std::isfinite(ceiling) ? " (ceiling " + fixed(ceiling, 1) + ")" : "") +
            (good ? "" : " **miss**") + " |";
    }
    ok_meshes += within == cells && cells > 0;
    rise_meshes += rises;
    md += " " + std::to_string(within) + "/" + std::to_string(cells) + " | " + (rises ? "yes" : "**no**") + " |\n";
  }
  md += "| **meshes** |";
  for (size_t k = 0; k < c.q_sweep.size(); ++k) md += " |";
  md += " " + std::to_string(ok_meshes) + "/" + std::to_string(n) + " | " + std::to_string(rise_meshes) + "/" +
        std::to_string(n) + " |\n";
  return md;
}

bool write_text(const fs::path& p, const std::string& s) {
  FILE* f = std::fopen(p.string().c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(s.data(), 1, s.size(), f) == s.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  cli::program_name() = "nmbench";
  Config c;
  std::string targets = kDefaultTargets, q_sweep = kDefaultQSweep, qualities = kDefaultQualities, levels = kDefaultLevels, bits = kDefaultDracoBits,
              cls = kDefaultDracoLevels, out_dir = "nmbench-out";
  bool quick = false, set_t = false, set_q = false, set_l = false, set_b = false, set_cl = false, set_runs = false,
       set_samples = false;
  std::vector<std::string> args;
  std::string from_csv;
  int threads = 0;
  std::string command = "nmbench";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return cli::option_value(argc, argv, i); };
    if (a == "-h" || a == "--help") { usage(); return 0; }
    else if (a == "--out" || a == "-o") out_dir = value();
    else if (a == "--targets") { targets = value(); set_t = true; }
    else if (a == "--q-sweep") q_sweep = value();
    else if (a == "--rates") { qualities = value(); set_q = true; }
    else if (a == "--levels") { levels = value(); set_l = true; }
    else if (a == "--method") { if (!parse_method(value(), &c.method)) fail("--method must be inm, vnm or vvm"); }
    else if (a == "--draco-qp") { bits = value(); set_b = true; }
    else if (a == "--draco-cl") { cls = value(); set_cl = true; }
    else if (a == "--runs") { c.runs = cli::int_option(a, value(), 1, 100); set_runs = true; }
    else if (a == "--samples") { c.samples = size_t(cli::integer(a, value(), 1000, 100000000)); set_samples = true; }
    else if (a == "--quick") quick = true;
    else if (a == "--no-svg") c.svg = false;
    else if (a == "--from-csv") from_csv = value();
    else if (a == "--oracle-from") c.oracle_from = value();
    else if (a == "-v" || a == "--verbose") c.verbose = true;
    else if (a == "--quiet") c.progress = false;
    else if (a == "--threads") threads = cli::threads(a, value());
    else if (a.size() > 1 && a[0] == '-') fail("unknown option " + a + " (see --help)");
    else args.push_back(a);
  }
  if (quick) {
    if (!set_t) targets = "60,70";
    if (q_sweep == kDefaultQSweep) q_sweep = "40,80";
    if (!set_q) qualities = "30,80";
    if (!set_l) levels = "auto";
    if (!set_b) bits = "8,11,14";
    if (!set_cl) cls = "10";
    if (!set_runs) c.runs = 1;
    if (!set_samples) c.samples = 50000;
  }
  for (double p : number_list("--targets", targets)) {
    if (!(p > 0 && p <= 200)) fail("--targets: PSNRs must be in (0, 200] dB, got " + num(p));
    c.targets.push_back(p);
  }
  if (q_sweep != "none")
    for (double q : number_list("--q-sweep", q_sweep)) {
      if (q < 0 || q > 100) fail("--q-sweep: qualities must be in 0..100, got " + num(q));
      c.q_sweep.push_back(q);
    }
  for (double q : number_list("--rates", qualities)) {
    if (q < 0 || q > 100) fail("--rates: qualities must be in 0..100, got " + num(q));
    c.qualities.push_back(q);
  }
  c.levels = level_list(levels);
  for (double b : number_list("--draco-qp", bits)) {
    if (b < 1 || b > 30 || b != std::floor(b)) fail("--draco-qp: bits must be integers 1..30, got " + num(b));
    c.draco_bits.push_back(static_cast<int>(b));
  }
  for (double l : number_list("--draco-cl", cls)) {
    if (l < 0 || l > 10 || l != std::floor(l)) fail("--draco-cl: levels must be integers 0..10, got " + num(l));
    c.draco_levels.push_back(static_cast<int>(l));
  }
  if (c.runs < 1 || c.runs > 100) fail("--runs must be 1..100");
  if (c.samples < 1000 || c.samples > 100000000) fail("--samples must be 1000..100000000");
  const ThreadLimit thread_limit(threads);
  if (!from_csv.empty() && !args.empty()) fail("give either inputs or --from-csv, not both");
  if (args.empty() && from_csv.empty()) {
    const std::string d = default_input_dir(argv[0]);
    if (d.empty()) fail("no inputs given and neither ../shared/corpus nor corpus/ exists");
    args.push_back(d);
  }
  const std::vector<std::string> files = from_csv.empty() ? collect_inputs(args) : std::vector<std::string>();
  if (!c.oracle_from.empty()) {
    std::string err;
    if (!read_rows_csv(c.oracle_from, &c.oracle_rows, &err)) fail(err);
  }
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) fail(out_dir + ": cannot create output folder");
  const fs::path out(out_dir);

  std::vector<Row> rows;
  std::vector<MeshSummary> summaries;
  const auto t_all = std::chrono::steady_clock::now();
  if (!from_csv.empty()) {
    // Re-summarize earlier measurements (new tables or plots without re-encoding). Per-mesh
    // figures that only a run measures (parameterization time) are not in the CSV.
    std::string err;
    if (!read_rows_csv(from_csv, &rows, &err)) fail(err);
    if (!set_cl) {  // the compression levels the CSV has, in its order
      c.draco_levels.clear();
      for (const Row& r : rows)
        if (r.cl >= 0 && std::find(c.draco_levels.begin(), c.draco_levels.end(), r.cl) == c.draco_levels.end())
          c.draco_levels.push_back(r.cl);
      if (c.draco_levels.empty()) fail(from_csv + ": no Draco rows");
    }
    for (const Row& r : rows) {
      if (!summaries.empty() && summaries.back().mesh == r.mesh) continue;
      MeshSummary ms;
      ms.mesh = ms.path = r.mesh;
      ms.vertices = r.input_vertices;
      ms.triangles = r.input_triangles;
      summaries.push_back(ms);
    }
    for (const Row& r : rows)
      for (MeshSummary& ms : summaries)
        if (ms.mesh == r.mesh && r.codec == "nmsh" && r.setting == "prepare") ms.error = r.error;
        else if (ms.mesh == r.mesh && r.codec == "nmsh-param") {
          ms.param_s = r.encode_s;
          ms.base_vertices = r.out_vertices;
          ms.auto_levels = r.levels;
        }
  }
  for (size_t fi = 0; fi < files.size(); ++fi) {
    const std::string& path = files[fi];
    MeshSummary ms;
    ms.path = path;
    ms.mesh = fs::path(path).stem().string();
    const auto t0 = std::chrono::steady_clock::now();
    progress(c, "nmbench: [%s] %s\n", std::to_string(fi + 1) + "/" + std::to_string(files.size()), path);
    Mesh input;
    std::string err;
    if (!read_mesh(path, input, err)) {
      ms.error = err;
      Row r;
      r.mesh = ms.mesh;
      r.codec = "input";
      r.setting = "read";
      r.error = err;
      rows.push_back(r);
      summaries.push_back(ms);
      progress(c, "nmbench: %s: %s\n", ms.mesh, err);
      continue;
    }
    ms.vertices = input.positions.size();
    ms.triangles = input.triangles.size();
    DistanceOptions dopt;
    dopt.samples = c.samples;
    DistanceReference ref(input, dopt);
    run_draco(c, input, ref, ms.mesh, &rows);
    progress(c, "nmbench: %s: Draco done, parameterizing%s ...\n", ms.mesh);
    run_nmsh(c, path, input, ref, &ms, &rows);
    ms.seconds = seconds_since(t0);
    summaries.push_back(ms);
    progress(c, "nmbench: %s: done in %s s\n", ms.mesh, fixed(ms.seconds, 1));
  }
  // Rows are final now: summaries may point into them.
  for (MeshSummary& ms : summaries) summarize(c, rows, &ms);

  std::string csv = std::string(kRowColumns) + "\n";
  std::vector<std::string> json_rows, json_sum;
  for (const Row& r : rows) {
    csv += row_csv(r) + "\n";
    json_rows.push_back(row_json(r));
  }
  std::string scsv = "mesh,vertices,triangles,param_s,base_vertices,auto_levels,bd_rate_pct,bd_rate_piecewise_pct,"
                     "bd_psnr_lo,bd_psnr_hi,size_ratio_60db,size_ratio_70db,size_ratio_80db,nmsh_psnr_lo,"
                     "nmsh_psnr_hi,draco_psnr_lo,draco_psnr_hi,nmsh_error\n";
  for (const MeshSummary& m : summaries) {
    json_sum.push_back(summary_json(c, m));
    scsv += csv_field(m.mesh) + "," + std::to_string(m.vertices) + "," + std::to_string(m.triangles) + "," +
            num(m.param_s) + "," + std::to_string(m.base_vertices) + "," + int_or_empty(m.auto_levels) + "," +
            (m.bd.ok ? num(m.bd.percent) : "") + "," + (m.bd_pw.ok ? num(m.bd_pw.percent) : "") + "," +
            (m.bd.ok ? num(m.bd.psnr_lo) : "") + "," + (m.bd.ok ? num(m.bd.psnr_hi) : "") + "," + num(m.ratio[0]) +
            "," + num(m.ratio[1]) + "," + num(m.ratio[2]) + "," + num(m.nmsh_psnr_lo) + "," + num(m.nmsh_psnr_hi) +
            "," + num(m.draco_psnr_lo) + "," + num(m.draco_psnr_hi) + "," + csv_field(m.error) + "\n";
    if (c.svg && m.vertices > 0) write_plot(c, rows, m, out);
  }
  const Tables t = make_tables(c, summaries);

  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::string md = "# nmbench results\n\nGenerated " + std::string(date) + " by\n\n    " + command +
                   "\n\nin " + fixed(seconds_since(t_all), 0) + " s. Rates are bits per input vertex; sizes at equal PSNR are nmsh / Draco -cl " +
                   std::to_string(c.draco_levels[0]) + " (interpolated on both curves, n/a where a curve does not reach that PSNR).\n\n"
                   "nmsh remeshes: its output is a new mesh (semi-regular connectivity over a simplified base), "
                   "not the input's connectivity. The headline columns come from the files nmenc chooses itself "
                   "(--target-psnr at each of the sweep's targets; a target out of reach writes nothing and is no point); "
                   "the oracle columns are the lower envelope of a level x quality grid under the fixed quality "
                   "mapping, a choice made after measuring every setting, which nmenc never makes for a user." +
                   (c.oracle_from.empty() ? std::string() : " Oracle rows of the meshes in " + c.oracle_from +
                                                                " were taken from that earlier run, not re-encoded.") +
                   "\n\n"
                   "## Rate-distortion\n\n" + t.rd_md +
                   (c.q_sweep.empty() ? std::string()
                                      : "\n## What -q delivers\n\nPSNR of nmenc -q Q (this benchmark's distance) "
                                        "against the nominal 40 + 0.6 Q dB; (ceiling C): the controller reported "
                                        "that the mesh does not reach the nominal PSNR and wrote its ceiling file.\n\n" +
                                            q_table(c, rows, summaries)) +
                   "\n## Maximum error\n\nnmsh's Hausdorff distance over Draco -cl " + std::to_string(c.draco_levels[0]) +
                   "'s at the same PSNR: nmenc's file nearest each PSNR (within " + num(kHausdorffWindowDb) +
                   " dB; its PSNR in brackets), Draco's interpolated on its qp curve.\n\n" + t.max_md +
                   "\n## Speed at the settings nearest " + num(kSpeedPsnr) +
                   " dB\n\nnmsh encode = the whole nmenc --target-psnr run: parameterization + every rate-control trial (remesh, quantize, entropy coding, distance); \"param s\" is the parameterization's share. Median of " +
                   std::to_string(c.runs) + " runs; decode to an indexed mesh in memory.\n\n" + t.speed_md +
                   "\n## nmsh against the Khodakovsky & Guskov 2002 anchors\n\nnmsh bits/vertex needed for each anchor PSNR "
                   "(interpolated; n/a: the curve does not reach it). Their figures are for one other mesh.\n\n" + t.kg_md +
                   "\n## Plots\n\n";
  for (const MeshSummary& m : summaries)
    if (c.svg && m.vertices > 0) md += "![" + m.mesh + "](" + m.mesh + ".svg)\n";
  const std::string top = "{\"command\": " + json_string(command) + ", \"date\": " + json_string(date) +
                          ", \"rows\": " + json_array(json_rows) + ", \"summary\": " + json_array(json_sum) + "}\n";
  if (!write_text(out / "results.csv", csv) || !write_text(out / "summary.csv", scsv) ||
      !write_text(out / "results.json", top) || !write_text(out / "summary.json", json_array(json_sum) + "\n") ||
      !write_text(out / "summary.md", md))
    fail(out_dir + ": cannot write results");

  std::printf("Rate-distortion: nmsh vs Draco -cl %d (BD-rate over the common PSNR range; size nmsh/Draco at equal PSNR)\n%s\n",
              c.draco_levels[0], t.rd_txt.c_str());
  std::printf("Speed at the settings nearest %g dB (nmsh encode = the whole nmenc --target-psnr run, parameterization included; median of %d runs)\n%s",
              kSpeedPsnr, c.runs, t.speed_txt.c_str());
  progress(c, "nmbench: wrote %s/{results,summary}.{csv,json}, summary.md, plots (%s)\n", out_dir,
           fixed(seconds_since(t_all), 0) + " s");
  return 0;
}
