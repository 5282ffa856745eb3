// The encoder: prepared input -> remeshed, quantized (closed loop) pyramid -> .nmsh bytes.
// What the user asks for is one of three goals (-q, a target PSNR, a target size); the
// rate controller (codec/encode/rate_control.h) turns it into a level count and a
// quantization step. Experts may fix the steps instead.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/encode/pipeline.h"
#include "codec/encode/rate_control.h"
#include "codec/encode/stream_writer.h"
#include "codec/remesh/remesher.h"

namespace nmsh {

struct EncodeOptions {
  RemeshOptions remesh;       // method, levels (0: the controller chooses), aperture; steps are
  bool explicit_steps = false;  // set by the controller unless explicit_steps (remesh.step used as given)
  double quality = 75;        // 0..100: nominal PSNR nominal_psnr(quality), delivered by the controller
  // Fixed mapping, no controller: auto_levels() levels (or remesh.levels) and the step
  // step_for_quality(quality): one encode. The benchmark's oracle grid uses it.
  bool fixed_quality = false;
  double coarse_step_ratio = 0.7;  // step of level l = finest step * ratio^(L - l)
  // VNM on the finest N levels only, INM below (0: every level, as in the paper).
  // Horse, 70 / 78 dB: every level 1.17 / 2.60 bits per vertex, finest only 1.11 / 2.28.
  int vnm_levels = 1;
  double target_psnr = 0;     // > 0: the smallest file reaching this PSNR (dB)
  uint64_t target_size = 0;   // > 0: the highest-PSNR file within this many bytes
  uint64_t max_vertices = 0;  // finest level at most this many vertices (0: automatic, see rate_control.h)
  size_t distance_samples = 200000;  // for the controller's measurements and per-level stats
  bool level_errors = false;  // measure every level against the input (stats)
  int format_version = 7;     // 6, 5, 4, 3, 2, 1: for old decoders (1 forces the midpoint predictor; before 7 no curve predictor)
  bool verbose = false;
  RateProbeCache* probe_cache = nullptr;  // optional: reuse ceiling probes across runs (not owned)
  // Controlled encodes with an automatic level count also try the input itself as the base
  // mesh (no refinement level: the quantized input itself) and keep it when it is the smaller file for the
  // goal: a small or faceted input resamples badly at high rates, and coded directly it
  // costs about what a single-rate codec pays (encoder.cpp, input_as_base).
  bool try_input_base = true;
  // With try_input_base on a small input: no pyramid larger than the input as base can
  // beat is tried (encoder.cpp, input_base_bound). Off: the whole search (tests compare).
  bool input_base_bound = true;
  // Candidates that cannot win stop early (rate_control.h, kRivalBytesPerDb): where the
  // input as base is built for the bound above, the pyramid's search stops once the model
  // says it ends larger than that file; the larger-base search stops likewise against the
  // pyramid's file. Off: each candidate's whole search (tests compare).
  bool rival_pruning = true;
  // -q: the larger-base and input-as-base screenings' encode at the chosen step is the
  // candidate's choice when it lands in the window of its PSNR search at that level count
  // (rate_control.h, RateSeed): the search encodes nothing more there. Off: the search's own
  // trials (tests compare).
  bool reuse_screening = true;
  // With such a seed at the controller's first probe's level count, the probe is one level
  // fewer and the seed's level count gets an estimated ceiling (rate_control.cpp,
  // seeded_probe), probed only if the seed does not land. Off: the usual probe (tests compare).
  bool probe_below_seed = true;
  // Controlled encodes with an automatic level count and base size also try a base this many
  // times larger, one level fewer, and keep the smaller file for the goal (encoder.cpp,
  // try_larger_base): the simplifier stops where its guards do, and a coarser base is not
  // always the cheaper pyramid (fandisk 1,905 -> 1,382 bytes at 2.5x). <= 1: off.
  double larger_base_factor = 2.5;
  // Whether the larger base's parameterization may simplify again around a fold (from the
  // full input, ParamOptions::retry_folds). Off: a larger base that folds is not tried.
  bool larger_base_retries = false;
};

struct EncodeLevelStats {
  int level = 0;
  size_t vertices = 0, triangles = 0, non_normal = 0;
  bool curve_predictor = false;  // format version 7: the level predicts its curves' vertices by their chains
  uint64_t bytes = 0;                 // this level's chunk
  uint64_t cumulative_bytes = 0;      // header + chunks up to this level
  double rms = -1, hausdorff = -1, psnr = -1;  // vs the input (fractions of its diagonal); -1 if not measured
  double seconds = 0;                 // remesh time of the level
};

struct EncodeResult {
  std::vector<uint8_t> bytes;
  RemeshResult remesh;
  StreamStats stream;
  std::vector<EncodeLevelStats> levels;
  double step = 0;         // finest-level quantization step (model units)
  double psnr = -1;        // finest level vs input, when measured
  RateReport rate;         // what the controller tried and chose (empty under fixed steps)
  bool input_base = false; // the base mesh is the input itself (try_input_base won)
  bool larger_base = false; // the base is the larger candidate's (try_larger_base won)
  // Finest-level vertices of every encode the controller and the input-as-base candidate
  // ran (the work done; rate.encoded_vertices counts the chosen candidate's alone).
  uint64_t encoded_vertices = 0;
  double seconds = 0;
};

// Quantization step for a quality in [0, 100] under the fixed mapping: q maps linearly to
// a nominal PSNR of 40..100 dB, and the step to the uniform-quantizer noise of that PSNR.
double step_for_quality(double quality, double diag);

// One encode at `levels` levels with finest step `step` (coarser levels get finer steps,
// coarse_step_ratio); opt's goal fields are ignored.
bool encode_fixed(const PreparedInput& in, const EncodeOptions& opt, int levels, double step, EncodeResult* out,
                  std::string* error);

// Sets popt to keep the simplification's round-start states when opt may try the larger
// base (EncodeOptions::larger_base_factor): its simplification then resumes from them
// instead of starting over (maps_simplify.h, SimplifyCheckpoints; the same base).
void record_for_larger_base(const EncodeOptions& opt, PrepareOptions* popt);

// The whole encode: the controller's choice for opt's goal (or the fixed mapping / explicit
// steps), then per-level figures. A goal out of reach is not an error: out->rate.reached
// is false and out holds the closest file (the highest PSNR, or the smallest size).
bool encode_mesh(const PreparedInput& in, const EncodeOptions& opt, EncodeResult* out, std::string* error);

}  // namespace nmsh
