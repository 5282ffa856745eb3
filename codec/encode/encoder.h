// The encoder: prepared input -> remeshed, quantized (closed loop) pyramid -> .nmsh bytes.
// Quality is one knob (-q 0..100, as in cwebp), or a target PSNR / size found by search,
// or expert overrides of the remesher's steps.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/encode/pipeline.h"
#include "codec/encode/stream_writer.h"
#include "codec/remesh/remesher.h"

namespace nmsh {

struct EncodeOptions {
  RemeshOptions remesh;       // method, levels, aperture; steps are set from quality unless
  bool explicit_steps = false;  // explicit_steps (remesh.step / level_steps used as given)
  double quality = 75;        // 0..100
  double coarse_step_ratio = 0.7;  // step of level l = finest step * ratio^(L - l)
  // VNM on the finest N levels only, INM below (0: every level, as in the paper).
  // Horse, 70 / 78 dB: every level 1.17 / 2.60 bits per vertex, finest only 1.11 / 2.28.
  int vnm_levels = 1;
  double target_psnr = 0;     // > 0: search the step that reaches this PSNR (dB)
  uint64_t target_size = 0;   // > 0: search the finest quality within this many bytes
  size_t distance_samples = 200000;  // for target searches and per-level stats
  bool level_errors = false;  // measure every level against the input (stats)
  int format_version = 2;     // 1: for old decoders (forces the midpoint predictor)
  bool verbose = false;
};

struct EncodeLevelStats {
  int level = 0;
  size_t vertices = 0, triangles = 0, non_normal = 0;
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
  int searches = 0;        // encodes run by a target search
  double seconds = 0;
};

// Quantization step for a quality in [0, 100]: q maps linearly to a nominal PSNR of
// 40..100 dB, and the step to the uniform-quantizer noise of that PSNR.
double step_for_quality(double quality, double diag);

bool encode_mesh(const PreparedInput& in, const EncodeOptions& opt, EncodeResult* out, std::string* error);

}  // namespace nmsh
