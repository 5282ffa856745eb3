// The push-model decoder: a state machine over the chunks of spec/nmsh-format.md,
// each state named after the spec section of what it expects next.
#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <new>

#include "format/decode_helper.h"
#include "format/flat_array.h"
#include "format/coefficient_coding.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"

#include "format/base_coding.h"
#include "format/range_decoder.h"
#include "format/reconstruct.h"
#include "format/refine.h"
#include "format/refine_triangles.h"

namespace nmsh {

namespace {

enum class Expect { Magic, HeaderChunk, BaseChunk, LevelChunk, EndChunk, Done };

// The decoder side of the coder interface in format/coefficient_coding.h.
struct DecodingCoder {
  static constexpr bool kEncoding = false;
  RangeDecoder& rc;
  NMSH_HOT_INLINE int bit(BitModel& m, int) { return rc.bit(m); }
  uint32_t direct(uint32_t, int n) { return rc.direct_bits(n); }
  void stream(coding::Stream) {}
  void symbol(int64_t) {}
  bool ok() const { return !rc.overran(); }
};

// A modelled bit costs at least -log2(32701/32768) = 0.0029 bits (the two estimates
// adapt no closer to 1 than 32761 and 32641 / 2^15), and every base vertex or
// triangle and every level edge codes at least two bits, so a valid chunk of n coded
// bytes holds fewer than 8 * n / 0.0059 + 1 = 1356 * n + 1 elements. Checked before
// allocating, with a 3x margin, so tiny hostile chunks cannot demand huge buffers.
uint64_t max_elements_for_payload(size_t n) { return 4096 * uint64_t(n) + 4096; }

std::string chunk_name(Expect e, int level) {
  switch (e) {
    case Expect::HeaderChunk: return "header chunk";
    case Expect::BaseChunk: return "base chunk";
    case Expect::LevelChunk: return "level " + std::to_string(level) + " chunk";
    case Expect::EndChunk: return "end chunk";
    default: return "stream";
  }
}

// The first vertex with an infinite or NaN coordinate, or positions.size() (levels: only
// called after apply_level found one).
template <class Positions>
size_t first_non_finite(const Positions& positions) {
  for (size_t i = 0; i < positions.size(); ++i)
    if (!is_finite(positions[i])) return i;
  return positions.size();
}

std::string non_finite_detail(const std::string& name, size_t vertex) {
  return name + ": vertex " + std::to_string(vertex) + " has a non-finite coordinate (the format allows finite output only)";
}

char hex_digit(unsigned v) { return "0123456789abcdef"[v & 15]; }
std::string hex32(uint32_t v) {
  std::string s = "0x";
  for (int i = 7; i >= 0; --i) s += hex_digit(v >> (4 * i));
  return s;
}

// The decoder's topology of one level: the triangles in a std::vector (what triangles()
// hands out), the edge structure in FlatArrays, which grow without zeroing. The members
// code_level reads have LevelTopology's names.
struct DecoderTopology {
  uint32_t vertex_count = 0;
  FlatArray<Tri> triangles;
  FlatArray<std::array<uint32_t, 2>> edge_vertices, edge_faces;
  FlatArray<std::array<uint32_t, 3>> face_edges;

  uint32_t edge_count() const { return static_cast<uint32_t>(edge_vertices.size()); }
  TopologyView view() const {
    return {vertex_count,          edge_count(),        triangles.size(), triangles.data(),
            edge_vertices.data(), edge_faces.data(), face_edges.data()};
  }
};

// One level's coefficients as the decoder holds them: QuantizedLevel's fields in
// FlatArrays; only the entries that were coded are meaningful (code_level writes every
// flag and, per edge, the array its flag selects, which is all that is read).
struct DecoderLevel {
  LevelParams params;
  FlatArray<uint8_t> non_normal;
  FlatArray<int32_t> odd_scalar;
  FlatArray<IVec3> odd_vector;
  FlatArray<int32_t> even_scalar;
  FlatArray<IVec3> even_vector;

  FlatArray<uint8_t> chain_count;  // with params.curve: curve_chains of non_normal
  FlatArray<uint32_t> chain_other;

