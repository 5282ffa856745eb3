// Hostile headers: every count field at 0, 1 and its maximum, counts inconsistent with
// each other or with the bytes that follow, and limits. Each case is refused with the
// right error class and, measured by this binary's own operator new, without the heap
// ever holding more than a small fixed amount: nothing is allocated from a count the
// bytes have not backed (issue 12: a 24 KB stream claiming 3 vertices and 10^8
// triangles used to take 3.5 GB and 15 s).
#include <doctest/doctest.h>

#include <fstream>

#include "format/header.h"
#include "format/nmsh_decoder.h"

#include "tests/format/test_heap_peak.h"

using namespace nmsh;

namespace {

struct Counts {
  uint32_t V, E, F;
  int L = 0;
};

// A version-2 stream: header with these counts (L levels of zero steps), a base chunk
// of `base_bytes` pseudo-random coded bytes, no level chunks, an End chunk. All CRCs
// right, so only the counts are wrong.
std::vector<uint8_t> stream(const Counts& c, size_t base_bytes) {
  std::vector<uint8_t> out(wire::kMagic, wire::kMagic + 4);
  out.push_back(2);
  std::vector<uint8_t> h;
  h.push_back(0);
  h.push_back(uint8_t(c.L));
  wire::put_varint(c.V, &h);
  wire::put_varint(c.E, &h);
  wire::put_varint(c.F, &h);
  wire::put_varint(0, &h);
  wire::put_varint(0, &h);
  for (int k = 0; k < 6; ++k) wire::put_f32(0.0f, &h);
  for (int l = 0; l < c.L; ++l) {
    wire::put_f32(0.5f, &h);
    wire::put_f32(0.5f, &h);
    h.push_back(0);
  }
  wire::append_chunk(wire::kHeaderChunk, h.data(), h.size(), &out);
  std::vector<uint8_t> b;
  for (int k = 0; k < 4; ++k) wire::put_f32(k == 3 ? 0.01f : 0.0f, &b);
  uint32_t x = 0x12345678u;
  for (size_t i = 0; i < base_bytes; ++i) {
    x = x * 1664525u + 1013904223u;
    b.push_back(uint8_t(x >> 24));
  }
  wire::append_chunk(wire::kBaseChunk, b.data(), b.size(), &out);
  wire::append_chunk(wire::kEndChunk, nullptr, 0, &out);
  return out;
}

// The same in version 6's compact framing (spec sections 4 and 5): the header carries V,
// F and the boundary edges 2E - 3F (`boundary` overrides it, e.g. with an odd sum); the
// base's range-coded data may be any length, 0 included; no End chunk.
std::vector<uint8_t> stream_v6(const Counts& c, size_t base_bytes, int64_t boundary = -1) {
  std::vector<uint8_t> out(wire::kMagic, wire::kMagic + 4);
  out.push_back(6);
  std::vector<uint8_t> h;
  h.push_back(uint8_t(c.L | wire::kHeaderSourceCounts));
  wire::put_varint(c.V, &h);
  wire::put_varint(c.F, &h);
  wire::put_varint(uint32_t(boundary >= 0 ? boundary : 2 * int64_t(c.E) - 3 * int64_t(c.F)), &h);
  wire::put_varint(0, &h);
  wire::put_varint(0, &h);
  for (int l = 0; l < c.L; ++l) {
    h.push_back(0);
    wire::put_f32(0.5f, &h);
  }
  wire::append_chunk(wire::kHeaderChunk, h.data(), h.size(), &out, 6);
  std::vector<uint8_t> b;
  for (int k = 0; k < 4; ++k) wire::put_f32(k == 3 ? 0.01f : 0.0f, &b);
  b.push_back(0);  // Base_Predictor
  uint32_t x = 0x12345678u;
  for (size_t i = 0; i < base_bytes; ++i) {
    x = x * 1664525u + 1013904223u;
    b.push_back(uint8_t(x >> 24));
  }
  wire::append_chunk(wire::kBaseChunk, b.data(), b.size(), &out, 6);
  return out;
}

struct Outcome {
  NmshError error;
  std::string detail;
  size_t peak;
};

Outcome decode(const std::vector<uint8_t>& bytes, const NmshLimits& limits = {}) {
  Outcome o{};
  o.detail.reserve(512);  // not counted as the decoder's
  Mesh m;
  std::string detail;
  detail.reserve(512);
  o.peak = peak_during([&] { o.error = decode_nmsh(bytes.data(), bytes.size(), -1, &m, nullptr, &detail, limits); });
  o.detail = detail;
  return o;
}

constexpr size_t kSmallHeap = 1 << 20;  // what refusing a header may cost at most
constexpr uint32_t kMaxVarint = 0xFFFFFFFFu;

}  // namespace

