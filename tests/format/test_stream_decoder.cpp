// The decoder library alone (links only nmsh_decoder) against the golden files:
// recorded hashes at every level, every prefix, every single-bit flip, the named
// error of every invalid file, limits, peeking, and the streaming state machine.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "format/checksum.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "format/reconstruct.h"
#include "format/refine_triangles.h"
#include "tests/format/test_golden_hash.h"

using namespace nmsh;
using namespace nmsh::testing;

namespace {

const std::string kGolden = std::string(NMSH_CORPUS_DIR) + "/golden";

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  REQUIRE_MESSAGE(f.good(), path);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

struct GoldenLevel {
  int level;
  size_t vertices, triangles;
  std::string hash;
};
std::map<std::string, std::vector<GoldenLevel>> golden_hashes() {
  std::map<std::string, std::vector<GoldenLevel>> out;
  std::ifstream f(kGolden + "/hashes.txt");
  REQUIRE(f.good());
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string name;
    GoldenLevel g;
    s >> name >> g.level >> g.vertices >> g.triangles >> g.hash;
    out[name].push_back(g);
  }
  REQUIRE(out.size() >= 4);
  return out;
}

// End offset of every chunk (after the 5-byte preamble), to know which levels a
// prefix holds: the header, base, level and unknown chunks each end somewhere. Any
// version's frames (format/chunk_frame.h).
struct ChunkEnd {
  uint8_t type;
  size_t end;
  wire::ChunkSpan span;
};
std::vector<ChunkEnd> chunk_ends(const std::vector<uint8_t>& b) {
  std::vector<ChunkEnd> out;
  for (const wire::ChunkSpan& c : wire::list_chunks(b.data(), b.size())) out.push_back({c.frame.type, c.end(), c});
  return out;
}

// `good` with byte i XORed by x, and the check of the chunk holding it repaired when i is
// in that chunk's payload (so the decoder meets the corruption instead of a checksum error).
std::vector<uint8_t> flip_with_crc(const std::vector<uint8_t>& good, const std::vector<ChunkEnd>& ends, size_t i,
                                   uint8_t x) {
  std::vector<uint8_t> b = good;
  b[i] ^= x;
  for (const ChunkEnd& c : ends) {
    if (i < c.end) {
      const wire::ChunkSpan& s = c.span;
      if (i >= s.payload() && i < s.payload() + s.frame.length)
        wire::rewrite_chunk_check(&b[s.offset], s.frame, good[4]);
      break;
    }
  }
  return b;
}

NmshError error_named(const std::string& s) {
  static const std::map<std::string, NmshError> names = {
      {"BadMagic", NmshError::BadMagic},           {"UnsupportedVersion", NmshError::UnsupportedVersion},
      {"ChecksumMismatch", NmshError::ChecksumMismatch}, {"MalformedField", NmshError::MalformedField},
      {"TrailingBytes", NmshError::TrailingBytes}, {"LimitExceeded", NmshError::LimitExceeded},
      {"Truncated", NmshError::Truncated}};
  REQUIRE_MESSAGE(names.count(s), s);
  return names.at(s);
}

// Decodes from an exact-size heap copy so that ASan sees any read past the end.
NmshError decode_exact(const std::vector<uint8_t>& b, size_t n, int level, Mesh* m) {
  std::unique_ptr<uint8_t[]> copy(new uint8_t[n ? n : 1]);
  std::copy(b.begin(), b.begin() + std::ptrdiff_t(n), copy.get());
  return decode_nmsh(copy.get(), n, level, m);
}

}  // namespace

TEST_CASE("goldenFilesDecodeToTheRecordedMeshAtEveryLevel") {
  for (auto& [name, levels] : golden_hashes()) {
    const std::string file = name;  // a copy: clang 14 cannot capture a structured binding
    CAPTURE(file);
    const std::vector<uint8_t> b = read_file(kGolden + "/" + name);
    for (const GoldenLevel& g : levels) {
      CAPTURE(g.level);
      Mesh m;
      std::string detail;
      REQUIRE_MESSAGE(decode_nmsh(b.data(), b.size(), g.level, &m, nullptr, &detail) == NmshError::None, detail);
      CHECK(m.positions.size() == g.vertices);
      CHECK(m.triangles.size() == g.triangles);
      CHECK(hex64(golden_hash(m)) == g.hash);
    }
    // The quantized pyramid the stream carries reconstructs to the same meshes through
    // the normative reconstruction.
    QuantizedPyramid p;
    REQUIRE(decode_nmsh_pyramid(b.data(), b.size(), &p) == NmshError::None);
    std::vector<Mesh> ref;
    std::string err;
    REQUIRE(reconstruct_pyramid(p, &ref, &err));
    REQUIRE(ref.size() == levels.size());
    for (const GoldenLevel& g : levels) CHECK(hex64(golden_hash(ref[g.level])) == g.hash);
  }
}

