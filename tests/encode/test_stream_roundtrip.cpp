// Writer -> decoder round trips: the decoded meshes of every level are bit-identical
// to format/reconstruct.h's reconstruct_pyramid, in one call and streamed in any
// chunk size, for every base shape and coding mode.
#include <doctest/doctest.h>

#include <cstring>

#include "codec/encode/stream_writer.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "tests/encode/test_stream_pyramids.h"

using namespace nmsh;
using namespace nmsh::testing;

namespace {

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
}

std::vector<PyramidSpec> all_specs() {
  std::vector<PyramidSpec> specs;
  uint32_t seed = 1;
  for (BaseShape shape : {BaseShape::Octahedron, BaseShape::Icosahedron, BaseShape::OpenSquare, BaseShape::TwoOctahedra})
    for (EvenUpdate even : {EvenUpdate::None, EvenUpdate::Scalar, EvenUpdate::Vector})
      for (OddCoding odd : {OddCoding::Flagged, OddCoding::AllVector})
        for (bool random : {false, true}) {
          PyramidSpec s;
          s.shape = shape;
          s.even = even;
          s.odd = odd;
          s.random = random;
          s.levels = 2 + int(seed % 3);
          s.seed = seed++;
          specs.push_back(s);
        }
  return specs;
}

std::vector<uint8_t> encode(const QuantizedPyramid& p, StreamStats* stats = nullptr) {
  std::vector<uint8_t> bytes;
  std::string err;
  REQUIRE_MESSAGE(write_nmsh(p, StreamMetadata{}, &bytes, stats, &err), err);
  return bytes;
}

}  // namespace

TEST_CASE("decodeMatchesReconstructPyramidBitForBitAtEveryLevel") {
  for (const PyramidSpec& spec : all_specs()) {
    CAPTURE(spec.seed);
    const QuantizedPyramid p = make_pyramid(spec);
    std::vector<Mesh> ref;
    std::string err;
    REQUIRE(reconstruct_pyramid(p, &ref, &err));
    const std::vector<uint8_t> bytes = encode(p);
    for (int k = 0; k <= spec.levels; ++k) {
      Mesh m;
      std::string detail;
      REQUIRE_MESSAGE(decode_nmsh(bytes.data(), bytes.size(), k, &m, nullptr, &detail) == NmshError::None, detail);
      CHECK(same_bits(m.positions, ref[k].positions));
      CHECK(m.triangles == ref[k].triangles);
    }
    Mesh finest;
    REQUIRE(decode_nmsh(bytes.data(), bytes.size(), -1, &finest) == NmshError::None);
    CHECK(same_bits(finest.positions, ref.back().positions));
  }
}

TEST_CASE("decodedPyramidEqualsTheWrittenCoefficients") {
  for (const PyramidSpec& spec : all_specs()) {
    CAPTURE(spec.seed);
    const QuantizedPyramid p = make_pyramid(spec);
    const std::vector<uint8_t> bytes = encode(p);
    QuantizedPyramid d;
    NmshInfo info;
    REQUIRE(decode_nmsh_pyramid(bytes.data(), bytes.size(), &d, &info) == NmshError::None);
    CHECK(info.level_count == spec.levels);
    CHECK(d.base.grid == p.base.grid);
    CHECK(d.base.triangles == p.base.triangles);
    CHECK(d.base.origin == p.base.origin);
    CHECK(d.base.step == p.base.step);
    REQUIRE(d.levels.size() == p.levels.size());
    for (size_t l = 0; l < p.levels.size(); ++l) {
      const QuantizedLevel &a = p.levels[l], &b = d.levels[l];
      CHECK(b.params.step == a.params.step);
      CHECK(b.params.tangent_step == a.params.tangent_step);
      CHECK(b.params.even == a.params.even);
      CHECK(b.params.odd == a.params.odd);
      CHECK(b.non_normal == a.non_normal);
      CHECK(b.odd_scalar == a.odd_scalar);
      CHECK(b.odd_vector == a.odd_vector);
      CHECK(b.even_scalar == a.even_scalar);
      CHECK(b.even_vector == a.even_vector);
      CHECK(info.levels[l + 1].vertices == info.levels[l].vertices + info.levels[l].edges);
    }
  }
}

