#include "codec/encode/rate_control.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include "codec/encode/encoder.h"
#include "codec/geometry/distance.h"
#include "codec/mesh/topology.h"

namespace nmsh {

const char* rate_goal_name(RateGoal g) {
  switch (g) {
    case RateGoal::Quality: return "quality";
    case RateGoal::Psnr: return "psnr";
    case RateGoal::Size: return "size";
  }
  return "?";
}

double nominal_psnr(double quality) { return 40.0 + 0.6 * std::fmin(100.0, std::fmax(0.0, quality)); }

uint64_t finest_vertices(uint64_t V, uint64_t E, uint64_t F, int levels) {
  const uint64_t kBig = uint64_t(1) << 60;
  for (int l = 0; l < levels && V < kBig; ++l) {
    V += E;
    E = 2 * E + 3 * F;
    F *= 4;
  }
  return std::min(V, kBig);
}

bool quality_prefers(const RateTrial& t, const RateTrial& kept, double aim) {
  const auto window = [&](double psnr) { return std::fabs(psnr - aim) <= kQualityTolerance ? 0 : psnr > aim ? 1 : 2; };
  const int wt = window(t.psnr), wk = window(kept.psnr);
  if (wk == 0 && wt != 0) return false;
  if (t.bytes <= kept.bytes && t.psnr > kept.psnr) return true;
  if (kept.bytes <= t.bytes && kept.psnr >= t.psnr) return false;
  if (wt != wk) return wt < wk;
  return std::fabs(t.psnr - aim) < std::fabs(kept.psnr - aim);
}

namespace {

// Nominal PSNR of a step (the uniform quantizer's noise, as step_for_quality) and back.
double nominal_of_step(double step, double diag) { return 20.0 * std::log10(std::sqrt(12.0) * diag / step); }
double step_of_nominal(double psnr, double diag) { return std::sqrt(12.0) * diag * std::pow(10.0, -psnr / 20.0); }
double mse_of(double psnr) { return std::pow(10.0, -psnr / 10.0); }  // relative to diag^2
double psnr_of(double mse) { return -10.0 * std::log10(mse); }

constexpr double kProbeNominal = 100;   // ceiling probes: step of a nominal 100 dB
constexpr double kCoarsestNominal = 30; // no step coarser than a nominal 30 dB
constexpr double kPriorA = 71;          // quantizer PSNR at a nominal 64 dB (igea 74, spot 68, fandisk 72)
constexpr int kMaxTrials = 14;          // whole search, probes included
constexpr int kMaxStepTrials = 5;       // per level count and goal
constexpr double kGainSlack = 1.2;      // the next level's ceiling gain: about the last's / this

using ResultPtr = std::shared_ptr<EncodeResult>;

class Controller {
 public:
  Controller(const PreparedInput& in, const EncodeOptions& opt, const DistanceReference& ref, uint64_t rival_limit,
             double rival_bytes, const RateSeed* seed)
      : in_(in), opt_(opt), ref_(ref), diag_(ref.diagonal()), rival_limit_(rival_limit), rival_bytes_(rival_bytes),
        seed_(seed && seed->result && seed->result->psnr >= 0 ? seed : nullptr) {}

  bool run(EncodeResult* out, std::string* error);

 private:
  const PreparedInput& in_;
  const EncodeOptions& opt_;
  const DistanceReference& ref_;
  const double diag_;
  const uint64_t rival_limit_;  // finest vertices beyond which a rival file wins (0: none)
  const double rival_bytes_;    // a rival file's bytes the search stops at (0: none)
  const RateSeed* seed_;        // a trial the caller encoded (null: none), taken once
  RateReport rep_;
  int min_levels_ = 1, max_levels_ = 1;
  std::map<int, double> ceiling_;  // PSNR of a probe at L levels
  std::map<int, double> lower_;    // lower bounds on the ceiling of L from longer probes' levels
  std::map<int, double> prefix_psnr_;  // the last probe's shorter prefixes (with a probe cache)
  // Prefixes of a probe not measured yet (without a probe cache): a prefix's PSNR is
  // measured when a decision needs it, and a choice of level count that only asks whether
  // it clears a threshold is first tried on its upper bound (one direction of the
  // measurement): the decisions and numbers are those of measuring every prefix at once.
  struct Pending {
    ResultPtr result;    // the probe; the prefix is its level `level`
    double upper = -1;   // psnr_upper_bound of the prefix; -1: not yet
  };
  std::map<int, Pending> pending_;
  std::set<int> failed_;           // level counts whose remesh failed
  std::vector<uint64_t> finest_;   // finest-level vertices of L levels, L = 0..11
  std::string last_error_;
  int encodes_ = 0;  // trials encoded by this run (cached probes not counted)
  // Kept results: the goal's best so far and the fallback when the goal is out of reach
  // (highest PSNR; for size goals the smallest file).
  ResultPtr best_, fallback_;
  RateTrial best_t_, fallback_t_;
  double aim_ = 0;  // quality: the PSNR aimed at
  // The last ceiling probe (at the probe step): a search whose aim is at or above the
  // ceiling asks for that very encode again, and gets it without encoding.
  int probe_levels_ = -1;
  ResultPtr probe_result_;
  int est_level_ = 0;        // a level count chosen without its probe (0: none) ...
  double est_ceiling_ = -1;  // ... and its estimated ceiling