TEST_CASE("pointerAndVectorAccessorsShowTheSameLevel") {
  // positions_data()/triangles_data() are the decoder's own arrays (what the WASM shim
  // hands to JS); positions()/triangles() copies of them, refreshed for each level.
  const std::vector<uint8_t> b = read_file(kGolden + "/torus-vnm-2-v5-chosen.nmsh");
  const auto levels = golden_hashes().at("torus-vnm-2-v5-chosen.nmsh");
  NmshStreamDecoder dec;
  size_t seen = 0;
  NmshResult r = dec.append(b.data(), b.size());
  for (; r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady; r = dec.append(nullptr, 0)) {
    if (r.status != NmshStatus::LevelReady) continue;
    CAPTURE(r.level);
    const Mesh flat{std::vector<Vec3>(dec.positions_data(), dec.positions_data() + dec.vertex_count()),
                    std::vector<Tri>(dec.triangles_data(), dec.triangles_data() + dec.triangle_count())};
    CHECK(hex64(golden_hash(flat)) == levels[size_t(r.level)].hash);
    CHECK(hex64(golden_hash(Mesh{dec.positions(), dec.triangles()})) == levels[size_t(r.level)].hash);
    ++seen;
  }
  REQUIRE(r.status == NmshStatus::Finished);
  CHECK(seen == levels.size());
  Mesh m;
  REQUIRE(dec.take_mesh(&m));
  CHECK(hex64(golden_hash(m)) == levels.back().hash);
  CHECK(dec.positions().empty());
  CHECK(dec.triangles().empty());
  CHECK(dec.vertex_count() == 0);
}

TEST_CASE("invalidGoldenFilesAreRejectedWithTheNamedError") {
  std::ifstream f(kGolden + "/invalid/expected.txt");
  REQUIRE(f.good());
  std::string line;
  int files = 0;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    std::string name, err;
    s >> name >> err;
    CAPTURE(name);
    const std::vector<uint8_t> b = read_file(kGolden + "/invalid/" + name);
    Mesh m;
    std::string detail;
    CHECK(decode_nmsh(b.data(), b.size(), -1, &m, nullptr, &detail) == error_named(err));
    CHECK(!detail.empty());
    // Byte by byte, the streaming decoder reports the same error (or, for
    // Truncated, runs out of data and finish() reports it).
    NmshStreamDecoder dec;
    NmshResult r;
    for (size_t i = 0; i < b.size() && r.status != NmshStatus::Error; ++i)  // on past Finished, too
      for (r = dec.append(&b[i], 1); r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady;)
        r = dec.append(nullptr, 0);
    if (r.status != NmshStatus::Error) r = dec.finish();
    CHECK(r.status == NmshStatus::Error);
    CHECK(r.error == error_named(err));
    ++files;
  }
  CHECK(files >= 10);
}

TEST_CASE("everyPrefixDecodesItsCompleteLevelsAndNeedsMoreDataForTheRest") {
  for (auto& [name, levels] : golden_hashes()) {
    const std::string file = name;  // a copy: clang 14 cannot capture a structured binding
    CAPTURE(file);
    const std::vector<uint8_t> b = read_file(kGolden + "/" + name);
    const std::vector<ChunkEnd> ends = chunk_ends(b);
    const int L = int(levels.size()) - 1;
    for (size_t n = 0; n <= b.size(); ++n) {
      CAPTURE(n);
      // Levels complete in this prefix: base and level chunks that end within it.
      int complete = -1;
      bool header = false;
      for (const ChunkEnd& c : ends)
        if (c.end <= n) {
          if (c.type == 'H') header = true;
          if (c.type == 'B' || c.type == 'L') ++complete;
        }
      std::unique_ptr<uint8_t[]> copy(new uint8_t[n ? n : 1]);
      std::copy(b.begin(), b.begin() + std::ptrdiff_t(n), copy.get());
      NmshStreamDecoder dec;
      int seen = -1;
      NmshResult r = dec.append(copy.get(), n);
      while (r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady) {
        if (r.status == NmshStatus::LevelReady) {
          CHECK(r.level == seen + 1);
          seen = r.level;
          CHECK(hex64(golden_hash(Mesh{dec.positions(), dec.triangles()})) == levels[seen].hash);
        }
        r = dec.append(nullptr, 0);
      }
      CHECK(seen == complete);
      CHECK(dec.has_header() == header);
      if (n < b.size()) {
        CHECK(r.status == NmshStatus::NeedMoreData);
        CHECK(dec.finish().error == NmshError::Truncated);
        Mesh m;
        CHECK(decode_exact(b, n, -1, &m) == NmshError::Truncated);
        if (complete >= 0) {
          CHECK(decode_exact(b, n, complete, &m) == NmshError::None);
          CHECK(hex64(golden_hash(m)) == levels[complete].hash);
        }
      } else {
        CHECK(r.status == NmshStatus::Finished);
        CHECK(seen == L);
      }
    }
  }
}

