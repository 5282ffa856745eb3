// Format version 6's compact framing (spec sections 4, 5, 8 and 11.1), written by the
// stream writer and read by the decoder: varint chunk lengths across their byte-count
// boundaries, CRC-16 / CRC-32 by length, no End chunk, the compact range-coder ends (both
// final values, and one byte string per field), truncation and corruption, and the same
// decoded meshes as version 5 from the same pyramid.
#include <doctest/doctest.h>

#include <cstring>
#include <random>
#include <set>

#include "codec/encode/range_encoder.h"
#include "codec/encode/stream_writer.h"
#include "format/checksum.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "format/range_decoder.h"
#include "tests/encode/test_stream_pyramids.h"

using namespace nmsh;
using namespace nmsh::testing;

namespace {

std::vector<uint8_t> write(const QuantizedPyramid& p, int version, StreamStats* stats = nullptr) {
  std::vector<uint8_t> out;
  StreamMetadata meta;
  meta.format_version = version;
  std::string err;
  REQUIRE_MESSAGE(write_nmsh(p, meta, &out, stats, &err), err);
  return out;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// A compact field of `bits` random modelled bits under one model, skewed by `p1`.
std::vector<uint8_t> compact_field(std::mt19937& rng, int bits, double p1, std::vector<int>* coded) {
  std::vector<uint8_t> out;
  RangeEncoder enc(&out, true);
  BitModel m;
  std::bernoulli_distribution d(p1);
  coded->clear();
  for (int i = 0; i < bits; ++i) {
    const int b = d(rng);
    coded->push_back(b);
    enc.bit(m, b);
  }
  enc.flush();
  return out;
}

// Decodes `n` bits of a compact field; true if they match and the end rule holds.
bool decodes(const std::vector<uint8_t>& field, const std::vector<int>& want) {
  RangeDecoder dec;
  if (!dec.init(field.data(), field.size(), true)) return false;
  BitModel m;
  for (int b : want)
    if (dec.bit(m) != b) return false;
  return dec.finished_exactly();
}

}  // namespace

TEST_CASE("version 6 chunk lengths are varints of 1 to 3 bytes and the check is CRC-16 up to 4,080 bytes") {
  for (uint32_t n : {0u, 1u, 127u, 128u, 4080u, 4081u, 16383u, 16384u, 70000u}) {
    CAPTURE(n);
    std::vector<uint8_t> payload(n);
    for (uint32_t i = 0; i < n; ++i) payload[i] = uint8_t(i * 7 + 3);
    std::vector<uint8_t> b = {'N', 'M', 'S', 'H', 6};
    wire::append_chunk('L', payload.data(), n, &b, 6);
    const std::vector<wire::ChunkSpan> cs = wire::list_chunks(b.data(), b.size());
    REQUIRE(cs.size() == 1);
    const wire::ChunkFrame& f = cs[0].frame;
    CHECK(f.length == n);
    CHECK(f.head == (n < 128 ? 2u : n < 16384 ? 3u : 4u));
    CHECK(f.tail == (n <= 4080 ? 2u : 4u));
    CHECK(b.size() == 5 + f.total());
    const uint32_t want = n <= 4080 ? crc16(&b[5], f.head + n) : crc32(&b[5], f.head + n);
    CHECK(wire::stored_chunk_check(&b[5], f, 6) == want);
    // A frame head that has not all arrived waits; the varint's bytes arrive one by one.
    wire::ChunkFrame g;
    for (size_t avail = 0; avail < f.head; ++avail)
      CHECK(wire::read_chunk_frame(&b[5], avail, 6, &g) == wire::FrameRead::NeedMoreData);
    CHECK(wire::read_chunk_frame(&b[5], f.head, 6, &g) == wire::FrameRead::Ok);
  }
  // 2^30 is the limit; 2^30 + 1 and a varint running past 5 bytes are beyond it.
  const uint8_t at_limit[] = {'L', 0x80, 0x80, 0x80, 0x80, 0x04};
  const uint8_t above[] = {'L', 0x81, 0x80, 0x80, 0x80, 0x04};
  const uint8_t endless[] = {'L', 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  wire::ChunkFrame f;
  CHECK(wire::read_chunk_frame(at_limit, 6, 6, &f) == wire::FrameRead::Ok);
  CHECK(f.length == (1u << 30));
  CHECK(wire::read_chunk_frame(above, 6, 6, &f) == wire::FrameRead::LengthBeyondLimit);
  CHECK(wire::read_chunk_frame(endless, 6, 6, &f) == wire::FrameRead::LengthBeyondLimit);
}

TEST_CASE("compact range-coder fields decode, end in both final values, and have one byte string each") {
  std::mt19937 rng(6);
  int zero_ends = 0, other_ends = 0, empty = 0, rejected = 0, variants = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<int> bits;
    const int n = int(rng() % 200);
    const double p1 = (rng() % 100) / 100.0;
    const std::vector<uint8_t> field = compact_field(rng, n, p1, &bits);
    REQUIRE(decodes(field, bits));
    // The classic field of the same bits is 4 or 5 bytes longer (leading zero, flush).
    std::vector<uint8_t> classic;
    {
      RangeEncoder enc(&classic);
      BitModel m;
      for (int b : bits) enc.bit(m, b);
      enc.flush();
    }
    CHECK(classic.size() >= field.size() + 4);
    CHECK(classic.size() <= field.size() + 5);
    if (field.empty()) ++empty;
    // Which final value the writer took: 3 or 4 bytes read past the end.
    RangeDecoder dec;
    REQUIRE(dec.init(field.data(), field.size(), true));
    BitModel m;
    for (size_t i = 0; i < bits.size(); ++i) dec.bit(m);
    const size_t past = dec.consumed(field.data()) - field.size();
    CHECK((past == 3 || past == 4));
    (past == 4 ? zero_ends : other_ends)++;
    // Any other byte string for the same bits is malformed: a byte more (any value), a byte
    // less, or another last byte.
    std::vector<std::vector<uint8_t>> others;
    for (uint8_t x : {uint8_t(0), uint8_t(1), uint8_t(0x80), uint8_t(0xFF)}) {
      others.push_back(field);
      others.back().push_back(x);
    }
    if (!field.empty()) {
      others.push_back(std::vector<uint8_t>(field.begin(), field.end() - 1));
      for (uint8_t x : {uint8_t(1), uint8_t(0x40)}) {
        others.push_back(field);
        others.back().back() ^= x;
      }
    }
    for (const std::vector<uint8_t>& o : others) {
      ++variants;
      if (!decodes(o, bits)) ++rejected;
    }
  }
  MESSAGE("compact ends: " << zero_ends << " at a multiple of 2^32, " << other_ends << " of 2^24, " << empty
                           << " empty fields");
  CHECK(zero_ends > 0);
  CHECK(other_ends > 0);
  CHECK(rejected == variants);
}

TEST_CASE("a version 6 stream decodes to version 5's meshes with 2- and 3-byte lengths and CRC-32 chunks") {
  PyramidSpec spec;
  spec.shape = BaseShape::Torus;
  spec.levels = 6;
  spec.even = EvenUpdate::Scalar;
  spec.predictor = OddPredictor::Butterfly;
  spec.version = 6;
  spec.random = true;
  spec.tangent_factor = 1;
  spec.seed = 61;
  const QuantizedPyramid p = make_pyramid(spec);
  StreamStats s5, s6;
  const std::vector<uint8_t> v5 = write(p, 5, &s5), v6 = write(p, 6, &s6);
  const std::vector<wire::ChunkSpan> cs = wire::list_chunks(v6.data(), v6.size());
  REQUIRE(cs.size() == size_t(spec.levels) + 2);  // header, base, levels: no End chunk
  std::set<size_t> heads, tails;
  for (const wire::ChunkSpan& c : cs) heads.insert(c.frame.head), tails.insert(c.frame.tail);
  CHECK(heads.count(2));
  CHECK(heads.count(3));
  CHECK(heads.count(4));  // the last level: more than 16,383 bytes
  CHECK(tails.count(2));
  CHECK(tails.count(4));
  CHECK(cs.back().end() == v6.size());
  CHECK(s6.end_bytes == 0);
  // Per chunk: the frame and range-coder ends shrink, the coded bits are the same.
  for (int l = 0; l <= spec.levels; ++l) {
    CAPTURE(l);
    CHECK(s6.levels[l].bytes < s5.levels[l].bytes);
    CHECK(s6.levels[l].bytes + 16 >= s5.levels[l].bytes);
  }
  for (int l = 0; l <= spec.levels; ++l) {
    Mesh a, b;
    REQUIRE(decode_nmsh(v5.data(), v5.size(), l, &a) == NmshError::None);
    REQUIRE(decode_nmsh(v6.data(), v6.size(), l, &b) == NmshError::None);
    CHECK(same_bits(a.positions, b.positions));
    CHECK(a.triangles == b.triangles);
  }
  QuantizedPyramid back;
  NmshInfo info;
  REQUIRE(decode_nmsh_pyramid(v6.data(), v6.size(), &back, &info) == NmshError::None);
  CHECK(info.version == 6);
  CHECK(write(back, 6) == v6);  // the writer is deterministic and the decoder gives back what it wrote
  CHECK(write(back, 5) == v5);
}

TEST_CASE("a truncated version 6 stream yields its complete levels and a flipped byte is an error") {
  PyramidSpec spec;
  spec.shape = BaseShape::OpenSquare;
  spec.levels = 3;
  spec.predictor = OddPredictor::Butterfly;
  spec.version = 6;
  spec.random = true;
  spec.seed = 62;
  const std::vector<uint8_t> b = write(make_pyramid(spec), 6);
  const std::vector<wire::ChunkSpan> cs = wire::list_chunks(b.data(), b.size());
  REQUIRE(cs.size() == 5);
  for (size_t n = 0; n < b.size(); ++n) {
    CAPTURE(n);
    int complete = -1;  // levels whose chunk ends within the prefix
    for (size_t i = 1; i < cs.size(); ++i) complete += cs[i].end() <= n;
    Mesh m;
    CHECK(decode_nmsh(b.data(), n, -1, &m) == NmshError::Truncated);
    if (complete >= 0) CHECK(decode_nmsh(b.data(), n, complete, &m) == NmshError::None);
    if (complete + 1 <= spec.levels) CHECK(decode_nmsh(b.data(), n, complete + 1, &m) == NmshError::Truncated);
  }
  Mesh m;
  CHECK(decode_nmsh(b.data(), b.size(), -1, &m) == NmshError::None);
  // Every single-bit flip after the preamble: a checksum mismatch (the CRC-16 catches every
  // one), or, in a length varint, a chunk that ends elsewhere (truncated, limit, mismatch).
  int checksum = 0;
  for (size_t i = 5; i < b.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> x = b;
      x[i] ^= uint8_t(1 << bit);
      CAPTURE(i);
      CAPTURE(bit);
      const NmshError e = decode_nmsh(x.data(), x.size(), -1, &m);
      CHECK(e != NmshError::None);
      checksum += e == NmshError::ChecksumMismatch;
    }
  CHECK(checksum > int(8 * (b.size() - 5)) * 9 / 10);
}