  CoefficientView view() const {
    return {params,
            non_normal.data(),
            odd_scalar.data(),
            odd_vector.data(),
            even_scalar.data(),
            even_vector.data(),
            params.curve ? chain_count.data() : nullptr,
            params.curve ? chain_other.data() : nullptr};
  }
  // The pyramid's form: zero where nothing was coded.
  QuantizedLevel quantized(uint32_t V, uint32_t E) const {
    QuantizedLevel k;
    k.params = params;
    k.non_normal.assign(non_normal.begin(), non_normal.begin() + E);
    k.odd_scalar.assign(E, 0);
    k.odd_vector.assign(E, IVec3{0, 0, 0});
    for (uint32_t e = 0; e < E; ++e) {
      if (non_normal[e]) k.odd_vector[e] = odd_vector[e];
      else k.odd_scalar[e] = odd_scalar[e];
    }
    if (params.even == EvenUpdate::Scalar) k.even_scalar.assign(even_scalar.begin(), even_scalar.begin() + V);
    if (params.even == EvenUpdate::Vector) k.even_vector.assign(even_vector.begin(), even_vector.begin() + V);
    return k;
  }
};

// Per-element loops are split between the threads in chunks of `grain` elements
// (set_threads), and a level is decoded on two threads only from 4 grains of coarse edges.
template <class Body, class Before = void (*)()>
void split(DecodeHelper* helper, size_t grain, size_t n, Body& body, const Before& before = [] {}) {
  if (helper) {
    helper->split(n, grain, body, before);
  } else {
    before();
    if (n) body(size_t(0), n);
  }
}

// The refinement of one level's topology into arrays sized beforehand: the next level's
// topology and corner tables, or only its triangles (face_edges null: the last level).
// Work items as refine_topology_range's: F triangles, then (not for the last) E edges.
struct RefineJob {
  TopologyView coarse;
  Tri* triangles;
  std::array<uint32_t, 3>* face_edges = nullptr;
  std::array<uint32_t, 2>* edge_vertices = nullptr;
  std::array<uint32_t, 2>* edge_faces = nullptr;
  const uint8_t* coarse_local = nullptr;
  uint32_t* fine_across = nullptr;
  uint8_t* fine_local = nullptr;