TEST_CASE("everySingleBitFlipIsReportedAsAnError") {
  for (const char* name : {"octahedron-inm-3.nmsh", "square-vvm-3.nmsh", "torus-vnm-2-v6-chosen.nmsh",
                           "two-components-base-v6.nmsh"}) {
    CAPTURE(name);
    const std::vector<uint8_t> good = read_file(kGolden + "/" + name);
    std::map<NmshError, int> seen;
    for (size_t i = 0; i < good.size(); ++i)
      for (int bit = 0; bit < 8; ++bit) {
        std::vector<uint8_t> b = good;
        b[i] ^= uint8_t(1 << bit);
        Mesh m;
        const NmshError e = decode_exact(b, b.size(), -1, &m);
        CAPTURE(i);
        CAPTURE(bit);
        CHECK(e != NmshError::None);  // CRC-32 (version 6: CRC-16 too) catches every single-bit error
        ++seen[e];
      }
    CHECK(seen[NmshError::ChecksumMismatch] > int(good.size()));
    CHECK(seen[NmshError::BadMagic] == 32);
    // Flips of the version byte that leave 1..kVersion are other (typed) errors.
    int unsupported = 0;
    for (int bit = 0; bit < 8; ++bit) {
      const int v = good[4] ^ (1 << bit);
      unsupported += v < wire::kOldestVersion || v > wire::kVersion;
    }
    CHECK(seen[NmshError::UnsupportedVersion] == unsupported);
  }
}

TEST_CASE("corruptionBehindValidChecksumsIsATypedErrorOrAValidMesh") {
  // Flip bytes in every chunk and repair the CRCs: the header parser, the range
  // decoder and the validation see the damage. Never a crash (ASan build), and a
  // success must still be a well-formed mesh of the header's counts.
  const std::vector<uint8_t> good = read_file(kGolden + "/icosahedron-vnm-3.nmsh");
  const std::vector<ChunkEnd> ends = chunk_ends(good);
  int errors = 0, decoded = 0;
  for (size_t i = 5; i < good.size(); ++i)
    for (uint8_t x : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xFF)}) {
      const std::vector<uint8_t> b = flip_with_crc(good, ends, i, x);
      Mesh m;
      NmshInfo info;
      const NmshError e = decode_nmsh(b.data(), b.size(), -1, &m, &info);
      if (e == NmshError::None) {
        ++decoded;
        CHECK(m.positions.size() == info.levels.back().vertices);
        for (const Tri& t : m.triangles) CHECK((t[0] < m.positions.size() && t[1] < m.positions.size() && t[2] < m.positions.size()));
      } else {
        ++errors;
      }
    }
  MESSAGE("CRC-repaired corruptions: " << errors << " rejected, " << decoded << " decoded to another valid mesh");
  CHECK(errors > decoded);
}

TEST_CASE("peekHeaderGivesLevelsAndCountsBeforeAnyMeshData") {
  const std::vector<uint8_t> b = read_file(kGolden + "/icosahedron-vnm-3.nmsh");
  const std::vector<ChunkEnd> ends = chunk_ends(b);
  NmshInfo info;
  CHECK(nmsh_peek_header(b.data(), ends[0].end - 1, &info).status == NmshStatus::NeedMoreData);
  REQUIRE(nmsh_peek_header(b.data(), ends[0].end, &info).status == NmshStatus::HeaderReady);
  CHECK(info.version == 1);
  REQUIRE(info.level_count == 3);
  REQUIRE(info.levels.size() == 4);
  for (int l = 0; l < 3; ++l) {
    CHECK(info.levels[l + 1].vertices == info.levels[l].vertices + info.levels[l].edges);
    CHECK(info.levels[l + 1].triangles == 4 * info.levels[l].triangles);
  }
  CHECK(info.levels[0].vertices == 12);
  CHECK(info.levels[0].triangles == 20);
  CHECK(info.levels[0].edges == 30);
  CHECK(info.levels[1].params.even == EvenUpdate::Scalar);
}