TEST_CASE("theIssue12MemoryBombIsRefusedFromItsHeader") {
  // 24 KB: header claims V=3, E=1.5e8, F=1e8 (consistent as far as E against F goes).
  const std::vector<uint8_t> bomb = stream({3, 150000000, 100000000}, 24400);
  CHECK(bomb.size() > 24000);
  const Outcome o = decode(bomb);
  CHECK(o.error == NmshError::MalformedField);
  CHECK(o.detail.find("inconsistent") != std::string::npos);
  CHECK(o.peak < kSmallHeap);
  MESSAGE("the bomb: peak heap " << o.peak << " bytes");
}

TEST_CASE("eachCountAtZeroOneAndMaximumIsRefusedCheaply") {
  const Counts good{4, 6, 4};  // a tetrahedron
  for (int field = 0; field < 3; ++field)
    for (uint32_t value : {0u, 1u, kMaxVarint}) {
      Counts c = good;
      (field == 0 ? c.V : field == 1 ? c.E : c.F) = value;
      CAPTURE(field);
      CAPTURE(value);
      const Outcome o = decode(stream(c, 64));
      CHECK(o.error == NmshError::MalformedField);
      CHECK(o.peak < kSmallHeap);
    }
  // All three at the maximum, and at 2^31 - 1 (consistent, beyond every limit).
  const Outcome all_max = decode(stream({kMaxVarint, kMaxVarint, kMaxVarint}, 64));
  CHECK(all_max.error == NmshError::MalformedField);  // E > 2F/3 ... 3F > 2E
  const Outcome big = decode(stream({(1u << 30), (3u << 29) + 3, (1u << 30)}, 64));
  CHECK(big.error == NmshError::LimitExceeded);
  CHECK(big.peak < kSmallHeap);
}

TEST_CASE("countsInconsistentWithEachOtherAreMalformed") {
  struct Case {
    Counts c;
    const char* why;
  };
  const Case cases[] = {
      {{3, 3, 3}, "three vertices carry at most two triangles"},
      {{4, 7, 4}, "E > V(V-1)/2"},
      {{4, 3, 2}, "Euler: V - E + F > 2V/3"},
      {{10, 6, 4}, "Euler again: V + 3F > 3E"},
      {{13, 6, 4}, "V > 3F: a vertex in no triangle"},
      {{4, 13, 4}, "E > 3F"},
      {{4, 5, 4}, "3F > 2E"},
  };
  for (const Case& k : cases) {
    CAPTURE(k.why);
    const Outcome o = decode(stream(k.c, 64));
    CHECK(o.error == NmshError::MalformedField);
    CHECK(o.detail.find("inconsistent") != std::string::npos);
  }
  // The extremes that are consistent pass the header: a single triangle, the
  // two-triangle "pillow" on three vertices (the Euler bound is tight), a tetrahedron.
  for (const Counts& c : {Counts{3, 3, 1}, Counts{3, 3, 2}, Counts{4, 6, 4}}) {
    NmshInfo info;
    const std::vector<uint8_t> s = stream(c, 64);
    CHECK(nmsh_peek_header(s.data(), s.size(), &info).status == NmshStatus::HeaderReady);
  }
}

TEST_CASE("theFormatIndexLimitIsBelow2To31AtEveryLevel") {
  // A base of 2^20 triangles refined 11 times has 2^42: beyond the format, whatever
  // the decoder's limits.
  NmshLimits none;
  none.max_vertices = none.max_triangles = none.max_memory = UINT64_MAX;
  none.max_levels = 30;
  const Counts c{(1u << 19) + 2, 3u << 19, 1u << 20, 11};
  const Outcome o = decode(stream(c, 64), none);
  CHECK(o.error == NmshError::LimitExceeded);
  CHECK(o.detail.find("format's limit") != std::string::npos);
  // 2^31 - 1 triangles is within the format: 2^31 is not.
  NmshInfo info;
  std::string detail;
  auto header_of = [](const Counts& k) {
    const std::vector<uint8_t> s = stream(k, 0);
    return std::vector<uint8_t>(s.begin() + 10, s.begin() + 10 + (s[6] | s[7] << 8));
  };
  const std::vector<uint8_t> at = header_of({(1u << 30), (3u << 29), (1u << 30) - 1});  // F < 2^31: E = 1.5F
  info.version = 2;
  CHECK(wire::parse_header_payload(at.data(), at.size(), none, &info, &detail) == NmshError::None);
  const std::vector<uint8_t> beyond = header_of({(1u << 30), (3u << 30), (1u << 31)});
  CHECK(wire::parse_header_payload(beyond.data(), beyond.size(), none, &info, &detail) == NmshError::LimitExceeded);
}

