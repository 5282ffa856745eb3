// Rate control: the one controller behind nmenc's -q, --target-psnr and --target-size.
//
// It chooses the level count together with the finest quantization step:
//   1. Ceiling probes. The remesh error of L levels caps the PSNR whatever the step, so the
//      controller first encodes at a very fine step ("probe") at the level count whose finest
//      level is about the input's vertex count (at most kProbeStartVertices), and measures
//      every level of that pyramid: level k of an L-level probe is a k-level stream at a
//      still finer step, so one probe bounds the ceiling of every k <= L from below (only
//      the k not probed themselves are measured). It probes more levels while the target
//      needs more and the ceiling still rises (it stops when a level gains nothing: the
//      remesh is the limit, e.g. a broken one). The most levels under the vertex cap are
//      not probed when the last gain says their ceiling clears the target by the margin:
//      that level count is the choice either way, the estimate feeds the step model, and
//      if no trial lands the probe is taken after all.
//   2. Level count: the fewest levels whose ceiling clears the target by kLevelMargin dB
//      (below that the step has to be very fine and the file is larger than with one more
//      level), within the vertex cap; none: the level count with the highest ceiling.
//   3. Step: estimated from a model (remesh MSE + quantizer MSE, the quantizer's PSNR
//      rising kModelSlope dB per nominal dB), then corrected by measured trials (model
//      recalibrated on the nearest trial, regula falsi once the target is bracketed).
// The encoder is closed loop: the pierce points of level l+1 depend on the quantized level
// l, so the step changes the remesh and every trial is a remesh. What trials share is the
// parameterization, the BVH over the input and the distance reference (its samples and
// BVH), all built once. Trials measure RMS only (DistanceOptions::vertex_max off, unless
// per-level figures are asked for): the PSNR is the same number at about half the queries.
//
// Goals. Quality q: nominal PSNR 40 + 0.6 q dB, delivered within kQualityTolerance, or
// the ceiling setting when the mesh cannot reach it (the same file for every q above the
// ceiling, so raising q never adds bytes for nothing). Target PSNR: the smallest file at or
// above it (aiming within kPsnrOvershoot). Target size: the highest-PSNR file
// within the size.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace nmsh {

struct PreparedInput;
struct EncodeOptions;
struct EncodeResult;
class DistanceReference;

enum class RateGoal { Quality, Psnr, Size };
const char* rate_goal_name(RateGoal g);

constexpr double kLevelMargin = 6.0;        // dB a level's ceiling must clear the target by
constexpr double kModelSlope = 0.78;        // quantizer PSNR per nominal dB (igea, spot, fandisk)
constexpr double kQualityTolerance = 0.5;   // -q: accepted within +-this of the nominal PSNR
constexpr double kPsnrOvershoot = 1.0;      // --target-psnr: accepted up to this above the target
                                            // (PSNR against step is noisy by ~0.5 dB: fandisk)
constexpr double kCeilingBackoff = 0.5;     // -q above the ceiling aims this far below it
constexpr uint64_t kProbeStartVertices = 250000;  // first probe's finest level at most this
// Automatic vertex cap: max(4 x input vertices, this). Pyramids far finer than a small input
// do win: at -q 60 fandisk (6.5k vertices) needs 6 levels (~200k vertices: 3,339 bytes against
// 6,645 as its own base), anchor_dense (3.8k) more than 121k, lion (7.5k) 5 levels; a floor of
// 65,536 lost them (it saved up to 8x CPU where the input as base won: spot -q 80 21.4 -> 2.3 s).
constexpr uint64_t kMinVertexCap = uint64_t(1) << 19;
// A pyramid costs at least this many bits per finest-level vertex: half the least that any
// automatic pyramid that won spent (fandisk, --target-psnr 70: 0.103; -q 60: 0.176; 68
// pyramids of the 138-mesh CGAL sweep at -q 60: 0.176 and up). With a rival file (the input
// as its own base) of B bytes, level counts whose finest level has more than 8 B / this
// vertices cannot give a smaller file and are not tried (encoder.cpp, input_base_bound).
constexpr double kMinPyramidBitsPerVertex = 0.05;
// A rival file of R bytes (rival_bytes: the input as its own base, or the pyramid a
// larger-base candidate competes with) stops the PSNR search at a level count once the
// controller's own monotone model says every file it can still choose there is larger:
// at one level count a finer step gives a higher PSNR and a larger file (search_psnr's
// bracketing rests on it), so a trial at or below the lowest PSNR the choice can have
// bounds the bytes from below; a trial above it bounds them after shrinking by at most
// this factor per dB. The trials' steepest: 1.25 per dB (cow, 5 levels, 76.5 -> 76.1 dB),
// elk 1.15, knot1 1.19; the step model's own about 1.13 (kModelSlope, bytes ~ step^-0.8).
constexpr double kRivalBytesPerDb = 1.5;