  // L's ceiling (or a lower bound on it) is known or pending.
  bool bounded(int L) const { return ceiling_.count(L) || lower_.count(L) || pending_.count(L); }
  // bound(L) >= threshold, measuring L's pending prefix only if its upper bound clears it.
  bool clears(int L, double threshold) {
    if (auto it = pending_.find(L); it != pending_.end()) {
      double known = -1;
      if (auto c = ceiling_.find(L); c != ceiling_.end()) known = c->second;
      if (auto c = lower_.find(L); c != lower_.end()) known = std::max(known, c->second);
      if (known >= threshold) return true;
      Pending& p = it->second;
      if (p.upper < 0) {
        // Measured only as far as needed to tell whether it clears this threshold: a
        // bound that stops early is still a bound (above the full one), so a later
        // question with another threshold gets the same answer, at worst by measuring.
        bool early = false;
        p.upper = ref_.psnr_upper_bound(p.result->remesh.levels[L], threshold, &early);
        if (opt_.verbose)
          std::fprintf(stderr, "nmenc: rate: %d levels: ceiling %s %.2f dB (one direction measured%s)\n", L,
                       early ? "below" : "at most", early ? threshold : p.upper, early ? ", in part" : "");
      }
      if (p.upper < threshold) return false;
    }
    return bound(L) >= threshold;
  }
  double bound(int L) {
    if (auto it = pending_.find(L); it != pending_.end()) {
      const double psnr = ref_.measure(it->second.result->remesh.levels[L]).psnr;
      lower_[L] = std::max(lower_.count(L) ? lower_[L] : -1.0, psnr);
      pending_.erase(it);
    }
    double b = -1;
    if (auto it = ceiling_.find(L); it != ceiling_.end()) b = std::max(b, it->second);
    if (auto it = lower_.find(L); it != lower_.end()) b = std::max(b, it->second);
    return b;
  }
  // L's ceiling for the step model: its bound, else the estimate of a level count not probed.
  double model_ceiling(int L) { return bound(L) >= 0 ? bound(L) : L == est_level_ ? est_ceiling_ : -1; }
  bool finish(int L, double P);
  bool limits(std::string* error);
  int start_level() const;
  ResultPtr trial(int L, double step, bool probe, bool measure);
  ResultPtr reuse_probe(int L);
  void take_cached(int L, const ResultPtr& r, const char* what);
  bool take_seed(int L, double lo, double hi);
  void offer(const RateTrial& t, const ResultPtr& r);
  bool probe(int L);
  bool seeded_probe(int top, double P);
  int choose_levels(double psnr);
  int best_ceiling_level();
  void search_psnr(int L, double aim, double lo, double hi);
  double least_choosable_bytes(const std::vector<std::pair<double, double>>& pts, double aim) const;
  bool search_size(int L, uint64_t budget);
  bool psnr_goal(std::string* error);
  bool size_goal(std::string* error);
};

bool Controller::limits(std::string* error) {
  const Mesh& base = in_.param->base();
  EdgeTable edges;
  build_edge_table(base, edges);
  const uint64_t V = base.positions.size(), E = edges.num_edges(), F = base.triangles.size();
  for (int l = 0; l < 12; ++l) finest_.push_back(finest_vertices(V, E, F, l));
  const uint64_t in_v = in_.mesh.positions.size();
  // The automatic cap always allows one level (a high-genus base that kept every input vertex
  // has more than 4 x its vertices at level 1).
  rep_.vertex_cap = opt_.max_vertices > 0 ? opt_.max_vertices
                                          : std::max({4 * in_v, kMinVertexCap, finest_vertices(V, E, F, 1)});
  uint64_t limit = std::min<uint64_t>(rep_.vertex_cap, 1u << 28);
  if (rival_limit_ > 0 && opt_.remesh.levels == 0) {
    rep_.rival_vertex_limit = rival_limit_;
    limit = std::min(limit, rival_limit_);
  }
  int cap = 0;
  for (int L = 1; L <= 10 && finest_vertices(V, E, F, L) <= limit; ++L) cap = L;
  rep_.level_cap = cap;
  if (opt_.remesh.levels > 0) {
    // The input as base (RemeshOptions::base_only) has no refinement level whatever L says.
    if (opt_.max_vertices > 0 && opt_.remesh.levels > cap && !opt_.remesh.base_only) {
      *error = "--levels " + std::to_string(opt_.remesh.levels) + " gives " +
               std::to_string(finest_vertices(V, E, F, opt_.remesh.levels)) + " vertices, above --max-vertices " +
               std::to_string(opt_.max_vertices);
      return false;
    }
    min_levels_ = max_levels_ = opt_.remesh.levels;
    return true;
  }
  if (cap < 1 && rival_limit_ > 0 && rival_limit_ < rep_.vertex_cap) {
    *error = "no level count fits the rival file's vertex limit";  // encode_mesh checks one level fits first
    return false;
  }
  if (cap < 1) {
    *error = "--max-vertices " + std::to_string(rep_.vertex_cap) + " is below the " +
             std::to_string(finest_vertices(V, E, F, 1)) + " vertices of one level over this base mesh";
    return false;
  }
  min_levels_ = 1;
  max_levels_ = cap;
  return true;
}

ResultPtr Controller::trial(int L, double step, bool probe, bool measure) {
  if (failed_.count(L) || encodes_ >= kMaxTrials) return nullptr;
  ++encodes_;
  auto r = std::make_shared<EncodeResult>();
  std::string err;
  if (!encode_fixed(in_, opt_, L, step, r.get(), &err)) {
    failed_.insert(L);
    last_error_ = err;
    if (opt_.verbose) std::fprintf(stderr, "nmenc: rate: %d levels failed: %s\n", L, err.c_str());
    return nullptr;
  }
  rep_.encoded_vertices += r->remesh.levels.back().positions.size();
  RateTrial t;
  t.levels = L;
  t.step = r->step;
  t.bytes = r->bytes.size();
  t.probe = probe;
  if (measure) t.psnr = r->psnr = ref_.measure(r->remesh.levels.back()).psnr;
  if (probe) {
    ceiling_[L] = t.psnr;
    // Level k of this pyramid is a k-level stream at a finer step than any trial would use.
    // A level count already bounded (probed, or a prefix of an earlier probe): measuring
    // it again would only repeat it (hundredths of a dB apart) at a quarter of this cost.
    prefix_psnr_.clear();
    for (int k = 1; k < L; ++k) {
      if (bounded(k)) continue;
      if (!opt_.probe_cache) {
        pending_[k] = Pending{r, -1};
        continue;
      }
      prefix_psnr_[k] = ref_.measure(r->remesh.levels[k]).psnr;
      lower_[k] = std::max(bound(k), prefix_psnr_[k]);
    }
  }
  rep_.trials.push_back(t);
  if (opt_.verbose) {
    char p[32] = "PSNR not measured";
    if (t.psnr >= 0) std::snprintf(p, sizeof p, "%.2f dB", t.psnr);
    std::fprintf(stderr, "nmenc: rate: trial %zu%s: %d levels, step %.3g (nominal %.1f dB): %llu bytes, %s\n",
                 rep_.trials.size(), probe ? " (ceiling probe)" : "", L, t.step, nominal_of_step(t.step, diag_),
                 static_cast<unsigned long long>(t.bytes), p);
  }
  offer(t, r);
  return r;
}

// The last probe at L again, as a trial of the search (the finest step a search tries is
// the probe's): recorded and offered like an encode, neither encoded nor counted.
ResultPtr Controller::reuse_probe(int L) {
  take_cached(L, probe_result_, "the ceiling probe again, not encoded");
  return probe_result_;
}

// An encode made elsewhere (`what`), recorded and offered as trial() records its own
// encodes (RateTrial::cached: not encoded again, not counted as work).
void Controller::take_cached(int L, const ResultPtr& r, const char* what) {
  RateTrial t;
  t.levels = L;
  t.step = r->step;
  t.bytes = r->bytes.size();
  t.psnr = r->psnr;
  t.cached = true;
  rep_.trials.push_back(t);
  if (opt_.verbose)
    std::fprintf(stderr, "nmenc: rate: trial %zu (%s): %d levels, step %.3g (nominal %.1f dB): %llu bytes, %.2f dB\n",
                 rep_.trials.size(), what, L, t.step, nominal_of_step(t.step, diag_),
                 static_cast<unsigned long long>(t.bytes), t.psnr);
  offer(t, r);
}

void Controller::offer(const RateTrial& t, const ResultPtr& r) {
  auto take = [&](ResultPtr* slot, RateTrial* st) {
    *slot = r;
    *st = t;
  };
  switch (rep_.goal) {
    case RateGoal::Quality:
      if (!t.probe && t.psnr >= 0 && (!best_ || quality_prefers(t, best_t_, aim_))) take(&best_, &best_t_);
      if (t.psnr >= 0 && (!fallback_ || t.psnr > fallback_t_.psnr)) take(&fallback_, &fallback_t_);
      break;
    case RateGoal::Psnr:
      if (t.psnr >= rep_.target && (!best_ || t.bytes < best_t_.bytes)) take(&best_, &best_t_);
      if (t.psnr >= 0 && (!fallback_ || t.psnr > fallback_t_.psnr)) take(&fallback_, &fallback_t_);
      break;
    case RateGoal::Size:
      if (t.bytes <= rep_.target && t.psnr >= 0 && (!best_ || t.psnr > best_t_.psnr)) take(&best_, &best_t_);
      if (!fallback_ || t.bytes < fallback_t_.bytes) take(&fallback_, &fallback_t_);
      break;
  }
}

// The caller's encode (RateSeed) when it is at L levels and lands in [lo, hi] (quality goals):
// recorded and offered as trial() records its own encodes, but not encoded again
// (RateTrial::cached) nor counted as work. Looked at once; one that does not land leaves the
// search as it was.
bool Controller::take_seed(int L, double lo, double hi) {
  // A target PSNR asks for the smallest file reaching it, and its search aims near the
  // bottom of its window; a seed anywhere in it would give larger files on average.
  if (!seed_ || seed_->levels != L || !opt_.reuse_screening || rep_.goal != RateGoal::Quality) return false;
  const ResultPtr r = seed_->result;
  seed_ = nullptr;
  if (!(r->psnr >= lo && r->psnr <= hi)) return false;
  take_cached(L, r, "the screening's encode");
  return true;
}

bool Controller::probe(int L) {
  if (ceiling_.count(L)) return true;
  RateProbeCache* cache = opt_.probe_cache;
  if (cache && cache->probes.count(L)) {
    const RateProbeCache::Probe& p = cache->probes.at(L);
    RateTrial t = p.trial;
    t.cached = true;
    ceiling_[L] = t.psnr;
    for (const auto& [k, psnr] : p.lower) lower_[k] = std::max(bound(k), psnr);
    rep_.trials.push_back(t);
    offer(t, p.result);
    probe_levels_ = L, probe_result_ = p.result;
    return true;
  }
  const ResultPtr r = trial(L, step_of_nominal(kProbeNominal, diag_), true, true);
  if (r) probe_levels_ = L, probe_result_ = r;
  if (r && cache) {
    RateProbeCache::Probe& p = cache->probes[L];
    p.trial = rep_.trials.back();
    p.result = r;
    p.lower = prefix_psnr_;
  }
  return r != nullptr;
}

// The fewest levels whose (bound on the) ceiling clears `psnr` by the margin; -1 if none.
int Controller::choose_levels(double psnr) {
  for (int L = min_levels_; L <= max_levels_; ++L)
    if (!failed_.count(L) && clears(L, psnr + kLevelMargin)) return L;
  return -1;
}

int Controller::best_ceiling_level() {
  int best = -1;
  for (int L = min_levels_; L <= max_levels_; ++L)
    if (!failed_.count(L) && bound(L) >= 0 && (best < 0 || bound(L) > bound(best))) best = L;
  return best;
}

// Trials at L until one lands in [lo, hi] (aiming at `aim`) or the budget is spent.
void Controller::search_psnr(int L, double aim, double lo, double hi) {
  if (take_seed(L, lo, hi)) return;  // the caller's encode lands: nothing to search
  const double mse_c = model_ceiling(L) >= 0 ? mse_of(model_ceiling(L)) : 0;
  const double s_min = step_of_nominal(kProbeNominal, diag_), s_max = step_of_nominal(kCoarsestNominal, diag_);
  double A = kPriorA;
  std::vector<std::pair<double, double>> pts;  // (log10 step, PSNR)
  std::vector<std::pair<double, double>> tried;  // (PSNR, bytes) of this search's trials, with a rival
  auto model_step = [&](double psnr) {
    const double mse_t = mse_of(psnr);
    const double mse_q = std::max(mse_t - mse_c, 0.1 * mse_t);
    return step_of_nominal(64 + (psnr_of(mse_q) - A) / kModelSlope, diag_);
  };
  for (int it = 0; it < kMaxStepTrials; ++it) {
    double ls = std::log10(model_step(aim));
    // Bracketed: regula falsi between the nearest points on either side.
    const std::pair<double, double>*above = nullptr, *below = nullptr;  // p > hi (fine side), p < lo
    for (const auto& p : pts) {
      if (p.second > hi && (!above || p.first > above->first)) above = &p;
      if (p.second < lo && (!below || p.first < below->first)) below = &p;
    }
    if (above && below) {
      double t = (aim - below->second) / (above->second - below->second);
      t = std::clamp(t, 0.15, 0.85);
      ls = below->first + t * (above->first - below->first);
    } else if (above) {
      ls = std::max(ls, above->first + 0.01);  // coarser than a step that overshot
    } else if (below) {
      ls = std::min(ls, below->first - 0.01);  // finer than a step that fell short
    }
    ls = std::clamp(ls, std::log10(s_min), std::log10(s_max));
    bool repeat = false;
    for (const auto& p : pts) repeat |= std::fabs(p.first - ls) < 0.002;
    if (repeat) break;
    const bool at_probe_step = ls <= std::log10(s_min) + 1e-12;
    const ResultPtr r = at_probe_step && probe_levels_ == L ? reuse_probe(L) : trial(L, std::pow(10.0, ls), false, true);
    if (!r) break;
    const double p = r->psnr;
    pts.push_back({std::log10(r->step), p});
    if (p >= lo && p <= hi) break;
    if (rival_bytes_ > 0) {
      tried.push_back({p, double(r->bytes.size())});
      const double least = least_choosable_bytes(tried, aim);
      if (least > rival_bytes_) {
        rep_.rival_won = true;
        rep_.rival_bound = least;
        if (opt_.verbose)
          std::fprintf(stderr, "nmenc: rate: %d levels: no file below %.0f bytes left (model), the rival has %.0f: stopped\n",
                       L, least, rival_bytes_);
        break;
      }
    }
    // Recalibrate the quantizer model on the trial nearest the aim.
    const auto* near = &pts.front();
    for (const auto& q : pts)
      if (std::fabs(q.second - aim) < std::fabs(near->second - aim)) near = &q;
    const double mse = mse_of(near->second);
    const double pq = psnr_of(std::max(mse - mse_c, 0.1 * mse));
    A = pq - kModelSlope * (nominal_of_step(std::pow(10.0, near->first), diag_) - 64);
  }
}

// The fewest bytes of any file the PSNR search at one level count can still choose, by the
// monotone model (rate_control.h, kRivalBytesPerDb), given its trials so far (PSNR, bytes).
// The choice is the kept best (best_) or a later trial at this level count with a PSNR of
// at least p_min: for a target PSNR the target; for -q the aim less the best distance so
// far (a trial that replaces the best, quality_prefers, lands, is above the window, nearer
// the aim or above the best's PSNR: at least that PSNR in each case).
// A trial at or below p_min bounds such a file's bytes by its own, one above it by its own
// shrunk kRivalBytesPerDb per dB down to p_min.
double Controller::least_choosable_bytes(const std::vector<std::pair<double, double>>& pts, double aim) const {
  double p_min;
  if (rep_.goal == RateGoal::Psnr) {
    p_min = rep_.target;
  } else {
    if (!best_) return 0;
    p_min = aim - std::fabs(best_t_.psnr - aim);
  }
  double later = 0;
  for (const auto& t : pts)
    later = std::max(later, t.first <= p_min ? t.second : t.second * std::pow(kRivalBytesPerDb, p_min - t.first));
  return best_ ? std::min(later, double(best_t_.bytes)) : later;
}

// Trials at L until the file is within [0.95, 1] x budget; then measures the largest
// file within budget. False if no file at L fits.
bool Controller::search_size(int L, uint64_t budget) {
  const double s_min = step_of_nominal(kProbeNominal, diag_), s_max = step_of_nominal(kCoarsestNominal, diag_);
  std::vector<std::pair<double, double>> pts;  // (log10 step, log10 bytes)
  ResultPtr fit;
  double fit_ls = 0;
  const double want = std::log10(0.97 * double(budget));
  for (int it = 0; it < kMaxStepTrials + 1; ++it) {
    double ls;
    if (pts.empty()) {
      ls = std::log10(step_of_nominal(64, diag_));
    } else {
      const std::pair<double, double>*big = nullptr, *small = nullptr;  // over budget (fine side), within it
      for (const auto& p : pts) {
        if (p.second > std::log10(double(budget)) && (!big || p.first > big->first)) big = &p;
        if (p.second <= std::log10(double(budget)) && (!small || p.first < small->first)) small = &p;
      }
      if (big && small) {
        double t = (want - small->second) / (big->second - small->second);
        t = std::clamp(t, 0.15, 0.85);
        ls = small->first + t * (big->first - small->first);
      } else {
        // One side only: the secant through the last two trials, else bytes ~ step^-0.8
        // (igea 5 levels, nominal 64 -> 76 dB: x3.06).
        const auto& p = big ? *big : *small;
        double slope = -0.8;
        if (pts.size() >= 2) {
          const auto &a = pts[pts.size() - 2], &b = pts.back();
          if (std::fabs(a.first - b.first) > 1e-6) slope = std::clamp((b.second - a.second) / (b.first - a.first), -2.0, -0.2);
        }
        ls = p.first + (want - p.second) / slope;
        ls = big ? std::max(ls, p.first + 0.02) : std::min(ls, p.first - 0.01);
      }
    }
    ls = std::clamp(ls, std::log10(s_min), std::log10(s_max));
    bool repeat = false;
    for (const auto& p : pts) repeat |= std::fabs(p.first - ls) < 0.002;
    if (repeat) break;
    const ResultPtr r = trial(L, std::pow(10.0, ls), false, false);
    if (!r) break;
    pts.push_back({std::log10(r->step), std::log10(double(r->bytes.size()))});
    if (r->bytes.size() <= budget && (!fit || r->bytes.size() > fit->bytes.size())) {
      fit = r;
      fit_ls = pts.back().first;
    }
    if (r->bytes.size() <= budget && r->bytes.size() >= 0.94 * double(budget)) break;
  }
  if (!fit) return false;
  // The kept file gets its PSNR now (size trials are not measured one by one).
  fit->psnr = ref_.measure(fit->remesh.levels.back()).psnr;
  for (RateTrial& t : rep_.trials)
    if (t.levels == L && std::fabs(std::log10(t.step) - fit_ls) < 1e-12 && !t.probe) t.psnr = fit->psnr;
  RateTrial t;
  t.levels = L;
  t.step = fit->step;
  t.bytes = fit->bytes.size();
  t.psnr = fit->psnr;
  offer(t, fit);
  if (opt_.verbose)
    std::fprintf(stderr, "nmenc: rate: %d levels: best within %llu bytes: %zu bytes, %.2f dB\n", L,
                 static_cast<unsigned long long>(budget), fit->bytes.size(), fit->psnr);
  return true;
}

// The first probe: the most levels whose finest level has at most twice the input's
// vertices (and at most kProbeStartVertices).
int Controller::start_level() const {
  int L = min_levels_;
  const uint64_t limit = std::min<uint64_t>(2 * in_.mesh.positions.size(), kProbeStartVertices);
  for (int l = min_levels_; l <= max_levels_; ++l)
    if (finest_[l] <= limit) L = l;
  return L;
}

// A seed at the first probe's level count (the larger base's screening encode, at one
// level fewer than the pyramid it competes with) is usually the search's choice, and that
// probe only tells whether fewer levels would do and how far the ceiling is: one level
// fewer is probed instead (a quarter of the work), and the seed's level count gets the
// estimated ceiling of a level count not probed (est_level_), probed after all if the seed
// does not land. True when the probes are done that way; false: probe as usual.
bool Controller::seeded_probe(int top, double P) {
  if (!seed_ || !opt_.reuse_screening || !opt_.probe_below_seed || rep_.goal != RateGoal::Quality || seed_->levels != top ||
      top - 1 < min_levels_ || (opt_.probe_cache && opt_.probe_cache->probes.count(top)))
    return false;
  if (!probe(top - 1)) return false;
  if (choose_levels(P) >= 0) return true;  // fewer levels clear: the choice is among them
  // As psnr_goal's estimate of a level count not probed: the next level gains about as
  // much as the last one or less.
  const double gain = bound(top - 1) - (top - 1 > min_levels_ ? bound(top - 2) : -1e9);
  const double est = bound(top - 1) + gain / kGainSlack;
  if (gain < 0.5 || est < P + kLevelMargin) return false;
  est_level_ = top;
  est_ceiling_ = est;
  if (opt_.verbose)
    std::fprintf(stderr, "nmenc: rate: %d levels (the screening's) not probed: ceiling estimated %.2f dB\n", top, est);
  return true;
}

bool Controller::psnr_goal(std::string* error) {
  const double P = rep_.goal == RateGoal::Psnr ? rep_.target : nominal_psnr(opt_.quality);
  // Probes: from the level count of about the input's size, upward while the target
  // needs more and a level still gains.
  int top = start_level();
  if (!seeded_probe(top, P)) {
    while (!probe(top) && top > min_levels_) --top;  // a failed remesh: try fewer levels
    if (ceiling_.empty()) {
      *error = last_error_.empty() ? "no level count could be encoded" : last_error_;
      return false;
    }
    while (choose_levels(P) < 0 && top < max_levels_) {
      const double gain = bound(top) - (top > min_levels_ ? bound(top - 1) : -1e9);
      if (gain < 0.5) break;  // one more level did not help: the remesh is the limit
      // The next level gains about as much as the last one or less (cow: +7.1, +5.6, +4.6
      // dB; bones: +7.0, +8.0, +7.9, +7.2; with kGainSlack).
      const int next = top + 1;
      // The most levels under the cap need no probe when the estimate clears the target by
      // the margin: the choice is that level count whether its ceiling clears or not (it is
      // the highest), and its ceiling only feeds the step model (the trials measure).
      // Saves the largest remesh of the search: 7 of the 28 runs in docs/benchmarks (cow, bones,
      // elephant-with-holes, armadillo, bunny70k at -q 60; fandisk, rotor_small at 70 dB).
      const double est = bound(top) + gain / kGainSlack;
      const bool cached = opt_.probe_cache && opt_.probe_cache->probes.count(next);
      if (next == max_levels_ && top > min_levels_ && !cached && est >= P + kLevelMargin) {
        est_level_ = next;
        est_ceiling_ = est;
        if (opt_.verbose)
          std::fprintf(stderr, "nmenc: rate: %d levels not probed: ceiling estimated %.2f dB\n", next, est);
        break;
      }
      if (!probe(next)) break;
      ++top;
    }
  }
  const auto choose = [&] {
    int L = choose_levels(P);
    if (L < 0) {
      // Out of reach with margin: the level count with the highest ceiling, probed itself if
      // only a longer probe's level bounds it.
      L = best_ceiling_level();
      if (!ceiling_.count(L) && probe(L)) L = best_ceiling_level();
    }
    return L;
  };
  const int skipped = est_level_;
  if (!finish(skipped ? skipped : choose(), P) && skipped && !rep_.rival_won) {
    // The estimate was wrong (no trial landed, or the remesh failed): probe, decide as usual.
    if (opt_.verbose) std::fprintf(stderr, "nmenc: rate: %d levels: no trial landed, probing\n", skipped);
    est_level_ = 0;
    probe(skipped);
    finish(choose(), P);
  }
  return true;
}

// The search at L for the PSNR goals; true if a trial landed (within the tolerance, or at
// or above the target PSNR).
bool Controller::finish(int L, double P) {
  const double C = model_ceiling(L);
  bool landed = false;
  if (rep_.goal == RateGoal::Quality) {
    aim_ = P;
    rep_.at_ceiling = false;
    if (P > C - kCeilingBackoff) {
      aim_ = C - kCeilingBackoff;
      rep_.at_ceiling = true;
    }
    rep_.aimed_psnr = aim_;
    search_psnr(L, aim_, aim_ - kQualityTolerance, aim_ + kQualityTolerance);
    landed = best_ && std::fabs(best_t_.psnr - aim_) <= kQualityTolerance;
    if (!best_) {  // no trial besides probes (budget spent): the closest probe
      best_ = fallback_;
      best_t_ = fallback_t_;
    }
  } else {
    rep_.aimed_psnr = P;
    // Even when a probe already reaches P, a coarser step (at the chosen level count) is
    // smaller; without L's probe (estimated) the trials find out.
    if (fallback_t_.psnr >= P || L == est_level_) search_psnr(L, P + 0.35 * kPsnrOvershoot, P, P + kPsnrOvershoot);
    landed = best_ != nullptr;
  }
  rep_.ceiling_psnr = fallback_t_.psnr;
  rep_.ceiling_levels = fallback_t_.levels;
  rep_.ceiling_step = fallback_t_.step;
  rep_.reached = true;
  rep_.message.clear();
  if (rep_.goal == RateGoal::Psnr && !best_) {
    char b[256];
    std::snprintf(b, sizeof b, "cannot reach %.2f dB: the highest PSNR reached is %.2f dB (%d level%s, step %.3g)", P,
                  rep_.ceiling_psnr, rep_.ceiling_levels, rep_.ceiling_levels == 1 ? "" : "s", rep_.ceiling_step);
    rep_.message = b;
    rep_.reached = false;
  }
  return landed;
}

bool Controller::size_goal(std::string* error) {
  const uint64_t B = static_cast<uint64_t>(rep_.target);
  int L = start_level();
  while (!probe(L) && L > min_levels_) --L;
  if (ceiling_.empty()) {
    *error = last_error_.empty() ? "no level count could be encoded" : last_error_;
    return false;
  }
  // Fewer levels until something fits.
  bool fits = search_size(L, B);
  while (!fits && L > min_levels_) fits = search_size(--L, B);
  if (fits) {
    // The level count the PSNR reached would pick: fewer levels if one clears it with
    // margin, one more if this one is near its ceiling.
    const double p = best_t_.psnr;
    const int want = choose_levels(p);
    if (want >= 0 && want < L) search_size(want, B);
    else if (want < 0 && L < max_levels_ && bound(L) < p + kLevelMargin) search_size(L + 1, B);
  }
  rep_.ceiling_psnr = -1;
  for (const RateTrial& t : rep_.trials)
    if (t.psnr > rep_.ceiling_psnr) {
      rep_.ceiling_psnr = t.psnr;
      rep_.ceiling_levels = t.levels;
      rep_.ceiling_step = t.step;
    }
  if (!best_) {
    char b[200];
    std::snprintf(b, sizeof b, "cannot fit in %llu bytes: the smallest file is %llu bytes (%d level%s, step %.3g)",
                  static_cast<unsigned long long>(B), static_cast<unsigned long long>(fallback_t_.bytes),
                  fallback_t_.levels, fallback_t_.levels == 1 ? "" : "s", fallback_t_.step);
    rep_.message = b;
    rep_.reached = false;
  }
  return true;
}

bool Controller::run(EncodeResult* out, std::string* error) {
  rep_.goal = opt_.target_psnr > 0 ? RateGoal::Psnr : opt_.target_size > 0 ? RateGoal::Size : RateGoal::Quality;
  rep_.target = rep_.goal == RateGoal::Psnr   ? opt_.target_psnr
                : rep_.goal == RateGoal::Size ? double(opt_.target_size)
                                              : nominal_psnr(opt_.quality);
  if (!limits(error)) return false;
  if (!(rep_.goal == RateGoal::Size ? size_goal(error) : psnr_goal(error))) return false;
  ResultPtr chosen = best_ ? best_ : fallback_;
  // A cached probe's result is shared with the cache: hand out a copy.
  if (chosen && opt_.probe_cache && chosen.use_count() > 1) chosen = std::make_shared<EncodeResult>(*chosen);
  const RateTrial& t = best_ ? best_t_ : fallback_t_;
  if (!chosen) {
    *error = last_error_.empty() ? "rate control found no file" : last_error_;
    return false;
  }
  rep_.levels = t.levels;
  rep_.step = t.step;
  rep_.psnr = chosen->psnr;
  RateReport rep = std::move(rep_);
  *out = std::move(*chosen);
  out->rate = std::move(rep);
  if (opt_.verbose)
    std::fprintf(stderr, "nmenc: rate: %s %.6g -> %d levels, step %.3g, %zu bytes, %.2f dB after %zu trials%s\n",
                 rate_goal_name(out->rate.goal), out->rate.target, out->rate.levels, out->rate.step, out->bytes.size(),
                 out->rate.psnr, out->rate.trials.size(),
                 out->rate.at_ceiling ? " (at the mesh's ceiling)" : out->rate.reached ? "" : " (goal out of reach)");
  return true;
}

}  // namespace

bool run_rate_control(const PreparedInput& in, const EncodeOptions& opt, const DistanceReference& reference,
                      EncodeResult* out, std::string* error, uint64_t rival_vertex_limit, double rival_bytes,
                      const RateSeed* seed) {
  Controller c(in, opt, reference, rival_vertex_limit, opt.target_size == 0 ? rival_bytes : 0,
               opt.target_size == 0 ? seed : nullptr);
  return c.run(out, error);
}

}  // namespace nmsh