TEST_CASE("limitsAreEnforcedBeforeAllocating") {
  const std::vector<uint8_t> b = read_file(kGolden + "/icosahedron-vnm-3.nmsh");  // 642 vertices at level 3
  NmshLimits small;
  small.max_vertices = 641;
  Mesh m;
  std::string detail;
  CHECK(decode_nmsh(b.data(), b.size(), -1, &m, nullptr, &detail, small) == NmshError::LimitExceeded);
  CHECK(detail.find("level 3") != std::string::npos);
  small.max_vertices = 642;
  CHECK(decode_nmsh(b.data(), b.size(), -1, &m, nullptr, nullptr, small) == NmshError::None);
  small.max_levels = 2;
  CHECK(decode_nmsh(b.data(), b.size(), -1, &m, nullptr, nullptr, small) == NmshError::LimitExceeded);
}

TEST_CASE("askingForALevelTheStreamDoesNotHaveIsAnInvalidArgument") {
  const std::vector<uint8_t> b = read_file(kGolden + "/octahedron-inm-3.nmsh");
  Mesh m;
  CHECK(decode_nmsh(b.data(), b.size(), 4, &m) == NmshError::InvalidArgument);
  CHECK(decode_nmsh(b.data(), b.size(), 3, &m) == NmshError::None);
}

TEST_CASE("errorsAreStickyAndBytesAfterTheEndAreTrailing") {
  const std::vector<uint8_t> b = read_file(kGolden + "/octahedron-inm-3.nmsh");
  NmshStreamDecoder dec;
  NmshResult r = dec.append(b.data(), b.size());
  while (r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady) r = dec.append(nullptr, 0);
  REQUIRE(r.status == NmshStatus::Finished);
  CHECK(dec.level() == 3);
  const uint8_t extra = 0;
  r = dec.append(&extra, 1);
  CHECK(r.status == NmshStatus::Error);
  CHECK(r.error == NmshError::TrailingBytes);
  CHECK(dec.append(nullptr, 0).error == NmshError::TrailingBytes);
  CHECK(dec.finish().error == NmshError::TrailingBytes);
  CHECK(std::string(nmsh_error_message(NmshError::TrailingBytes)).find("trailing") != std::string::npos);
}

TEST_CASE("unknownChunksAreSkipped") {
  const std::vector<uint8_t> plain = read_file(kGolden + "/octahedron-inm-3.nmsh");
  const std::vector<uint8_t> extra = read_file(kGolden + "/octahedron-inm-3-unknown-chunks.nmsh");
  REQUIRE(extra.size() > plain.size());
  Mesh a, b;
  REQUIRE(decode_nmsh(plain.data(), plain.size(), -1, &a) == NmshError::None);
  REQUIRE(decode_nmsh(extra.data(), extra.size(), -1, &b) == NmshError::None);
  CHECK(golden_hash(a) == golden_hash(b));
}