TEST_CASE("streamingInAnyChunkSizeReportsEveryLevelOnceInOrder") {
  PyramidSpec spec;
  spec.levels = 4;
  spec.even = EvenUpdate::Scalar;
  const QuantizedPyramid p = make_pyramid(spec);
  std::vector<Mesh> ref;
  std::string err;
  REQUIRE(reconstruct_pyramid(p, &ref, &err));
  StreamStats stats;
  const std::vector<uint8_t> bytes = encode(p, &stats);
  for (size_t chunk : {size_t(1), size_t(2), size_t(3), size_t(7), size_t(64), size_t(1000), bytes.size()}) {
    CAPTURE(chunk);
    NmshStreamDecoder dec;
    int expect_level = 0, headers = 0;
    bool finished = false;
    for (size_t off = 0; off < bytes.size() && !finished; off += chunk) {
      const size_t n = std::min(chunk, bytes.size() - off);
      for (NmshResult r = dec.append(bytes.data() + off, n);; r = dec.append(nullptr, 0)) {
        REQUIRE(r.status != NmshStatus::Error);
        if (r.status == NmshStatus::NeedMoreData) break;
        if (r.status == NmshStatus::Finished) {
          finished = true;
          break;
        }
        if (r.status == NmshStatus::HeaderReady) {
          ++headers;
          CHECK(dec.info().level_count == spec.levels);
          continue;
        }
        REQUIRE(r.level == expect_level);
        CHECK(same_bits(dec.positions(), ref[expect_level].positions));
        CHECK(dec.triangles() == ref[expect_level].triangles);
        CHECK(dec.info().levels[expect_level].chunk_bytes == stats.levels[expect_level].bytes);
        ++expect_level;
      }
    }
    CHECK(headers == 1);
    CHECK(expect_level == spec.levels + 1);
    CHECK(finished);
    CHECK(dec.finish().status == NmshStatus::Finished);
  }
}

TEST_CASE("writerStatsAddUpToTheStream") {
  PyramidSpec spec;
  spec.levels = 3;
  spec.even = EvenUpdate::Vector;
  const QuantizedPyramid p = make_pyramid(spec);
  StreamStats stats;
  const std::vector<uint8_t> bytes = encode(p, &stats);
  uint64_t sum = stats.header_bytes + stats.end_bytes;
  for (const ChunkStats& c : stats.levels) sum += c.bytes;
  CHECK(sum == bytes.size());
  CHECK(stats.total_bytes == bytes.size());
  const std::vector<wire::ChunkSpan> chunks = wire::list_chunks(bytes.data(), bytes.size());
  REQUIRE(chunks.size() == stats.levels.size() + 1);  // version 6: header, base, levels
  for (size_t l = 0; l < stats.levels.size(); ++l) {
    double bits = 0;
    for (double b : stats.levels[l].coded_bits) bits += b;
    // Range coder output = model cost + at most 2 bytes of its end (version 6: no leading
    // zero, the flush's zero bytes dropped, so up to a byte below the cost), plus the chunk
    // frame (type, varint length, CRC-16) and, in the base chunk, origin, step and predictor.
    const wire::ChunkFrame& f = chunks[l + 1].frame;
    const double frame = double(f.head + f.tail) + (l == 0 ? double(wire::base_fixed_bytes(wire::kVersion)) : 0);
    CHECK(double(stats.levels[l].bytes) <= frame + bits / 8 + 2);
    CHECK(double(stats.levels[l].bytes) >= frame + bits / 8 - 1);
  }
}
