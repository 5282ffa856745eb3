#include "codec/encode/encoder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "codec/geometry/distance.h"
#include "codec/mesh/topology.h"
#include "codec/param/maps_simplify.h"

namespace nmsh {

double step_for_quality(double quality, double diag) {
  const double psnr = nominal_psnr(quality);
  return std::sqrt(12.0) * diag * std::pow(10.0, -psnr / 20.0);
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

bool encode_fixed(const PreparedInput& in, const EncodeOptions& opt, int levels, double step, EncodeResult* out,
                  std::string* error) {
  RemeshOptions ro = opt.remesh;
  ro.vnm_levels = opt.vnm_levels;
  if (opt.format_version == 1) ro.predictor = OddPredictor::Midpoint;
  ro.format_version = opt.format_version;
  ro.levels = levels;
  if (!opt.explicit_steps) {
    // Level l of L gets step * ratio^(L-l): the few coarse coefficients are worth a finer
    // step, since every finer level is predicted from them (bunny, INM, 70 dB: 1.0 ->
    // 0.8 saves 10 % of the bits; 0.65 and 0.5 save less). With butterfly prediction
    // coarse levels matter more: 0.8 -> 0.7 saves 3-4 % at 70 dB and 5 % at 60 dB on
    // rocker-arm, bunny, armadillo, camelhead, costs up to 1 % at 80 dB; 0.6 is as
    // good at 70 dB and worse at 80.
    const int L = levels;
    ro.step = step;
    ro.level_steps.clear();
    for (int l = 1; l <= L; ++l) ro.level_steps.push_back(step * std::pow(opt.coarse_step_ratio, L - l));
    ro.base_step = ro.level_steps.front();
  }
  ro.verbose = opt.verbose && opt.explicit_steps;  // the controller prints one line per trial instead
  if (!remesh(*in.param, *in.bvh, ro, &out->remesh, error)) return false;
  const Mesh& R = in.input();
  const BBox bb = bounding_box(R.positions);
  StreamMetadata meta;
  meta.source_vertices = static_cast<uint32_t>(in.mesh.positions.size());
  meta.source_triangles = static_cast<uint32_t>(in.mesh.triangles.size());
  meta.source_bbox_min = bb.lo;
  meta.source_bbox_max = bb.hi;
  meta.format_version = opt.format_version;
  if (!write_nmsh(out->remesh.pyramid, meta, &out->bytes, &out->stream, error)) return false;
  out->step = out->remesh.pyramid.levels.empty() ? out->remesh.pyramid.base.step
                                                 : out->remesh.pyramid.levels.back().params.step;
  return true;
}

namespace {

// The controller reads only the PSNR (RMS over area samples): the per-vertex maximum is
// worth its queries only when the per-level figures (Hausdorff) are asked for.
DistanceOptions distance_options(size_t samples, bool hausdorff) {
  DistanceOptions d;
  d.samples = samples;
  d.vertex_max = hausdorff;
  return d;
}

// `in` over another parameterization (built with `po`), sharing its BVH: the same triangles
// in the same order. False with the parameterization's message.
bool reparameterized(const PreparedInput& in, const ParamOptions& po, PreparedInput* out, std::string* error) {
  out->name = in.name;
  out->mesh = in.input();
  out->simplified = true;
  out->param_options = po;
  std::string perr;
  out->param = build_maps_parameterization(out->mesh, po, perr);
  if (!out->param) {
    *error = perr;
    return false;
  }
  out->bvh = in.bvh;
  return true;
}

// The input as its own base mesh: the identity parameterization (nothing simplified, so
// nothing folds) over the same validated mesh.
bool input_as_base(const PreparedInput& in, PreparedInput* out, std::string* error) {
  ParamOptions po;
  po.target_base_vertices = int(in.input().positions.size());
  po.smooth = false;
  po.diagnostics = false;
  return reparameterized(in, po, out, error);
}

// A file of a pyramid at 60-80 dB grows by about this factor per dB (the base-size sweep:
// rocker-arm, bunny70k and pinion moved 4-9 % per 0.4-0.7 dB): the screenings below compare a
// candidate at another PSNR through it.
constexpr double kBytesPerDb = 1.08;

// Whether candidate b serves the controller's goal better than a.
bool better_for_goal(const EncodeOptions& opt, const EncodeResult& a, const EncodeResult& b) {
  if (a.rate.reached != b.rate.reached) return b.rate.reached;
  if (a.rate.at_ceiling != b.rate.at_ceiling) return a.rate.at_ceiling;  // -q: the nominal PSNR delivered
  if (opt.target_size > 0) return b.rate.psnr > a.rate.psnr;
  if (!b.rate.reached) return b.rate.psnr > a.rate.psnr;  // neither reached: the closer one
  return b.bytes.size() < a.bytes.size();
}

// The input-as-base candidate's options: the controller's one level count, the base alone.
EncodeOptions input_base_options(const EncodeOptions& opt) {
  EncodeOptions o = opt;
  o.remesh.levels = 1;
  o.remesh.base_only = true;
  o.probe_cache = nullptr;
  return o;
}


// Coding the input directly costs its connectivity (about 2 bits per vertex) plus its
// positions: below this many bits per input vertex a pyramid wins without trying it.
constexpr double kInputBaseMinBits = 4;

// The input-as-base candidate (EncodeOptions::try_input_base): its controller, seeded with
// one encode at the chosen finest step. No screening by that encode alone: a file of
// chosen grid points on flat CAD faces jumps with the step (cheese at steps 1.84e-4 and
// 1.75e-4: 16,269 B at 74.85 dB and 15,969 B at 75.95 dB), and the inputs that get here
// (pyramids of kInputBaseMinBits per vertex and more) are small.
// `alt`: the input as base if already built, else null. `ready`: the candidate's
// controller result if already run (the same file it would give here).
bool try_input_base(const PreparedInput& in, const EncodeOptions& opt, const DistanceReference& reference,
                    PreparedInput* alt, EncodeResult* ready, EncodeResult* out, uint64_t* encoded_vertices,
                    std::string* error) {
  // Coding the input directly costs its connectivity (about 2 bits per vertex) plus its
  // positions (Draco at 54-60 dB on 1.6k-8.6k-vertex meshes: 9-13 bits per vertex): below
  // kInputBaseMinBits per input vertex the pyramid wins without trying, which keeps the
  // extra encode off large meshes, where the pyramid costs 1-3 bits per vertex.
  // A pyramid short of its goal (out of reach, or -q at its ceiling) is no reference: the
  // candidate may reach the goal, so it is always tried then.
  const bool short_of_goal = !out->rate.reached || out->rate.at_ceiling;
  if (!short_of_goal && 8.0 * double(out->bytes.size()) < kInputBaseMinBits * double(in.input().positions.size()))
    return true;
  // It has no refinement level: its finest level is the input, which must fit the vertex cap
  // the controller worked under.
  if (in.input().positions.size() > out->rate.vertex_cap) return true;
  PreparedInput built;
  if (!alt) {
    if (!input_as_base(in, &built, error)) return false;
    alt = &built;
  }
  const EncodeOptions o = input_base_options(opt);
  RateSeed seed;  // the screening's encode: a trial of the candidate's controller
  seed.levels = 1;
  seed.result = std::make_shared<EncodeResult>();
  EncodeResult& first = *seed.result;
  if (!encode_fixed(*alt, o, 1, out->step, &first, error)) return false;
  *encoded_vertices += first.remesh.levels.back().positions.size();
  if (opt.target_size == 0) first.psnr = reference.measure(first.remesh.levels.back()).psnr;  // a trial: measured
  EncodeResult cand;
  if (ready) {
    cand = std::move(*ready);
  } else {
    if (!run_rate_control(*alt, o, reference, &cand, error, 0, 0, &seed)) return false;
    *encoded_vertices += cand.rate.encoded_vertices;
  }
  if (opt.verbose)
    std::fprintf(stderr, "nmenc: rate: input as base: %zu bytes, %.2f dB (pyramid: %zu bytes, %.2f dB)\n",
                 cand.bytes.size(), cand.rate.psnr, out->bytes.size(), out->rate.psnr);
  if (!better_for_goal(opt, *out, cand)) return true;
  *out = std::move(cand);
  out->input_base = true;
  return true;
}


// The larger-base candidate (EncodeOptions::larger_base_factor). The simplifier stops where
// its guards do; a base `factor` times larger with one level fewer is often the smaller
// pyramid (fandisk, bunny70k, igea, rocker-arm: 11-27 %) and sometimes not (mannequin-devil
// +8 %). One encode at the chosen step screens it: only when its bytes, carried to the
// chosen file's PSNR at kBytesPerDb, are fewer does the controller run on it, and the
// better file for the goal is kept.
bool try_larger_base(const PreparedInput& in, const EncodeOptions& opt, const DistanceReference& reference,
                     uint64_t limit, EncodeResult* out, uint64_t* encoded_vertices, std::string* error) {
  const size_t L = out->remesh.levels.empty() ? 0 : out->remesh.levels.size() - 1;
  if (!(opt.larger_base_factor > 1) || !in.simplified || in.param_options.target_base_vertices > 0 ||
      opt.remesh.levels > 0 || L < 2 || out->input_base)
    return true;
  const double base = double(in.param->base().positions.size());
  const double target = std::round(opt.larger_base_factor * base);
  if (target >= 0.25 * double(in.input().positions.size())) return true;  // no pyramid left to speak of
  ParamOptions po = in.param_options;
  po.target_base_vertices = int(target);
  po.verbose = false;
  // Its simplification resumes from the first one's state (cheap); one that folds would be
  // simplified again from the full input, as costly as the first parameterization, and
  // keep more vertices than the target: no such base then. Of the nine corpus meshes only
  // horse's folds, and its candidate was screened out (7,110 bytes at 75.57 dB against
  // 7,275 at 75.94): the same files, a third less of horse's CPU.
  po.retry_folds = opt.larger_base_retries;
  PreparedInput alt;
  std::string why;
  const auto t0 = std::chrono::steady_clock::now();
  if (!reparameterized(in, po, &alt, &why)) {  // no such base: the chosen file stands
    if (opt.verbose)
      std::fprintf(stderr, "nmenc: rate: base of %.0f vertices (%.2f s): %s, not tried\n", target, seconds_since(t0),
                   why.c_str());
    return true;
  }
  const double param_seconds = seconds_since(t0);
  EncodeOptions o = opt;
  o.probe_cache = nullptr;  // the probes are the other base's
  RateSeed seed;  // the screening's encode: a trial of the candidate's controller
  seed.levels = int(L) - 1;
  seed.result = std::make_shared<EncodeResult>();
  EncodeResult& first = *seed.result;
  if (!encode_fixed(alt, o, int(L) - 1, out->step, &first, error)) return false;
  *encoded_vertices += first.remesh.levels.back().positions.size();
  const double psnr = first.psnr = reference.measure(first.remesh.levels.back()).psnr;
  const double carried = double(first.bytes.size()) * std::pow(kBytesPerDb, out->rate.psnr - psnr);
  if (opt.verbose)
    std::fprintf(stderr,
                 "nmenc: rate: base of %.0f vertices (%.2f s), %zu levels at the same step: %zu bytes, %.2f dB (%.2f s, %s)\n",
                 target, param_seconds, L - 1, first.bytes.size(), psnr, seconds_since(t0) - param_seconds,
                 carried < double(out->bytes.size()) ? "trying it" : "not tried");
  if (!(carried < double(out->bytes.size()))) return true;
  EncodeResult cand;
  // The chosen file is the rival when only bytes can decide between them (better_for_goal).
  const double rival = opt.rival_pruning && out->rate.reached && !out->rate.at_ceiling ? double(out->bytes.size()) : 0;
  if (!run_rate_control(alt, o, reference, &cand, error, limit, rival, &seed)) return false;
  *encoded_vertices += cand.rate.encoded_vertices;
  if (cand.rate.rival_won) return true;  // the model says it ends larger: the chosen file stands
  if (opt.verbose)
    std::fprintf(stderr, "nmenc: rate: larger base: %zu bytes, %.2f dB (base of %zu: %zu bytes, %.2f dB)\n",
                 cand.bytes.size(), cand.rate.psnr, size_t(base), out->bytes.size(), out->rate.psnr);
  if (!better_for_goal(opt, *out, cand)) return true;
  *out = std::move(cand);
  out->larger_base = true;
  return true;
}

// Bits per input vertex that coding a mesh as its own base costs at least: half the least
// of the 70 CGAL meshes that took the input as base at -q 60 (6.0, a paraboloid patch).
constexpr double kInputBaseFloorBits = 3;

// The rival bound (rate_control.h, kMinPyramidBitsPerVertex): on a small input the
// automatic vertex cap's floor lets the pyramid grow to hundreds of times the input's
// vertices (quint_tris, 12 vertices: 8 levels, 327k vertices, 38 s) where the input as its
// own base is a tenth of the bytes. One encode of the input as base at the goal's nominal
// step (finer than the step its controller lands on: the file is larger than the one it
// chooses) gives B bytes; no pyramid finest level above 8 B / kMinPyramidBitsPerVertex
// vertices can be smaller. Returns that vertex limit (0: no bound: the goal is a size, a
// PSNR beyond the probes', the levels or the cap are the user's, or the input is too large
// for the bound to be below the automatic cap, so it is not worth its encode); `alt`
// receives the input as base when it was built.
uint64_t input_base_bound(const PreparedInput& in, const EncodeOptions& opt, double diag, PreparedInput* alt,
                          bool* built, uint64_t* nominal_bytes, uint64_t* encoded_vertices, std::string* error) {
  *built = false;
  if (!opt.try_input_base || !opt.input_base_bound || opt.remesh.levels > 0 || opt.max_vertices > 0 ||
      opt.target_size > 0)
    return 0;
  const double P = opt.target_psnr > 0 ? opt.target_psnr : nominal_psnr(opt.quality);
  if (P > 100) return 0;  // beyond the probes' nominal PSNR the input as base may fall short too
  const uint64_t V = in.input().positions.size();
  if (in.param->base().positions.size() >= V) return 0;  // the pyramid's base is the input already
  const uint64_t cap = std::max<uint64_t>(4 * V, kMinVertexCap);
  if (double(V) * kInputBaseFloorBits / kMinPyramidBitsPerVertex >= double(cap)) return 0;
  const auto t0 = std::chrono::steady_clock::now();
  if (!input_as_base(in, alt, error)) return UINT64_MAX;
  *built = true;
  EncodeResult est;
  const double step = std::sqrt(12.0) * diag * std::pow(10.0, -P / 20.0);  // nominal P
  if (!encode_fixed(*alt, input_base_options(opt), 1, step, &est, error)) return UINT64_MAX;
  *encoded_vertices += V;
  *nominal_bytes = est.bytes.size();
  const double limit = 8.0 * double(est.bytes.size()) / kMinPyramidBitsPerVertex;
  if (opt.verbose)
    std::fprintf(stderr,
                 "nmenc: rate: input as base at nominal %.1f dB: %zu bytes (%.2f s): pyramids up to %.0f vertices\n", P,
                 est.bytes.size(), seconds_since(t0), limit);
  return limit >= double(cap) ? 0 : uint64_t(limit);
}

}  // namespace

void record_for_larger_base(const EncodeOptions& opt, PrepareOptions* popt) {
  if (opt.larger_base_factor > 1 && popt->param.target_base_vertices == 0 && opt.remesh.levels == 0 &&
      !opt.explicit_steps && (!opt.fixed_quality || opt.target_psnr > 0 || opt.target_size > 0)) {
    popt->param.checkpoints = std::make_shared<SimplifyCheckpoints>();
    popt->param.checkpoints->min_target_ratio = opt.larger_base_factor;
  }
}

bool encode_mesh(const PreparedInput& in, const EncodeOptions& opt, EncodeResult* out, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  // Of the simplification's states only the one the larger base resumes from is worth its
  // memory through the search (the options are shared: the states are not const).
  if (SimplifyCheckpoints* cp = in.param_options.checkpoints.get())
    cp->keep_for(size_t(std::round(opt.larger_base_factor * double(in.param->base().positions.size()))));
  const double diag = bounding_box(in.input().positions).diagonal();
  // The input side of every measurement (samples; the BVH is the remesher's) is prepared once.
  std::unique_ptr<DistanceReference> reference;
  const bool controlled = !opt.explicit_steps && (!opt.fixed_quality || opt.target_psnr > 0 || opt.target_size > 0);
  if (controlled || opt.level_errors)
    reference = std::make_unique<DistanceReference>(in.input(), in.bvh,
                                                    distance_options(opt.distance_samples, opt.level_errors));
  if (controlled) {
    PreparedInput alt;
    bool built = false;
    uint64_t work = 0;
    uint64_t nominal = 0;
    const uint64_t limit = input_base_bound(in, opt, diag, &alt, &built, &nominal, &work, error);
    if (limit == UINT64_MAX) return false;
    const Mesh& base = in.param->base();
    EdgeTable edges;
    if (limit) build_edge_table(base, edges);
    if (limit && finest_vertices(base.positions.size(), edges.num_edges(), base.triangles.size(), 1) > limit) {
      // Not even one level can beat the input as base: no pyramid (it needs a base of
      // thousands of vertices whose input codes in a few hundred bytes; not met in the sweep).
      if (!run_rate_control(alt, input_base_options(opt), *reference, out, error)) return false;
      out->input_base = true;
      work += out->rate.encoded_vertices;
    } else {
      // Where the input as base is built (small inputs), its file at the nominal step is the
      // rival the pyramid's search stops at: it is above the file its controller chooses (a
      // finer step than it lands on; perf5's measurements, and checked below), and a pyramid
      // of more than kInputBaseMinBits per input vertex is one try_input_base compares it with.
      const double V = double(in.input().positions.size());
      const double rival = built && opt.rival_pruning ? std::max(double(nominal), kInputBaseMinBits / 8 * V) : 0;
      if (!run_rate_control(in, opt, *reference, out, error, limit, rival)) return false;
      work += out->rate.encoded_vertices;
      EncodeResult cand;
      bool have_cand = false;
      if (out->rate.rival_won) {
        // The input as base wins if it reaches the goal off its ceiling (then only bytes
        // decide, better_for_goal) below the pyramid's least bytes; else (not met so far)
        // the pyramid's whole search runs after all and the candidates compare as usual.
        if (!run_rate_control(alt, input_base_options(opt), *reference, &cand, error)) return false;
        work += cand.rate.encoded_vertices;
        have_cand = true;
        if (cand.rate.reached && !cand.rate.at_ceiling && double(cand.bytes.size()) < out->rate.rival_bound) {
          if (opt.verbose)
            std::fprintf(stderr, "nmenc: rate: input as base: %zu bytes, %.2f dB (the pyramid's search stopped)\n",
                         cand.bytes.size(), cand.rate.psnr);
          *out = std::move(cand);
          out->input_base = true;
        } else {
          if (!run_rate_control(in, opt, *reference, out, error, limit)) return false;
          work += out->rate.encoded_vertices;
        }
      }
      if (!out->input_base && opt.try_input_base && opt.remesh.levels == 0 &&
          !try_input_base(in, opt, *reference, built ? &alt : nullptr, have_cand ? &cand : nullptr, out, &work, error))
        return false;
      // After the input as base: where that wins (spot) a pyramid is not worth a second base.
      if (!try_larger_base(in, opt, *reference, limit, out, &work, error)) return false;
    }
    out->encoded_vertices = work;
  } else {
    const int L = opt.remesh.levels > 0
                      ? opt.remesh.levels
                      : auto_levels(in.param->base().triangles.size(), in.input().triangles.size());
    if (!encode_fixed(in, opt, L, step_for_quality(opt.quality, diag), out, error)) return false;
  }

  // Per-level figures.
  out->levels.clear();
  uint64_t cumulative = out->stream.header_bytes;
  for (size_t l = 0; l < out->remesh.levels.size(); ++l) {
    EncodeLevelStats s;
    s.level = static_cast<int>(l);
    s.vertices = out->remesh.levels[l].positions.size();
    s.triangles = out->remesh.levels[l].triangles.size();
    if (l) {
      s.non_normal = out->remesh.stats[l - 1].non_normal;
      s.curve_predictor = out->remesh.pyramid.levels[l - 1].params.curve;
      s.seconds = out->remesh.stats[l - 1].seconds;
    }
    if (l < out->stream.levels.size()) s.bytes = out->stream.levels[l].bytes;
    cumulative += s.bytes;
    s.cumulative_bytes = cumulative;
    if (opt.level_errors) {
      const DistanceReport r = reference->measure(out->remesh.levels[l]);
      s.rms = r.rms;
      s.hausdorff = r.hausdorff;
      s.psnr = r.psnr;
    }
    out->levels.push_back(s);
  }
  if (opt.level_errors && !out->levels.empty()) out->psnr = out->levels.back().psnr;
  out->seconds = seconds_since(t0);
  return true;
}

}  // namespace nmsh