TEST_CASE("version 6 ends with its last level's chunk: unknown chunks before it are skipped, after it trail") {
  // Spec sections 3 and 8: no End chunk; the header's Level_Count names the last chunk.
  for (const char* name : {"torus-vnm-2-v6-chosen.nmsh", "two-components-base-v6.nmsh"}) {
    CAPTURE(name);
    const std::vector<uint8_t> good = read_file(kGolden + "/" + name);
    REQUIRE(good[4] == 6);
    const std::vector<ChunkEnd> ends = chunk_ends(good);
    REQUIRE(ends.back().end == good.size());
    Mesh want;
    REQUIRE(decode_nmsh(good.data(), good.size(), -1, &want) == NmshError::None);
    // The streaming decoder is finished by the last chunk itself: finish() has nothing to wait for.
    NmshStreamDecoder dec;
    NmshResult r = dec.append(good.data(), good.size());
    while (r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady) r = dec.append(nullptr, 0);
    CHECK(r.status == NmshStatus::Finished);
    CHECK(dec.finish().status == NmshStatus::Finished);
    // An unknown chunk ('X', 3 payload bytes, CRC-16) in the last chunk's place and after it.
    const uint8_t payload[] = {1, 2, 3};
    std::vector<uint8_t> unknown;
    wire::append_chunk('X', payload, sizeof payload, &unknown, 6);
    REQUIRE(unknown.size() == 1 + 1 + 3 + 2);
    const size_t last = ends.back().span.offset;
    std::vector<uint8_t> before(good.begin(), good.begin() + std::ptrdiff_t(last));
    before.insert(before.end(), unknown.begin(), unknown.end());
    before.insert(before.end(), good.begin() + std::ptrdiff_t(last), good.end());
    Mesh m;
    REQUIRE(decode_exact(before, before.size(), -1, &m) == NmshError::None);
    CHECK(golden_hash(m) == golden_hash(want));
    std::vector<uint8_t> after = good;
    after.insert(after.end(), unknown.begin(), unknown.end());
    CHECK(decode_exact(after, after.size(), -1, &m) == NmshError::TrailingBytes);
    // Version 5's End chunk (9 bytes) after the last level trails too; without the last
    // chunk the stream is truncated, not complete.
    std::vector<uint8_t> with_end = good;
    wire::append_chunk(wire::kEndChunk, nullptr, 0, &with_end, 5);
    CHECK(decode_exact(with_end, with_end.size(), -1, &m) == NmshError::TrailingBytes);
    CHECK(decode_exact(good, last, -1, &m) == NmshError::Truncated);
  }
}

TEST_CASE("crc32MatchesTheStandardCheckValue") {
  CHECK(crc32("123456789", 9) == 0xCBF43926u);
  CHECK(crc32("", 0) == 0u);
  CHECK(crc32("56789", 5, crc32("1234", 4)) == 0xCBF43926u);
  // Version 6's short-chunk check: CRC-16/IBM-SDLC's catalogued check value.
  CHECK(crc16("123456789", 9) == 0x906Eu);
  CHECK(crc16("", 0) == 0u);
  CHECK(crc16("56789", 5, crc16("1234", 4)) == 0x906Eu);
}