TEST_CASE("countsTheChunkCannotHoldAreRefusedBeforeAllocating") {
  // Consistent, within raised limits, but 64 coded bytes cannot hold 10^6 triangles.
  NmshLimits raised;
  raised.max_vertices = raised.max_triangles = 1u << 30;
  raised.max_memory = UINT64_MAX;
  const Outcome o = decode(stream({500002, 1500000, 1000000}, 64), raised);
  CHECK(o.error == NmshError::MalformedField);
  CHECK(o.detail.find("cannot hold") != std::string::npos);
  CHECK(o.peak < kSmallHeap);
}

TEST_CASE("garbageThatCouldHoldTheCountsCostsOnlyWhatItDecodes") {
  // 24 KB could (by the entropy bound) hold 4e7 base triangles; random bytes decode to
  // an error long before, and the decoder's arrays grow only with what decoded.
  NmshLimits raised;
  raised.max_vertices = raised.max_triangles = 1u << 30;
  raised.max_memory = UINT64_MAX;
  const Outcome o = decode(stream({20000002, 60000000, 40000000}, 24400), raised);
  CHECK(o.error == NmshError::MalformedField);
  CHECK(o.peak < 20u << 20);  // the target: < 20 MB
  MESSAGE("24 KB of garbage claiming 4e7 triangles: peak heap " << o.peak << " bytes");
}

TEST_CASE("version 6: hostile counts are refused as cheaply, and an empty or short coded field backs nothing") {
  // The issue 12 bomb in compact framing: V = 3 cannot carry 1e8 triangles.
  const Outcome bomb = decode(stream_v6({3, 150000000, 100000000}, 24400));
  CHECK(bomb.error == NmshError::MalformedField);
  CHECK(bomb.detail.find("inconsistent") != std::string::npos);
  CHECK(bomb.peak < kSmallHeap);
  // 3F + boundary edges odd; the largest boundary count (E0 = 2^31 + 5 > 3 F0).
  const Outcome odd = decode(stream_v6({4, 6, 4}, 64, 1));
  CHECK(odd.error == NmshError::MalformedField);
  CHECK(odd.detail.find("odd sum") != std::string::npos);
  const Outcome wide = decode(stream_v6({4, 6, 4}, 64, kMaxVarint - 1));
  CHECK(wide.error == NmshError::MalformedField);
  CHECK(wide.detail.find("inconsistent") != std::string::npos);
  // Every count at its maximum: E0 = (3 F0 + B) / 2 = 2 (2^32 - 1) does not fit in 32 bits
  // but is consistent with V0 and F0 (section 5), so the format's index limit refuses it
  // (section 12). Clamping E0 to 32 bits would break V + 3F <= 3E and call it malformed.
  const Outcome all_max = decode(stream_v6({kMaxVarint, kMaxVarint, kMaxVarint}, 64, kMaxVarint));
  CHECK(all_max.error == NmshError::LimitExceeded);
  CHECK(all_max.detail.find("format's limit") != std::string::npos);
  CHECK(all_max.peak < kSmallHeap);
  // Consistent, within raised limits: a base with 0 or 64 coded bytes (zeros past the end
  // are only up to 4 bytes' worth) cannot hold 10^6 triangles.
  NmshLimits raised;
  raised.max_vertices = raised.max_triangles = 1u << 30;
  raised.max_memory = UINT64_MAX;
  for (size_t bytes : {size_t(0), size_t(64)}) {
    CAPTURE(bytes);
    const Outcome o = decode(stream_v6({500002, 1500000, 1000000}, bytes), raised);
    CHECK(o.error == NmshError::MalformedField);
    CHECK(o.detail.find("cannot hold") != std::string::npos);
    CHECK(o.peak < kSmallHeap);
  }
  // Garbage that could hold the counts decodes to an error with only what it decoded.
  const Outcome garbage = decode(stream_v6({20000002, 60000000, 40000000}, 24400), raised);
  CHECK(garbage.error == NmshError::MalformedField);
  CHECK(garbage.peak < 20u << 20);
  // Small counts over 0 to 8 coded bytes: an error or a valid mesh, never more than a
  // small heap (the decoder reads at most 4 zero bytes past a compact field).
  for (size_t bytes = 0; bytes <= 8; ++bytes) {
    CAPTURE(bytes);
    const Outcome o = decode(stream_v6({4, 6, 4}, bytes));
    CHECK(o.peak < kSmallHeap);
  }
}