  size_t items() const { return coarse.triangle_count + (face_edges ? coarse.edge_count : 0); }
  void operator()(size_t begin, size_t end) const {
    if (!face_edges)
      refine_triangles_range(coarse, triangles, begin, end);
    else
      refine_topology_range(coarse, triangles, face_edges, edge_vertices, edge_faces, coarse_local, fine_across,
                            fine_local, begin, end);
  }
};

}  // namespace

const char* nmsh_error_message(NmshError e) {
  switch (e) {
    case NmshError::None: return "no error";
    case NmshError::BadMagic: return "not an .nmsh stream (bad magic number)";
    case NmshError::UnsupportedVersion: return "unsupported format version";
    case NmshError::ChecksumMismatch: return "checksum mismatch";
    case NmshError::MalformedField: return "malformed field";
    case NmshError::TrailingBytes: return "trailing bytes after the end chunk";
    case NmshError::LimitExceeded: return "limit exceeded";
    case NmshError::Truncated: return "truncated stream";
    case NmshError::OutOfMemory: return "out of memory";
    case NmshError::InvalidArgument: return "invalid argument";
    case NmshError::NonFinite: return "non-finite coordinate in the decoded mesh";
  }
  return "unknown error";
}

struct NmshStreamDecoder::State {
  Expect expect = Expect::Magic;
  int next_level = 1;  // level the next level chunk produces
  DecoderTopology topo, fine_topo;
  // The last level's positions and the next one's, and the std::vector copies that
  // positions() and triangles() make on request (public_generation: of which level).
  FlatArray<Vec3> positions, fine_positions;
  mutable std::vector<Vec3> public_positions;
  mutable std::vector<Tri> public_triangles;
  uint64_t generation = 0;  // counts the changes of the last level's mesh
  mutable uint64_t public_generation = ~uint64_t(0);
  // Normal-line directions of the current level's vertices; the next level's are these
  // followed by its odd vertices' (the edge normals of the prediction, written in place:
  // even vertices keep their numbers and their directions).
  FlatArray<Vec3> normals;
  FlatArray<double> offset;  // the prediction's offsets
  FlatArray<float> positions32, fine_positions32;  // with set_float_positions
  OddPrediction pred;        // only its scratch tables (face normals, corners, hints)
  // The butterfly's corner tables (OddPrediction::across, edge_local) of the current
  // level when the refinement that made it wrote them (corners_ready), and of the next.
  FlatArray<uint32_t> across[2];
  FlatArray<uint8_t> edge_local[2];
  int corner_buffer = 0;
  bool corners_ready = false;
  QuantizedBase base;
  DecoderLevel q;
  coding::ChunkModels models;
  // ParentView arrays: those of the level being decoded and those it writes for the next.
  ScratchArray<int32_t> coef[2];
  ScratchArray<uint8_t> flag[2];
  int parent_buffer = 0;  // which of the two the ParentView reads
  coding::ParentView parent;
  std::unique_ptr<DecodeHelper> helper;  // with set_threads(2), made for the first big level
};

NmshStreamDecoder::NmshStreamDecoder(const NmshLimits& limits) : limits_(limits), s_(new (std::nothrow) State) {}
NmshStreamDecoder::~NmshStreamDecoder() = default;

// The std::vector form of the last level (positions(), triangles()), copied once per level.
void NmshStreamDecoder::refresh_public() const {
  State& S = *s_;
  if (S.public_generation == S.generation) return;
  S.public_positions.assign(S.positions.begin(), S.positions.end());
  S.public_triangles.assign(S.topo.triangles.begin(), S.topo.triangles.end());
  S.public_generation = S.generation;
}

const std::vector<Vec3>& NmshStreamDecoder::positions() const {
  refresh_public();
  return s_->public_positions;
}
const std::vector<Tri>& NmshStreamDecoder::triangles() const {
  refresh_public();
  return s_->public_triangles;
}
const Vec3* NmshStreamDecoder::positions_data() const { return s_ ? s_->positions.data() : nullptr; }
size_t NmshStreamDecoder::vertex_count() const { return s_ ? s_->positions.size() : 0; }
const Tri* NmshStreamDecoder::triangles_data() const { return s_ ? s_->topo.triangles.data() : nullptr; }
size_t NmshStreamDecoder::triangle_count() const { return s_ ? s_->topo.triangles.size() : 0; }
const float* NmshStreamDecoder::positions_f32() const {
  return float_positions_ && level_ >= 0 && s_ ? s_->positions32.data() : nullptr;
}
void NmshStreamDecoder::copy_mesh(Mesh* out) const {
  if (level_ < 0) {
    out->positions.clear();
    out->triangles.clear();
    return;
  }
  out->positions.assign(s_->positions.begin(), s_->positions.end());
  out->triangles.assign(s_->topo.triangles.begin(), s_->topo.triangles.end());
}

bool NmshStreamDecoder::take_mesh(Mesh* out) {
  if (!finished_ || error_ != NmshError::None || level_ < 0 || !s_) return false;
  State& S = *s_;
  refresh_public();  // the one copy (the decoder's own arrays grow without zeroing)
  out->positions = std::move(S.public_positions);
  out->triangles = std::move(S.public_triangles);
  S.positions.clear();
  S.topo.triangles.clear();
  S.public_positions.clear();
  S.public_triangles.clear();
  ++S.generation;
  S.public_generation = S.generation;
  return true;
}

NmshResult NmshStreamDecoder::fail(NmshError e, std::string detail) {
  error_ = e;
  detail_ = std::move(detail);
  return {NmshStatus::Error, level_, e};
}

NmshResult NmshStreamDecoder::append(const void* data, size_t size) {
  if (error_ != NmshError::None) return {NmshStatus::Error, level_, error_};
  if (!s_) return fail(NmshError::OutOfMemory, "cannot allocate the decoder state");
  const uint8_t* bytes = static_cast<const uint8_t*>(data);
  if (size == 0) bytes = nullptr;
  try {
    if (pending_pos_ == pending_.size()) {
      // Nothing buffered: decode straight from the caller's bytes, keep only the rest.
      pending_.clear();
      pending_pos_ = 0;
      size_t used = 0;
      const NmshResult r = run(bytes, size, &used);
      if (r.status != NmshStatus::Error && used < size) pending_.assign(bytes + used, bytes + size);
      return r;
    }
    if (size) {
      if (pending_pos_ > 0 && pending_pos_ >= pending_.size() / 2) {
        pending_.erase(pending_.begin(), pending_.begin() + std::ptrdiff_t(pending_pos_));
        pending_pos_ = 0;
      }
      pending_.insert(pending_.end(), bytes, bytes + size);
    }
    size_t used = 0;
    const NmshResult r = run(pending_.data() + pending_pos_, pending_.size() - pending_pos_, &used);
    pending_pos_ += used;
    return r;
  } catch (const std::bad_alloc&) {
    return fail(NmshError::OutOfMemory, chunk_name(s_->expect, s_->next_level) + ": out of memory");
  } catch (...) {
    return fail(NmshError::OutOfMemory, chunk_name(s_->expect, s_->next_level) + ": allocation failed");
  }
}

NmshResult NmshStreamDecoder::finish() {
  if (error_ != NmshError::None) return {NmshStatus::Error, level_, error_};
  if (finished_) return {NmshStatus::Finished, level_, NmshError::None};
  if (!s_) return fail(NmshError::OutOfMemory, "cannot allocate the decoder state");
  return fail(NmshError::Truncated, chunk_name(s_->expect, s_->next_level) + ": stream ends early (" +
                                        std::to_string(pending_.size() - pending_pos_) + " bytes of it received)");
}

NmshResult NmshStreamDecoder::run(const uint8_t* data, size_t size, size_t* consumed) {
  State& S = *s_;
  size_t pos = 0;
  auto done = [&](NmshResult r) {
    *consumed = pos;
    return r;
  };
  for (;;) {
    const size_t avail = size - pos;
    const uint8_t* p = data + pos;
    if (finished_) {
      if (S.expect == Expect::Done && avail > 0)
        return done(fail(NmshError::TrailingBytes, std::to_string(avail) + " bytes after the end chunk"));
      return done({NmshStatus::Finished, level_, NmshError::None});
    }
    if (S.expect == Expect::Magic) {
      // Reject a wrong magic as soon as its first differing byte arrives.
      for (size_t i = 0; i < std::min<size_t>(avail, 4); ++i)
        if (p[i] != wire::kMagic[i]) return done(fail(NmshError::BadMagic, "stream: bad magic number"));
      if (avail < wire::kPreambleBytes) return done({NmshStatus::NeedMoreData, level_, NmshError::None});
      if (p[4] < wire::kOldestVersion || p[4] > wire::kVersion)
        return done(fail(NmshError::UnsupportedVersion, "stream: format version " + std::to_string(p[4]) +
                                                            " (this decoder reads versions 1 to " + std::to_string(wire::kVersion) + ")"));
      info_.version = p[4];
      pos += wire::kPreambleBytes;
      S.expect = Expect::HeaderChunk;
      continue;
    }
    // A chunk: Chunk_Type, Chunk_Length, payload, its check (format/chunk_frame.h).
    wire::ChunkFrame frame;
    const wire::FrameRead fr = wire::read_chunk_frame(p, avail, info_.version, &frame);
    const std::string name = chunk_name(S.expect, S.next_level);
    if (fr == wire::FrameRead::NeedMoreData) return done({NmshStatus::NeedMoreData, level_, NmshError::None});
    if (fr == wire::FrameRead::LengthBeyondLimit)
      return done(fail(NmshError::LimitExceeded, name + ": chunk length exceeds the limit of 2^30 bytes"));
    const uint8_t type = frame.type;
    const uint32_t length = frame.length;
    const size_t total = frame.total();
    if (avail < total) return done({NmshStatus::NeedMoreData, level_, NmshError::None});
    const uint32_t stored = wire::stored_chunk_check(p, frame, info_.version);
    const uint32_t computed = wire::computed_chunk_check(p, frame, info_.version);
    if (stored != computed)
      return done(fail(NmshError::ChecksumMismatch,
                       name + ": checksum mismatch (stored " + hex32(stored) + ", computed " + hex32(computed) + ")"));
    const uint8_t* payload = p + frame.head;
    const bool known = type == wire::kHeaderChunk || type == wire::kBaseChunk || type == wire::kLevelChunk ||
                       type == wire::kEndChunk;
    if (S.expect == Expect::HeaderChunk && type != wire::kHeaderChunk)
      return done(fail(NmshError::MalformedField, "stream: the first chunk is not a header chunk"));
    if (!known) {  // ancillary chunk of a later revision: skipped (its CRC was checked)
      pos += total;
      continue;
    }
    const uint8_t wanted = S.expect == Expect::HeaderChunk  ? wire::kHeaderChunk
                           : S.expect == Expect::BaseChunk  ? wire::kBaseChunk
                           : S.expect == Expect::LevelChunk ? wire::kLevelChunk
                                                            : wire::kEndChunk;
    if (type != wanted)
      return done(fail(NmshError::MalformedField, "stream: chunk '" + std::string(1, char(type)) +
                                                      "' where the " + name + " was expected"));
    NmshResult result{NmshStatus::NeedMoreData, level_, NmshError::None};
    // Version 6: compact range-coded fields, and no End chunk: the stream ends with its
    // last level's chunk.
    const bool compact = info_.version >= wire::kCompactFramingVersion;
    switch (S.expect) {
      case Expect::HeaderChunk: {
        NmshError e = wire::parse_header_payload(payload, length, limits_, &info_, &detail_);
        if (e == NmshError::None)
          e = wire::check_decoder_limits(info_, limits_, stop_after_level_, keep_pyramid_, &detail_);
        if (e != NmshError::None) return done(fail(e, detail_));
        info_.header_bytes = wire::kPreambleBytes + total;
        header_read_ = true;
        S.expect = Expect::BaseChunk;
        result = {NmshStatus::HeaderReady, level_, NmshError::None};
        break;
      }
      case Expect::BaseChunk: {
        const NmshLevelInfo& L0 = info_.levels[0];
        const size_t fixed = wire::base_fixed_bytes(info_.version);
        if (length < fixed) return done(fail(NmshError::MalformedField, name + ": payload too short"));
        QuantizedBase& B = S.base;
        if (info_.version == 1) {
          B.origin = {wire::load_f64(payload), wire::load_f64(payload + 8), wire::load_f64(payload + 16)};
          B.step = wire::load_f64(payload + 24);
        } else {
          B.origin = {wire::load_f32(payload), wire::load_f32(payload + 4), wire::load_f32(payload + 8)};
          B.step = wire::load_f32(payload + 12);
        }
        coding::BasePredictor predictor;  // version 2: the damped birth-gate rule
        if (info_.version >= 3 && !coding::parse_predictor_byte(payload[16], &predictor, info_.version))
          return done(fail(NmshError::MalformedField, name + ": base predictor " + std::to_string(payload[16]) +
                                                          " is not defined"));
        if (!is_finite(B.origin) || !std::isfinite(B.step) || B.step < 0)
          return done(fail(NmshError::MalformedField, name + ": origin and grid step must be finite, step >= 0"));
        const size_t coded = length - fixed;
        if (L0.vertices + L0.triangles > max_elements_for_payload(coded))
          return done(fail(NmshError::MalformedField, name + ": " + std::to_string(coded) +
                                                          " coded bytes cannot hold the header's base counts"));
        RangeDecoder rc;
        if (!rc.init(payload + fixed, coded, compact))
          return done(fail(NmshError::MalformedField, name + ": invalid range-coder start"));
        S.models = coding::ChunkModels{};
        DecodingCoder c{rc};
        std::vector<uint32_t> order;
        const bool base_ok =
            info_.version == 1
                ? coding::code_base(c, S.models, uint32_t(L0.vertices), B.triangles, B.grid, L0.triangles)
                : coding::code_base_traversal(c, S.models, uint32_t(L0.vertices), B.triangles, B.grid, &order,
                                              info_.version, predictor, L0.triangles);
        if (!base_ok)
          return done(fail(NmshError::MalformedField, name + ": invalid or incomplete range-coded data"));
        if (!rc.finished_exactly())
          return done(fail(NmshError::MalformedField, name + ": range-coded data does not end with the chunk"));
        std::string err;
        LevelTopology base_topo;
        if (!build_base_topology(B.triangles, uint32_t(L0.vertices), &base_topo, &err))
          return done(fail(NmshError::MalformedField, name + ": " + err));
        if (base_topo.edge_count() != L0.edges)
          return done(fail(NmshError::MalformedField, name + ": " + std::to_string(base_topo.edge_count()) +
                                                          " edges, the header says " + std::to_string(L0.edges)));
        {
          std::vector<uint8_t> used(L0.vertices, 0);
          for (const Tri& t : B.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
          const auto it = std::find(used.begin(), used.end(), uint8_t(0));
          if (it != used.end())
            return done(fail(NmshError::MalformedField,
                             name + ": base vertex " + std::to_string(it - used.begin()) + " is in no triangle"));
        }
        LevelGeometry base_geom;
        reconstruct_base(B, base_topo, &base_geom);
        if (const size_t bad = first_non_finite(base_geom.positions); bad < base_geom.positions.size())
          return done(fail(NmshError::NonFinite, non_finite_detail(name, bad)));
        {  // into the decoder's own containers
          DecoderTopology& T = S.topo;
          T.vertex_count = base_topo.vertex_count;
          const size_t E0 = base_topo.edge_count(), F0 = base_topo.triangles.size();
          std::copy(base_topo.triangles.begin(), base_topo.triangles.end(), T.triangles.resize_for_overwrite(F0));
          std::copy(base_topo.edge_vertices.begin(), base_topo.edge_vertices.end(), T.edge_vertices.resize_for_overwrite(E0));
          std::copy(base_topo.edge_faces.begin(), base_topo.edge_faces.end(), T.edge_faces.resize_for_overwrite(E0));
          std::copy(base_topo.face_edges.begin(), base_topo.face_edges.end(), T.face_edges.resize_for_overwrite(F0));
          std::copy(base_geom.positions.begin(), base_geom.positions.end(),
                    S.positions.resize_for_overwrite(base_geom.positions.size()));
          ++S.generation;
          if (float_positions_) {
            Vec3 lo = S.positions[0], hi = lo;
            for (const Vec3& p : S.positions) lo = vmin(lo, p), hi = vmax(hi, p);
            float_origin_ = (lo + hi) * 0.5;
            to_float(S.positions.data(), S.positions.size(), S.positions32.resize_for_overwrite(3 * S.positions.size()),
                     float_origin_);
          }
          std::copy(base_geom.normals.begin(), base_geom.normals.end(), S.normals.resize_for_overwrite(base_geom.normals.size()));
        }
        if (keep_pyramid_) {
          pyramid_.base = B;
          pyramid_.levels.clear();
        }
        S.parent = coding::ParentView{};
        info_.levels[0].chunk_bytes = total;
        level_ = 0;
        S.expect = info_.level_count > 0 ? Expect::LevelChunk : compact ? Expect::Done : Expect::EndChunk;
        result = {NmshStatus::LevelReady, 0, NmshError::None};
        break;
      }
      case Expect::LevelChunk: {
        const int k = S.next_level;
        const uint32_t V = S.topo.vertex_count, E = S.topo.edge_count();
        if (uint64_t(E) > max_elements_for_payload(length))
          return done(fail(NmshError::MalformedField,
                           name + ": " + std::to_string(length) + " bytes cannot hold " + std::to_string(E) +
                               " coefficients"));
        DecoderLevel& q = S.q;
        q.params = info_.levels[k].params;
        // code_level writes every flag (Flagged) and, per edge, the one array its flag
        // selects, and every even update: nothing else is read, so nothing is zeroed.
        if (q.params.odd == OddCoding::AllVector) std::fill_n(q.non_normal.resize_for_overwrite(E), E, uint8_t(1));
        else q.non_normal.resize_for_overwrite(E);
        q.odd_scalar.resize_for_overwrite(E);
        q.odd_vector.resize_for_overwrite(E);
        if (q.params.even == EvenUpdate::Scalar) q.even_scalar.resize_for_overwrite(V);
        else q.even_scalar.clear();
        if (q.params.even == EvenUpdate::Vector) q.even_vector.resize_for_overwrite(V);
        else q.even_vector.clear();
        RangeDecoder rc;
        if (!rc.init(payload, length, compact))
          return done(fail(NmshError::MalformedField, name + ": invalid range-coder start"));
        S.models = coding::ChunkModels{};
        DecodingCoder c{rc};
        // The prediction: the odd vertices' normals straight into the next level's
        // normals (after the V the even vertices keep), the offsets, and with version 2
        // the offsets' context hints from the same loop.
        const bool hints = info_.version >= 2;
        Vec3* N = S.normals.resize_keeping(V, size_t(V) + E);
        double* offset = S.offset.resize_for_overwrite(E);
        uint32_t* hint = hints ? S.pred.hint.get(E) : nullptr;
        const TopologyView coarse = S.topo.view();
        const bool butterfly = q.params.predictor == OddPredictor::Butterfly;
        const int cb = S.corner_buffer;
        const bool last = k == info_.level_count || k == stop_after_level_;
        // Everything this level writes is sized here, before any job runs on the helper
        // (jobs never allocate: format/decode_helper.h).
        const size_t F = S.topo.triangles.size();
        Vec3* FN = S.pred.face_normal.get(F);
        const uint32_t* across = S.corners_ready ? S.across[cb].data() : nullptr;
        const uint8_t* local = S.corners_ready ? S.edge_local[cb].data() : nullptr;
        if (butterfly) prediction_corner_tables(coarse, &S.pred, &across, &local);
        // The coarse edge_local table, from which the refinement makes the next level's.
        const uint8_t* coarse_local = butterfly || S.corners_ready ? local : nullptr;
        const int out = S.parent_buffer ^ 1;
        const coding::ParentOut next{S.coef[out].get(size_t(V) + E), S.flag[out].get(size_t(V) + E)};
        float* positions32 = float_positions_ ? S.fine_positions32.resize_for_overwrite(3 * (size_t(V) + E)) : nullptr;
        DecoderTopology& fine = S.fine_topo;
        fine.vertex_count = V + E;
        RefineJob refine{coarse, nullptr};
        if (last) {
          fine.edge_vertices.clear();
          fine.edge_faces.clear();
          fine.face_edges.clear();
        } else {
          const size_t fine_edges = 2 * size_t(E) + 3 * F;
          refine.face_edges = fine.face_edges.resize_for_overwrite(4 * F);
          refine.edge_vertices = fine.edge_vertices.resize_for_overwrite(fine_edges);
          refine.edge_faces = fine.edge_faces.resize_for_overwrite(fine_edges);
          // The next level's corner tables too, where this level had them (a butterfly
          // level; the next one is likely to be one as well).
          refine.coarse_local = coarse_local;
          refine.fine_across = coarse_local ? S.across[cb ^ 1].resize_for_overwrite(12 * F) : nullptr;
          refine.fine_local = coarse_local ? S.edge_local[cb ^ 1].resize_for_overwrite(fine_edges) : nullptr;
        }
        // A helper thread only for levels big enough to repay the hand-offs.
        DecodeHelper* helper = nullptr;
        if (threads_ > 1 && E >= 4 * uint64_t(grain_)) {
          if (!S.helper) S.helper = std::make_unique<DecodeHelper>();
          if (S.helper->available()) helper = S.helper.get();
        }
        const Vec3* P = S.positions.data();
        auto faces = [&](size_t b, size_t e) { face_normals(coarse, P, FN, b, e); };
        auto edges = [&](size_t b, size_t e) {
          predict_edges(coarse, P, q.params.predictor, FN, across, local, N + V, offset, hint, q.params.step,
                        uint32_t(b), uint32_t(e));
        };
        // The prediction: the odd vertices' normals straight into the next level's normals
        // (after the V the even vertices keep), the offsets, and with version 2 and later
        // the offsets' context hints from the same loop.
        split(helper, grain_, F, faces);
        // This thread grows the next level's mesh (FlatArrays, written in full below: no
        // zeroing) while the helper starts on the edges.
        split(helper, grain_, E, edges, [&] {
          S.fine_positions.resize_for_overwrite(size_t(V) + E);
          refine.triangles = fine.triangles.resize_for_overwrite(4 * F);
        });
        // The next level's topology (or the last level's triangles) depends on the coarse
        // topology only: the helper makes it while this thread decodes the coefficients,
        // and this one takes the chunks that are left when it is done.
        bool decoded = false;
        split(helper, grain_, refine.items(), refine,
              [&] { decoded = coding::code_level(c, S.models, S.topo, S.parent, q, hint, next); });
        if (!decoded)
          return done(fail(NmshError::MalformedField, name + ": invalid or incomplete range-coded data"));
        if (!rc.finished_exactly())
          return done(fail(NmshError::MalformedField, name + ": range-coded data does not end with the chunk"));
        if (q.params.curve) {  // one pass over the flags, on this thread (both idle)
          curve_chains(coarse, q.non_normal.data(), q.chain_count.resize_for_overwrite(V),
                       q.chain_other.resize_for_overwrite(2 * size_t(V)));
        }
        {
          const CoefficientView cv = q.view();
          std::atomic<bool> finite{true};
          auto apply = [&](size_t b, size_t e) {
            if (!apply_level_range(coarse, S.positions.data(), N, N + V, offset, nullptr, nullptr, cv,
                                   S.fine_positions.data(), positions32, float_origin_, b, e))
              finite.store(false, std::memory_order_relaxed);
          };
          split(helper, grain_, size_t(V) + E, apply);
          if (!finite.load())
            return done(fail(NmshError::NonFinite, non_finite_detail(name, first_non_finite(S.fine_positions))));
        }
        if (!last) {
          S.corners_ready = coarse_local != nullptr;
          S.corner_buffer = cb ^ 1;
        }
        S.parent.present = true;  // the contexts of the next level: what code_level wrote
        S.parent.prev_vertices = V;
        S.parent.prev_edges = E;
        S.parent.prev_even = q.params.even != EvenUpdate::None;
        S.parent.coef = next.coef;
        S.parent.flag = next.flag;
        S.parent_buffer = out;
        std::swap(S.topo, S.fine_topo);
        S.positions.swap(S.fine_positions);
        ++S.generation;
        S.positions32.swap(S.fine_positions32);
        if (keep_pyramid_) pyramid_.levels.push_back(q.quantized(V, E));
        info_.levels[k].chunk_bytes = total;
        level_ = k;
        S.next_level = k + 1;
        if (k == info_.level_count) S.expect = compact ? Expect::Done : Expect::EndChunk;
        result = {NmshStatus::LevelReady, k, NmshError::None};
        break;
      }
      case Expect::EndChunk:
        if (length != 0)
          return done(fail(NmshError::MalformedField, name + ": payload must be empty"));
        S.expect = Expect::Done;
        finished_ = true;
        pos += total;
        continue;  // trailing-byte check, then Finished
      default:
        break;
    }
    pos += total;
    if (result.status == NmshStatus::LevelReady && (result.level == stop_after_level_ || S.expect == Expect::Done))
      finished_ = true;
    return done(result);
  }
}

NmshResult nmsh_peek_header(const void* data, size_t size, NmshInfo* info, const NmshLimits& limits) {
  NmshStreamDecoder dec(limits);
  const NmshResult r = dec.append(data, size);
  if (r.status == NmshStatus::HeaderReady) *info = dec.info();
  return r;
}

namespace {
// Runs `dec` over a complete buffer until `level` (-1: to the end) is ready.
NmshError run_to_level(NmshStreamDecoder& dec, const void* data, size_t size, int level, NmshInfo* info,
                       std::string* detail) {
  if (level >= 0) dec.set_stop_after_level(level);
  NmshResult r = dec.append(data, size);
  while (r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady) {
    if (r.status == NmshStatus::HeaderReady && level > dec.info().level_count) {
      if (detail)
        *detail = "level " + std::to_string(level) + " requested, the stream has levels 0.." +
                  std::to_string(dec.info().level_count);
      if (info) *info = dec.info();
      return NmshError::InvalidArgument;
    }
    r = dec.append(nullptr, 0);
  }
  if (r.status == NmshStatus::NeedMoreData) r = dec.finish();
  if (info) *info = dec.info();
  if (r.status == NmshStatus::Error) {
    if (detail) *detail = dec.error_detail();
    return r.error;
  }
  return NmshError::None;
}
}  // namespace

NmshError decode_nmsh(const void* data, size_t size, int level, Mesh* out, NmshInfo* info, std::string* detail,
                      const NmshLimits& limits) {
  NmshStreamDecoder dec(limits);
  const NmshError e = run_to_level(dec, data, size, level, info, detail);
  if (e != NmshError::None) return e;
  if (!dec.take_mesh(out)) return NmshError::InvalidArgument;  // unreachable: run_to_level finished
  return NmshError::None;
}

NmshError decode_nmsh_pyramid(const void* data, size_t size, QuantizedPyramid* out, NmshInfo* info,
                              std::string* detail, const NmshLimits& limits) {
  NmshStreamDecoder dec(limits);
  dec.set_keep_pyramid(true);
  const NmshError e = run_to_level(dec, data, size, -1, info, detail);
  if (e != NmshError::None) return e;
  try {
    *out = dec.pyramid();
  } catch (...) {
    return NmshError::OutOfMemory;
  }
  return NmshError::None;
}

}  // namespace nmsh