// Nominal PSNR of quality q (0..100): 40 + 0.6 q dB.
double nominal_psnr(double quality);

struct RateTrial {
  int levels = 0;
  double step = 0;        // finest-level step, model units
  uint64_t bytes = 0;
  double psnr = -1;       // finest level vs the input; -1: not measured (size trials)
  bool probe = false;     // a ceiling probe
  bool cached = false;    // not encoded again: a probe from a RateProbeCache, the caller's RateSeed, or
                          // the last probe taken again as a search's trial at the probe step
};

// -q's choice between two measured trials, `t` against the kept `kept`, aiming at `aim`: a
// trial within kQualityTolerance of the aim, nearest it; else one above the window (the quality
// asked for, and more), nearest it; else the nearest below. A landed trial is only replaced by
// another that lands, and a trial with no more bytes and a higher PSNR is always preferred to
// the other (on a small mesh PSNR is not monotone in the step: 218 bytes at 78.9 dB must win
// over 219 bytes at 73.4 dB for a 76 dB aim, though 73.4 is the nearer).
bool quality_prefers(const RateTrial& t, const RateTrial& kept, double aim);

// A file the caller already encoded (and measured) with the controller's own options, at
// `levels` levels: the larger-base and input-as-base screenings encode one at the chosen
// pyramid's step before they run the controller. Quality goals (-q): when the PSNR search
// runs at that level count and the file lands in its window, it is the search's choice and
// nothing more is encoded there; a file outside the window is not used, so the search is the
// one it would be without it (EncodeOptions::reuse_screening). A target PSNR's search is
// unchanged: it asks for the smallest file reaching the target, and aims low in its window.
struct RateSeed {
  int levels = 0;
  std::shared_ptr<EncodeResult> result;  // psnr measured
};

// Ceiling probes of one prepared input, kept across controller runs: a sweep of targets
// over one mesh (nmbench) probes each level count once. Valid only for the same input and
// the same options apart from the goal (method, format, vertex cap, samples).
struct RateProbeCache {
  struct Probe {
    RateTrial trial;
    std::shared_ptr<EncodeResult> result;
    std::map<int, double> lower;  // PSNR of each shorter prefix of the probe
  };
  std::map<int, Probe> probes;
};

struct RateReport {
  RateGoal goal = RateGoal::Quality;
  double target = 0;        // dB (nominal for quality) or bytes
  double aimed_psnr = 0;    // quality: the PSNR aimed at (nominal, or below the ceiling)
  bool reached = true;      // false: the goal is out of reach and the result is the closest file
  bool at_ceiling = false;  // quality: the nominal PSNR is above what the mesh reaches
  double ceiling_psnr = -1; // highest PSNR measured, and the setting that gave it
  int ceiling_levels = 0;
  double ceiling_step = 0;
  int level_cap = 0;        // most levels under the vertex cap (and the rival limit)
  uint64_t vertex_cap = 0;
  uint64_t rival_vertex_limit = 0;  // finest vertices no level count exceeds (0: none), from a rival file
  bool rival_won = false;   // the search stopped: by the model no file it could choose beats rival_bytes ...
  double rival_bound = 0;   // ... as none has fewer bytes than this
  int levels = 0;           // chosen
  double step = 0;
  double psnr = -1;
  std::vector<RateTrial> trials;  // in order; probes first
  uint64_t encoded_vertices = 0;  // finest-level vertices of the trials encoded (the work done)
  std::string message;      // why the goal is out of reach (one line), empty if reached
};

// Finest-level vertex count of an L-level pyramid over a base with these counts.
uint64_t finest_vertices(uint64_t base_vertices, uint64_t base_edges, uint64_t base_triangles, int levels);

// Runs the controller for opt's goal (target_psnr > 0, target_size > 0, else quality).
// opt.remesh.levels > 0 fixes the level count. rival_vertex_limit > 0 (automatic levels):
// no level count whose finest level has more vertices is tried, as it cannot beat a rival
// file (see kMinPyramidBitsPerVertex); at least one level must fit it. rival_bytes > 0 (PSNR
// and quality goals): the search stops once no file it could choose is smaller than this
// (kRivalBytesPerDb), with out->rate.rival_won set (out then holds the best file so far, not
// the search's choice). seed (quality goals): a trial already encoded (RateSeed).
// False only on a failed encode.
bool run_rate_control(const PreparedInput& in, const EncodeOptions& opt, const DistanceReference& reference,
                      EncodeResult* out, std::string* error, uint64_t rival_vertex_limit = 0,
                      double rival_bytes = 0, const RateSeed* seed = nullptr);

}  // namespace nmsh