TEST_CASE("decoderLimitsNameTheLimit") {
  const Counts c{12, 30, 20, 6};  // icosahedron, 6 levels: 40962 vertices, 81920 triangles
  const std::vector<uint8_t> s = stream(c, 64);
  NmshLimits l;
  l.max_vertices = 40961;
  Outcome o = decode(s, l);
  CHECK(o.error == NmshError::LimitExceeded);
  CHECK(o.detail.find("max_vertices = 40961") != std::string::npos);
  l = NmshLimits{};
  l.max_triangles = 81919;
  o = decode(s, l);
  CHECK(o.error == NmshError::LimitExceeded);
  CHECK(o.detail.find("max_triangles = 81919") != std::string::npos);
  l = NmshLimits{};
  l.max_memory = 1000000;
  o = decode(s, l);
  CHECK(o.error == NmshError::LimitExceeded);
  CHECK(o.detail.find("max_memory = 1000000") != std::string::npos);
  // Limits apply to the levels decoded: level 2 of the same stream is within them.
  NmshStreamDecoder dec(l);
  dec.set_stop_after_level(2);
  CHECK(dec.append(s.data(), s.size()).status == NmshStatus::HeaderReady);
}

TEST_CASE("theMemoryEstimateBoundsTheDecodersPeakHeap") {
  // Golden streams of every kind, decoded with the pyramid kept and not.
  const std::string dir = std::string(NMSH_CORPUS_DIR) + "/golden/";
  for (const char* name : {"icosahedron-vnm-3.nmsh", "icosahedron-vnm-3-butterfly-v2.nmsh", "square-vvm-3.nmsh",
                           "two-components-vnm-2.nmsh", "octahedron-inm-3.nmsh"}) {
    CAPTURE(name);
    std::ifstream f(dir + name, std::ios::binary);
    REQUIRE(f.good());
    const std::vector<uint8_t> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    NmshInfo info;
    REQUIRE(nmsh_peek_header(b.data(), b.size(), &info).status == NmshStatus::HeaderReady);
    const uint64_t estimate = decoder_memory_bytes(info, info.level_count);
    const Outcome o = decode(b);
    REQUIRE(o.error == NmshError::None);
    // Fixed costs (models, decoder state, strings) on top of the per-element estimate.
    CHECK(o.peak <= estimate + 64 * 1024);
  }
}

namespace {
// `b` with its header chunk replaced by one written from `info` (CRC recomputed).
std::vector<uint8_t> with_header(const std::vector<uint8_t>& b, const NmshInfo& info) {
  const size_t old_len = wire::load_u32(&b[6]);
  std::vector<uint8_t> payload, out(b.begin(), b.begin() + 5);
  wire::write_header_payload(info, &payload);
  wire::append_chunk(wire::kHeaderChunk, payload.data(), payload.size(), &out);
  out.insert(out.end(), b.begin() + 5 + 9 + old_len, b.end());
  return out;
}
}  // namespace

TEST_CASE("aReconstructionWithNonFiniteCoordinatesIsRefusedAfterTheLastFiniteLevel") {
  // Version 1 (f64 steps): every step near the largest double overflows the positions.
  std::ifstream f(std::string(NMSH_CORPUS_DIR) + "/golden/icosahedron-vnm-3.nmsh", std::ios::binary);
  const std::vector<uint8_t> good((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  NmshInfo info;
  REQUIRE(nmsh_peek_header(good.data(), good.size(), &info).status == NmshStatus::HeaderReady);
  REQUIRE(info.version == 1);
  for (int l = 1; l <= info.level_count; ++l) info.levels[l].params.step = info.levels[l].params.tangent_step = 1e308;
  const std::vector<uint8_t> bad = with_header(good, info);
  Mesh m;
  std::string detail;
  CHECK(decode_nmsh(bad.data(), bad.size(), -1, &m, nullptr, &detail) == NmshError::NonFinite);
  CHECK(detail.find("non-finite") != std::string::npos);
  CHECK(std::string(nmsh_error_message(NmshError::NonFinite)).find("non-finite") != std::string::npos);
  // The base is finite and stays deliverable; the streaming decoder keeps the last
  // finite level on show after the error.
  CHECK(decode_nmsh(bad.data(), bad.size(), 0, &m) == NmshError::None);
  NmshStreamDecoder dec;
  NmshResult r = dec.append(bad.data(), bad.size());
  int last = -1;
  while (r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady) {
    if (r.status == NmshStatus::LevelReady) last = r.level;
    r = dec.append(nullptr, 0);
  }
  CHECK(r.status == NmshStatus::Error);
  CHECK(r.error == NmshError::NonFinite);
  REQUIRE(last >= 0);
  CHECK(dec.level() == last);
  CHECK(dec.positions().size() == info.levels[last].vertices);
  for (const Vec3& p : dec.positions()) CHECK(is_finite(p));
  // The same stream with its steps unchanged decodes (the header rewrite is faithful).
  NmshInfo same;
  REQUIRE(nmsh_peek_header(good.data(), good.size(), &same).status == NmshStatus::HeaderReady);
  const std::vector<uint8_t> rewritten = with_header(good, same);
  CHECK(rewritten == good);
}
