#include "codec/encode/stream_writer.h"

#include <cmath>
#include <cstdint>
#include <memory>

#include "codec/encode/range_encoder.h"
#include "format/base_coding.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "format/reconstruct.h"
#include "format/refine.h"

namespace nmsh {

namespace {

// The encoder side of the coder interface in format/coefficient_coding.h; charges
// every bit's cost to the stream being coded.
struct EncodingCoder {
  static constexpr bool kEncoding = true;
  RangeEncoder& enc;
  ChunkStats* stats;
  bool collect;
  coding::Stream current = coding::Stream::BaseConnectivity;
  double last_cost = 0;

  int bit(BitModel& m, int b) {
    enc.bit(m, b);
    return b;
  }
  uint32_t direct(uint32_t v, int n) {
    enc.direct_bits(v, n);
    return v;
  }
  void stream(coding::Stream s) {
    charge();
    current = s;
  }
  void symbol(int64_t v) {
    const int i = static_cast<int>(current);
    ++stats->symbols[i];
    if (collect) stats->values[i].push_back(v);
  }
  bool ok() const { return true; }
  void charge() {
    stats->coded_bits[static_cast<int>(current)] += enc.cost_bits() - last_cost;
    last_cost = enc.cost_bits();
  }
};

bool fail(std::string* error, const std::string& msg) {
  if (error) *error = msg;
  return false;
}

bool valid_step(double s) { return std::isfinite(s) && s >= 0; }

bool check_level(const QuantizedLevel& q, uint64_t V, uint64_t E, int k, int version, std::string* error) {
  const std::string which = "level " + std::to_string(k) + ": ";
  if (!valid_step(q.params.step) || !valid_step(q.params.tangent_step))
    return fail(error, which + "quantization steps must be finite and non-negative");
  if (version >= 2 && !(wire::exact_in_f32(q.params.step) && wire::exact_in_f32(q.params.tangent_step)))
    return fail(error, which + "quantization steps must be binary32 values in format version 2");
  if (uint8_t(q.params.even) > 2 || uint8_t(q.params.odd) > 1 || uint8_t(q.params.predictor) > 1)
    return fail(error, which + "invalid mode");
  if (q.params.curve && version < wire::kCurvePredictorVersion)
    return fail(error, which + "the curve predictor needs format version 7");
  if (q.params.curve && q.params.odd == OddCoding::AllVector)
    return fail(error, which + "the curve predictor needs flagged odd coding");
  if (q.non_normal.size() != E || q.odd_scalar.size() != E || q.odd_vector.size() != E)
    return fail(error, which + "odd coefficient arrays must have " + std::to_string(E) + " entries");
  if (q.params.even == EvenUpdate::Scalar && q.even_scalar.size() != V)
    return fail(error, which + "even_scalar must have " + std::to_string(V) + " entries");
  if (q.params.even == EvenUpdate::Vector && q.even_vector.size() != V)
    return fail(error, which + "even_vector must have " + std::to_string(V) + " entries");
  const bool all_vector = q.params.odd == OddCoding::AllVector;
  for (size_t e = 0; e < E; ++e) {
    if (q.non_normal[e] > 1) return fail(error, which + "non_normal flags must be 0 or 1");
    if (all_vector && !q.non_normal[e]) return fail(error, which + "AllVector levels need every non_normal flag set");
    if (q.odd_scalar[e] == INT32_MIN || q.odd_vector[e][0] == INT32_MIN || q.odd_vector[e][1] == INT32_MIN ||
        q.odd_vector[e][2] == INT32_MIN)
      return fail(error, which + "coefficient INT32_MIN cannot be coded");
  }
  for (int32_t v : q.even_scalar)
    if (v == INT32_MIN) return fail(error, which + "coefficient INT32_MIN cannot be coded");
  for (const IVec3& v : q.even_vector)
    if (v[0] == INT32_MIN || v[1] == INT32_MIN || v[2] == INT32_MIN)
      return fail(error, which + "coefficient INT32_MIN cannot be coded");
  return true;
}

// Version 3 and later: the base position predictor that codes `grid` in the fewest bytes, each
// candidate coded from the models the connectivity left (9 passes over the base's
// positions, 18 from version 5 with both orders: a fraction of the level chunks' work).
coding::BasePredictor cheapest_base_predictor(const coding::ChunkModels& after_connectivity,
                                              const std::vector<Tri>& tris,
                                              const std::vector<coding::VertexBirth>& births,
                                              const std::vector<IVec3>& grid, int version) {
  const bool compact = version >= wire::kCompactFramingVersion;
  coding::BasePredictor best;
  size_t best_bytes = SIZE_MAX;
  std::vector<uint8_t> scratch;
  const coding::Parallelograms pg(tris, grid.size());
  for (const coding::BasePredictor& p : coding::base_predictor_candidates(version)) {
    auto models = std::make_unique<coding::ChunkModels>(after_connectivity);
    scratch.clear();
    RangeEncoder enc(&scratch, compact);
    ChunkStats cs;
    EncodingCoder c{enc, &cs, false};
    std::vector<IVec3> g = grid;
    coding::code_base_positions(c, *models, tris, births, p, g, &pg);
    enc.flush();
    if (scratch.size() < best_bytes) best_bytes = scratch.size(), best = p;
  }
  return best;
}

}  // namespace

bool write_nmsh(const QuantizedPyramid& P, const StreamMetadata& meta, std::vector<uint8_t>* out,
                StreamStats* stats, std::string* error, const StreamStatsOptions& options) {
  const QuantizedBase& B = P.base;
  const int L = static_cast<int>(P.levels.size());
  const int version = meta.format_version;
  // Version 6: varint chunk lengths, CRC-16 on short chunks, compact range-coder ends,
  // no End chunk (format/chunk_frame.h, spec sections 4 and 11.1).
  const bool compact = version >= wire::kCompactFramingVersion;
  if (version < wire::kOldestVersion || version > wire::kVersion)
    return fail(error, "format version " + std::to_string(version) + " cannot be written (1 to " + std::to_string(wire::kVersion) + ")");

  if (L > wire::kFormatMaxLevels) return fail(error, "too many levels (" + std::to_string(L) + ", at most 30)");
  const uint32_t V = static_cast<uint32_t>(B.grid.size());
  if (B.grid.size() >= (uint64_t(1) << 31) || B.triangles.empty() || V < 3)
    return fail(error, "base mesh needs at least 3 vertices and 1 triangle");
  if (!is_finite(B.origin) || !valid_step(B.step)) return fail(error, "base origin and step must be finite, step >= 0");
  if (version >= 2 && !(wire::exact_in_f32(B.origin.x) && wire::exact_in_f32(B.origin.y) &&
                        wire::exact_in_f32(B.origin.z) && wire::exact_in_f32(B.step)))
    return fail(error, "base origin and step must be binary32 values from format version 2 on (round them before coding)");
  for (const IVec3& g : B.grid)
    for (int d = 0; d < 3; ++d)
      if (g[d] < -coding::kMaxBaseGrid || g[d] > coding::kMaxBaseGrid)
        return fail(error, "base grid value " + std::to_string(g[d]) + " beyond +-2^30");
  LevelTopology topo;
  std::string err;
  if (!build_base_topology(B.triangles, V, &topo, &err)) return fail(error, "base mesh: " + err);
  {
    std::vector<uint8_t> used(V, 0);
    for (const Tri& t : B.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
    for (uint32_t v = 0; v < V; ++v)
      if (!used[v]) return fail(error, "base vertex " + std::to_string(v) + " is in no triangle");
  }

  if (version == 1)
    for (const QuantizedLevel& q : P.levels)
      if (q.params.predictor != OddPredictor::Midpoint)
        return fail(error, "format version 1 has no butterfly predictor");
  NmshInfo info;
  info.version = uint8_t(version);
  info.level_count = L;
  info.levels.resize(size_t(L) + 1);
  info.source_vertices = meta.source_vertices;
  info.source_triangles = meta.source_triangles;
  for (int d = 0; d < 3; ++d) {
    info.source_bbox_min[d] = float(meta.source_bbox_min[d]);
    info.source_bbox_max[d] = float(meta.source_bbox_max[d]);
  }
  const uint64_t F = B.triangles.size(), E = topo.edge_count();
  const NmshLimits limits;
  for (int l = 0; l <= L; ++l) {
    const LevelCounts c = level_counts(V, E, F, l);
    if (c.vertices > limits.max_vertices || c.edges >= (uint64_t(1) << 31) || c.triangles >= (uint64_t(1) << 31))
      return fail(error, "level " + std::to_string(l) + " has " + std::to_string(c.vertices) +
                             " vertices, beyond the decoder limit of 2^28");
    info.levels[l].vertices = c.vertices;
    info.levels[l].edges = c.edges;
    info.levels[l].triangles = c.triangles;
    if (l >= 1) {
      if (!check_level(P.levels[l - 1], info.levels[l - 1].vertices, info.levels[l - 1].edges, l, version, error))
        return false;
      info.levels[l].params = P.levels[l - 1].params;
    }
  }

  if (stats) {
    *stats = StreamStats{};
    stats->levels.resize(size_t(L) + 1);
  }
  ChunkStats scratch;
  out->clear();
  out->insert(out->end(), wire::kMagic, wire::kMagic + 4);
  out->push_back(uint8_t(version));
  std::vector<uint8_t> payload;
  wire::write_header_payload(info, &payload);
  wire::append_chunk(wire::kHeaderChunk, payload.data(), payload.size(), out, version);
  if (stats) stats->header_bytes = out->size();

  // Base chunk.
  coding::ChunkModels models;
  {
    payload.clear();
    for (double v : {B.origin.x, B.origin.y, B.origin.z, B.step}) {
      if (version == 1) wire::put_f64(v, &payload);
      else wire::put_f32(float(v), &payload);
    }
    const size_t predictor_at = payload.size();
    if (version >= 3) payload.push_back(0);  // Base_Predictor, chosen below
    RangeEncoder enc(&payload, compact);
    ChunkStats* cs = stats ? &stats->levels[0] : &scratch;
    EncodingCoder c{enc, cs, stats && options.collect_symbols};
    std::vector<Tri> tris = B.triangles;
    std::vector<IVec3> grid = B.grid;
    if (version == 1) {
      coding::code_base(c, models, V, tris, grid);
    } else {
      std::vector<uint32_t> order;
      std::vector<coding::VertexBirth> births;
      if (!coding::code_base_connectivity(c, models, V, tris, &order, &births, version))
        return fail(error, "base mesh: not an oriented manifold with every vertex in a triangle");
      bool same = tris == B.triangles;
      for (uint32_t v = 0; same && v < V; ++v) same = order[v] == v;
      if (!same)
        return fail(error, "base mesh is not in traversal order (put it there with coding::base_traversal_order)");
      coding::BasePredictor predictor;
      if (version >= 3) {
        if (meta.base_predictor < 0) predictor = cheapest_base_predictor(models, tris, births, grid, version);
        else if (meta.base_predictor > 255 || !coding::parse_predictor_byte(uint8_t(meta.base_predictor), &predictor, version))
          return fail(error, "base predictor " + std::to_string(meta.base_predictor) + " is not defined");
        payload[predictor_at] = coding::predictor_byte(predictor);
      }
      coding::code_base_positions(c, models, tris, births, predictor, grid);
    }
    enc.flush();
    c.charge();
    const size_t before = out->size();
    wire::append_chunk(wire::kBaseChunk, payload.data(), payload.size(), out, version);
    cs->bytes = out->size() - before;
  }

  // Level chunks, each with the parent view of the level before; version 2 contexts
  // also need the predictions, so the writer reconstructs every level as the decoder does.
  LevelGeometry geom, fine_geom;
  reconstruct_base(B, topo, &geom);
  OddPrediction pred;
  std::vector<uint32_t> hint;
  coding::ParentView parent;
  std::vector<int32_t> coef;
  std::vector<uint8_t> flag;
  for (int l = 1; l <= L; ++l) {
    QuantizedLevel q = P.levels[l - 1];  // code_level assigns values back
    const uint32_t Vc = topo.vertex_count, Ec = topo.edge_count();
    payload.clear();
    models = coding::ChunkModels{};
    RangeEncoder enc(&payload, compact);
    ChunkStats* cs = stats ? &stats->levels[l] : &scratch;
    EncodingCoder c{enc, cs, stats && options.collect_symbols, coding::Stream::Flags};
    predict_odd(topo, geom.positions, q.params.predictor, &pred);
    if (version >= 2) coding::offset_hints(pred.offset, q.params.step, &hint);
    coding::code_level(c, models, topo, parent, q, version >= 2 ? hint.data() : nullptr);
    enc.flush();
    c.charge();
    const size_t before = out->size();
    wire::append_chunk(wire::kLevelChunk, payload.data(), payload.size(), out, version);
    cs->bytes = out->size() - before;
    coding::collect_parent(q, Vc, Ec, &coef, &flag);
    parent.present = true;
    parent.prev_vertices = Vc;
    parent.prev_edges = Ec;
    parent.prev_even = q.params.even != EvenUpdate::None;
    parent.coef = coef.data();
    parent.flag = flag.data();
    if (l < L) {
      apply_level(topo, geom, pred, q, &fine_geom);
      std::swap(geom, fine_geom);
      LevelTopology fine;
      refine_topology(topo, &fine);
      topo = std::move(fine);
    }
  }
  const size_t before_end = out->size();
  if (!compact) wire::append_chunk(wire::kEndChunk, nullptr, 0, out, version);
  if (stats) {
    stats->end_bytes = out->size() - before_end;
    stats->total_bytes = out->size();
  }
  return true;
}

}  // namespace nmsh