TEST_CASE("refineTrianglesEqualsRefineTopologysTriangles") {
  std::string err;
  for (const std::vector<Tri>& base : {std::vector<Tri>{{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                                        {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}},
                                       std::vector<Tri>{{0, 1, 2}, {0, 2, 3}}}) {
    LevelTopology L;
    uint32_t V = 0;
    for (const Tri& t : base) V = std::max({V, t[0] + 1, t[1] + 1, t[2] + 1});
    REQUIRE(build_base_topology(base, V, &L, &err));
    for (int level = 0; level < 3; ++level) {
      LevelTopology F;
      refine_topology(L, &F);
      std::vector<Tri> tris;
      refine_triangles(L, &tris);
      CHECK(tris == F.triangles);
      L = std::move(F);
    }
  }
}

// set_threads(2) (format/decode_helper.h): the helper's share of a level must not change a
// bit. A grain of 4 elements puts every level of the golden streams on both threads, in
// many chunks (the default grain needs levels of 16,384 edges, which no golden file has).
namespace {
// The levels a decoder hands out for these bytes (hashes), and its last status.
std::vector<std::string> decoded_levels(NmshStreamDecoder& dec, const uint8_t* data, size_t n, NmshResult* last) {
  std::vector<std::string> hashes;
  NmshResult r = dec.append(data, n);
  for (; r.status == NmshStatus::HeaderReady || r.status == NmshStatus::LevelReady; r = dec.append(nullptr, 0))
    if (r.status == NmshStatus::LevelReady) hashes.push_back(hex64(golden_hash(Mesh{dec.positions(), dec.triangles()})));
  *last = r;
  return hashes;
}
}  // namespace

TEST_CASE("twoThreadsDecodeEveryPrefixOfEveryGoldenStreamToTheRecordedLevels") {
  for (auto& [name, levels] : golden_hashes()) {
    const std::string file = name;  // a copy: clang 14 cannot capture a structured binding
    CAPTURE(file);
    const std::vector<uint8_t> b = read_file(kGolden + "/" + name);
    for (size_t n = 0; n <= b.size(); ++n) {
      CAPTURE(n);
      std::unique_ptr<uint8_t[]> copy(new uint8_t[n ? n : 1]);
      std::copy(b.begin(), b.begin() + std::ptrdiff_t(n), copy.get());
      NmshStreamDecoder one, two;
      two.set_threads(2, 4);
      NmshResult r1, r2;
      const std::vector<std::string> h1 = decoded_levels(one, copy.get(), n, &r1);
      const std::vector<std::string> h2 = decoded_levels(two, copy.get(), n, &r2);
      CHECK(h2 == h1);
      CHECK(r2.status == r1.status);
      for (size_t k = 0; k < h2.size() && k < levels.size(); ++k) CHECK(h2[k] == levels[k].hash);
      if (n == b.size()) CHECK(h2.size() == levels.size());
    }
  }
}

TEST_CASE("twoThreadsGiveTheRecordedLevelsForEveryGrain") {
  for (auto& [name, levels] : golden_hashes()) {
    const std::string file = name;
    CAPTURE(file);
    const std::vector<uint8_t> b = read_file(kGolden + "/" + name);
    for (uint32_t grain : {1u, 2u, 3u, 5u, 16u, 64u}) {  // from thousands of chunks per loop to one
      CAPTURE(grain);
      NmshStreamDecoder dec;
      dec.set_threads(2, grain);
      NmshResult r;
      const std::vector<std::string> h = decoded_levels(dec, b.data(), b.size(), &r);
      CHECK(r.status == NmshStatus::Finished);
      REQUIRE(h.size() == levels.size());
      for (size_t k = 0; k < h.size(); ++k) CHECK(h[k] == levels[k].hash);
    }
  }
}

TEST_CASE("twoThreadsReportTheSameErrorsAndLevelsOnCorruptedStreams") {
  // As corruptionBehindValidChecksums: damage behind repaired CRCs fails in the middle of
  // a level (the helper's refinement job still running) or decodes to another mesh.
  const std::vector<uint8_t> good = read_file(kGolden + "/icosahedron-vnm-3.nmsh");
  const std::vector<ChunkEnd> ends = chunk_ends(good);
  int errors = 0;
  for (size_t i = 5; i < good.size(); ++i) {
    const std::vector<uint8_t> b = flip_with_crc(good, ends, i, 0x80);
    CAPTURE(i);
    NmshStreamDecoder one, two;
    two.set_threads(2, 4);
    NmshResult r1, r2;
    const std::vector<std::string> h1 = decoded_levels(one, b.data(), b.size(), &r1);
    const std::vector<std::string> h2 = decoded_levels(two, b.data(), b.size(), &r2);
    CHECK(h2 == h1);
    CHECK(r2.status == r1.status);
    CHECK(r2.error == r1.error);
    CHECK(two.error_detail() == one.error_detail());
    errors += r1.status == NmshStatus::Error;
  }
  CHECK(errors > 100);
}

TEST_CASE("float positions are relative to the base mesh's bounding-box centre, on every level") {
  // The WASM viewer's vertex buffers: a model 1e7 from the origin (web/test/far/, fandisk
  // moved by 1e7) keeps float precision relative to its size, as positions() - origin.
  for (const std::string& path : {kGolden + "/torus-vnm-2-v5-chosen.nmsh",
                                 std::string(NMSH_CORPUS_DIR) + "/../web/test/far/fandisk-1e7.nmsh"}) {
    CAPTURE(path);
    const std::vector<uint8_t> b = read_file(path);
    REQUIRE(!b.empty());
    NmshStreamDecoder d;
    d.set_float_positions(true);
    Vec3 origin;
    int levels = 0;
    for (size_t pos = 0; pos < b.size(); pos += 97) {
      for (NmshResult r = d.append(b.data() + pos, std::min<size_t>(97, b.size() - pos));
           r.status == NmshStatus::LevelReady || r.status == NmshStatus::HeaderReady; r = d.append(nullptr, 0)) {
        if (r.status != NmshStatus::LevelReady) continue;
        const Vec3* p = d.positions_data();
        if (r.level == 0) {
          Vec3 lo = p[0], hi = p[0];
          for (size_t i = 0; i < d.vertex_count(); ++i) lo = vmin(lo, p[i]), hi = vmax(hi, p[i]);
          origin = (lo + hi) * 0.5;
        }
        CHECK(d.float_origin().x == origin.x);
        CHECK(d.float_origin().y == origin.y);
        CHECK(d.float_origin().z == origin.z);
        const float* f = d.positions_f32();
        size_t bad = 0;
        for (size_t i = 0; i < d.vertex_count(); ++i)
          for (int k = 0; k < 3; ++k) bad += f[3 * i + k] != float(p[i][k] - origin[k]);
        CHECK(bad == 0);
        ++levels;
      }
    }
    CHECK(levels >= 3);
  }
}
