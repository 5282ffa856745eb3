// Golden files (corpus/golden/): re-encoding a golden stream's coefficients gives a
// stream that decodes to the same meshes; with NMSH_WRITE_GOLDEN=1 in the environment
// this test (re)writes the golden files, their hashes and the invalid files.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>

#include "codec/encode/stream_writer.h"
#include "format/base_coding.h"
#include "format/checksum.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"
#include "tests/encode/test_stream_pyramids.h"
#include "tests/format/test_golden_hash.h"

using namespace nmsh;
using namespace nmsh::testing;

namespace {

const std::string kGolden = std::string(NMSH_CORPUS_DIR) + "/golden";

struct GoldenSpec {
  const char* name;
  PyramidSpec spec;
  uint8_t version;  // 1: written as version 1 (no version-2 feature used, only the version byte differs)
  int base_predictor = -1;  // version 3: StreamMetadata::base_predictor
  bool source_is_base = false;  // source counts = the base's (version 6 then omits them)
};

PyramidSpec with_tangent(PyramidSpec s, double factor) {
  s.tangent_factor = factor;
  return s;
}

PyramidSpec with_curves(PyramidSpec s, double non_normal) {
  s.curve = true;
  s.non_normal = non_normal;
  return s;
}

std::vector<GoldenSpec> golden_specs() {
  auto make = [](BaseShape shape, int levels, EvenUpdate even, OddCoding odd, bool random, uint32_t seed,
                 OddPredictor predictor = OddPredictor::Midpoint, int version = 0) {
    PyramidSpec s;
    s.predictor = predictor;
    s.version = version ? version : predictor == OddPredictor::Midpoint ? 1 : 2;
    s.shape = shape;
    s.levels = levels;
    s.even = even;
    s.odd = odd;
    s.random = random;
    s.seed = seed;
    return s;
  };
  return {
      {"octahedron-inm-3", make(BaseShape::Octahedron, 3, EvenUpdate::None, OddCoding::Flagged, false, 11), 1},
      {"icosahedron-vnm-3", make(BaseShape::Icosahedron, 3, EvenUpdate::Scalar, OddCoding::Flagged, false, 12), 1},
      {"square-vvm-3", make(BaseShape::OpenSquare, 3, EvenUpdate::Vector, OddCoding::AllVector, true, 13), 1},
      {"two-components-vnm-2", make(BaseShape::TwoOctahedra, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 14), 1},
      {"icosahedron-vnm-3-butterfly-v2",
       make(BaseShape::Icosahedron, 3, EvenUpdate::Scalar, OddCoding::Flagged, false, 15, OddPredictor::Butterfly), 2},
      {"square-inm-3-butterfly-v2",
       make(BaseShape::OpenSquare, 3, EvenUpdate::None, OddCoding::Flagged, true, 16, OddPredictor::Butterfly), 2},
      // Version 2 coverage (issue 12): midpoint levels with vector odd and even coding over
      // two components (two traversal seeds); a torus base (explicit apex indices) with
      // flagged odd vectors and butterfly levels; two octahedra sharing a vertex (an
      // explicit seed index).
      {"two-components-vvm-2-midpoint-v2",
       make(BaseShape::TwoOctahedra, 2, EvenUpdate::Vector, OddCoding::AllVector, true, 17, OddPredictor::Midpoint, 2),
       2},
      {"torus-vnm-2-butterfly-v2",
       make(BaseShape::Torus, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 18, OddPredictor::Butterfly), 2},
      {"pinched-octahedra-inm-2-v2",
       make(BaseShape::PinchedOctahedra, 2, EvenUpdate::None, OddCoding::Flagged, true, 19, OddPredictor::Butterfly),
       2},
      // Version 3: the last-in first-out traversal (the torus walks the front to its
      // apexes), and each base position predictor: per-vertex choice, mean, birth gate.
      {"torus-vnm-2-v3-chosen",
       make(BaseShape::Torus, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 20, OddPredictor::Butterfly, 3), 3,
       coding::predictor_byte({4, coding::BasePredictor::kChosen})},
      {"icosahedron-vnm-3-v3-mean",
       make(BaseShape::Icosahedron, 3, EvenUpdate::Scalar, OddCoding::Flagged, false, 21, OddPredictor::Butterfly, 3),
       3, coding::predictor_byte({3, coding::BasePredictor::kMean})},
      {"pinched-octahedra-inm-2-v3",
       make(BaseShape::PinchedOctahedra, 2, EvenUpdate::None, OddCoding::Flagged, true, 22, OddPredictor::Butterfly, 3),
       3, coding::predictor_byte({2, coding::BasePredictor::kBirthGate})},
      // Version 4: the connectivity's fan and boundary contexts (a closed torus, an open
      // square's boundary, two components sharing a vertex), each predictor mode again.
      {"torus-vnm-2-v4-chosen",
       make(BaseShape::Torus, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 23, OddPredictor::Butterfly, 4), 4,
       coding::predictor_byte({4, coding::BasePredictor::kChosen})},
      {"square-inm-3-v4-mean",
       make(BaseShape::OpenSquare, 3, EvenUpdate::None, OddCoding::Flagged, true, 24, OddPredictor::Butterfly, 4), 4,
       coding::predictor_byte({3, coding::BasePredictor::kMean})},
      {"pinched-octahedra-vnm-2-v4",
       make(BaseShape::PinchedOctahedra, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 25, OddPredictor::Butterfly, 4),
       4, coding::predictor_byte({2, coding::BasePredictor::kBirthGate})},
      // Version 5: base positions most parallelograms first, each predictor mode again (the
      // pinched octahedra's second component starts at a vertex already coded).
      {"torus-vnm-2-v5-chosen",
       make(BaseShape::Torus, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 26, OddPredictor::Butterfly, 5), 5,
       coding::predictor_byte({4, coding::BasePredictor::kChosen, coding::BasePredictor::kDegree})},
      {"square-inm-3-v5-mean",
       make(BaseShape::OpenSquare, 3, EvenUpdate::None, OddCoding::Flagged, true, 27, OddPredictor::Butterfly, 5), 5,
       coding::predictor_byte({3, coding::BasePredictor::kMean, coding::BasePredictor::kDegree})},
      {"pinched-octahedra-vnm-2-v5",
       make(BaseShape::PinchedOctahedra, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 28, OddPredictor::Butterfly, 5),
       5, coding::predictor_byte({2, coding::BasePredictor::kBirthGate, coding::BasePredictor::kDegree})},
      // Version 6: the compact framing (varint lengths, CRC-16, no End chunk), the
      // header's boundary-edge count (a closed torus: 0; an open square; two components),
      // one Step for both components (tangent factor 1) or its own Tangent_Step, level
      // chunks over 127 bytes (two-byte lengths), and a base-only stream whose source
      // counts are the base's (omitted).
      {"torus-vnm-2-v6-chosen",
       with_tangent(make(BaseShape::Torus, 2, EvenUpdate::Scalar, OddCoding::Flagged, true, 29, OddPredictor::Butterfly, 6), 1),
       6, coding::predictor_byte({4, coding::BasePredictor::kChosen, coding::BasePredictor::kDegree})},
      {"square-inm-3-v6-mean",
       make(BaseShape::OpenSquare, 3, EvenUpdate::None, OddCoding::Flagged, true, 30, OddPredictor::Butterfly, 6), 6,
       coding::predictor_byte({3, coding::BasePredictor::kMean, coding::BasePredictor::kDegree})},
      {"icosahedron-vvm-3-midpoint-v6",
       with_tangent(make(BaseShape::Icosahedron, 3, EvenUpdate::Vector, OddCoding::AllVector, true, 31, OddPredictor::Midpoint, 6), 1),
       6},
      {"two-components-base-v6",
       make(BaseShape::TwoOctahedra, 0, EvenUpdate::None, OddCoding::Flagged, false, 32, OddPredictor::Butterfly, 6), 6,
       -1, true},
      // A level chunk above 4,080 payload bytes, so checked by CRC-32 (spec section 4), and
      // Tangent_Step its own (the factor 4 default); only 4 levels, all-vector, so that the
      // every-prefix tests stay quick.
      {"torus-vvm-4-v6-crc32",
       make(BaseShape::Torus, 4, EvenUpdate::Vector, OddCoding::AllVector, true, 33, OddPredictor::Butterfly, 6), 6},
      // Version 7: checks seeded with the version byte, and the curve predictor: chains
      // along an open square's rim (every boundary vertex non-normal) through both ends,
      // one end (where a random interior non-normal edge makes a vertex of three) or none;
      // on a closed torus chains of random non-normal edges (30 %), surface fits and
      // random coefficients, butterfly and midpoint levels.
      {"square-inm-3-v7-curve",
       with_curves(make(BaseShape::OpenSquare, 3, EvenUpdate::None, OddCoding::Flagged, false, 34, OddPredictor::Butterfly, 7), 0.05),
       7, coding::predictor_byte({3, coding::BasePredictor::kMean, coding::BasePredictor::kDegree})},
      {"torus-vnm-3-v7-curve",
       with_curves(make(BaseShape::Torus, 3, EvenUpdate::Scalar, OddCoding::Flagged, true, 35, OddPredictor::Midpoint, 7), 0.3),
       7, coding::predictor_byte({4, coding::BasePredictor::kChosen, coding::BasePredictor::kDegree})},
  };
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void write_file(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
  REQUIRE(f.good());
}

// Offsets of the chunks after the 5-byte preamble, in any version's framing.
struct ChunkAt {
  size_t offset;
  uint8_t type;
  uint32_t length;
  wire::ChunkSpan span;
  size_t payload() const { return span.payload(); }
  size_t end() const { return span.end(); }
};
std::vector<ChunkAt> chunks(const std::vector<uint8_t>& b) {
  std::vector<ChunkAt> out;
  for (const wire::ChunkSpan& s : wire::list_chunks(b.data(), b.size()))
    out.push_back({s.offset, s.frame.type, s.frame.length, s});
  return out;
}
void fix_crc(std::vector<uint8_t>& b, const ChunkAt& c) { wire::rewrite_chunk_check(&b[c.offset], c.span.frame, b[4]); }
std::vector<uint8_t> make_chunk(uint8_t type, const std::vector<uint8_t>& payload, int version = 1) {
  std::vector<uint8_t> out;
  wire::append_chunk(type, payload.data(), payload.size(), &out, version);
  return out;
}

// Invalid variants of a valid stream and the error each must produce.
std::vector<std::pair<std::string, std::vector<uint8_t>>> invalid_variants(const std::vector<uint8_t>& good,
                                                                            std::map<std::string, std::string>* expect) {
  std::vector<std::pair<std::string, std::vector<uint8_t>>> v;
  const std::vector<ChunkAt> cs = chunks(good);
  const ChunkAt H = cs[0], B = cs[1], L1 = cs[2];
  auto add = [&](const std::string& name, std::vector<uint8_t> b, const std::string& err) {
    v.push_back({name, std::move(b)});
    (*expect)[name] = err;
  };
  {
    auto b = good;
    b[0] = 'X';
    add("bad-magic.nmsh", b, "BadMagic");
  }
  {
    auto b = good;
    b[4] = wire::kVersion + 1;
    add("version-" + std::to_string(wire::kVersion + 1) + ".nmsh", b, "UnsupportedVersion");
  }
  {
    auto b = good;  // version 1: the butterfly bit of Modes is reserved
    b[H.offset + 5 + H.length - 1] |= 0x08;
    fix_crc(b, H);
    add("header-v1-butterfly-bit.nmsh", b, "MalformedField");
  }
  {
    auto b = good;
    b[L1.offset + 5 + L1.length / 2] ^= 0x10;
    add("level-payload-bit-flip.nmsh", b, "ChecksumMismatch");
  }
  {
    auto b = good;
    b[H.offset + 5] = 0x01;  // Flags
    fix_crc(b, H);
    add("header-reserved-flag.nmsh", b, "MalformedField");
  }
  {
    auto b = good;
    b[H.offset + 5 + H.length - 1] |= 0x80;  // last level's Modes
    fix_crc(b, H);
    add("header-reserved-mode-bit.nmsh", b, "MalformedField");
  }
  {
    auto b = good;
    b[H.offset + 5 + H.length - 1] = 3;  // even mode 3
    fix_crc(b, H);
    add("header-even-mode-3.nmsh", b, "MalformedField");
  }
  {
    auto b = good;
    b[H.offset + 6] = 31;  // Level_Count beyond the format's 30
    fix_crc(b, H);
    add("header-31-levels.nmsh", b, "LimitExceeded");
  }
  {
    auto b = good;
    b.push_back(0);
    add("trailing-byte.nmsh", b, "TrailingBytes");
  }
  {
    auto b = good;
    b.resize(cs.back().offset);  // no end chunk
    add("missing-end-chunk.nmsh", b, "Truncated");
  }
  {
    auto b = good;
    b.resize(L1.offset + 20);
    add("truncated-in-level-1.nmsh", b, "Truncated");
  }
  {
    auto b = good;
    for (int i = 0; i < 4; ++i) b[L1.offset + 1 + i] = 0xFF;  // Chunk_Length 2^32-1
    add("chunk-length-beyond-limit.nmsh", b, "LimitExceeded");
  }
  {
    // Level chunk where the base chunk belongs.
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(B.offset));
    b.insert(b.end(), good.begin() + std::ptrdiff_t(L1.offset), good.begin() + std::ptrdiff_t(L1.offset + 9 + L1.length));
    b.insert(b.end(), good.begin() + std::ptrdiff_t(B.offset), good.end());
    add("level-before-base.nmsh", b, "MalformedField");
  }
  {
    auto b = good;
    const ChunkAt End = cs.back();
    b.erase(b.begin() + std::ptrdiff_t(End.offset), b.end());
    const auto e = make_chunk('E', {0});
    b.insert(b.end(), e.begin(), e.end());
    add("end-chunk-with-payload.nmsh", b, "MalformedField");
  }
  {
    // Level 1 payload replaced by bytes that are no valid range-coded level.
    std::vector<uint8_t> payload(L1.length, 0);
    for (size_t i = 1; i < payload.size(); ++i) payload[i] = uint8_t(0xFF - i);
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(L1.offset));
    const auto c = make_chunk('L', payload);
    b.insert(b.end(), c.begin(), c.end());
    b.insert(b.end(), good.begin() + std::ptrdiff_t(L1.offset + 9 + L1.length), good.end());
    add("level-1-garbage-payload.nmsh", b, "MalformedField");
  }
  {
    // Header with one base edge too many (still consistent with V and F: E <= 3F <= 2E),
    // caught when the base connectivity is decoded.
    NmshInfo info;
    std::string detail;
    REQUIRE(wire::parse_header_payload(&good[H.offset + 5], H.length, NmshLimits{}, &info, &detail) ==
            NmshError::None);
    info.levels[0].edges += 1;
    std::vector<uint8_t> payload;
    wire::write_header_payload(info, &payload);
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(H.offset));
    const auto c = make_chunk('H', payload);
    b.insert(b.end(), c.begin(), c.end());
    b.insert(b.end(), good.begin() + std::ptrdiff_t(B.offset), good.end());
    add("header-wrong-edge-count.nmsh", b, "MalformedField");
    // And with a vertex count whose finest level exceeds 2^28 vertices.
    info.levels[0].vertices = 1u << 27;
    info.levels[0].triangles = 1u << 27;
    info.levels[0].edges = 3u << 26;
    payload.clear();
    wire::write_header_payload(info, &payload);
    b.assign(good.begin(), good.begin() + std::ptrdiff_t(H.offset));
    const auto c2 = make_chunk('H', payload);
    b.insert(b.end(), c2.begin(), c2.end());
    b.insert(b.end(), good.begin() + std::ptrdiff_t(B.offset), good.end());
    add("header-counts-beyond-limit.nmsh", b, "LimitExceeded");
  }
  return v;
}

// Invalid variants of a valid version 6 stream (compact framing, spec sections 4 and 5),
// named "v6-...", and the error each must produce.
std::vector<std::pair<std::string, std::vector<uint8_t>>> invalid_variants_v6(
    const std::vector<uint8_t>& good, std::map<std::string, std::string>* expect) {
  std::vector<std::pair<std::string, std::vector<uint8_t>>> v;
  REQUIRE(good[4] == 6);
  const std::vector<ChunkAt> cs = chunks(good);
  REQUIRE(cs.size() >= 4);
  const ChunkAt H = cs[0], L1 = cs[2], Last = cs.back();
  auto add = [&](const std::string& name, std::vector<uint8_t> b, const std::string& err) {
    v.push_back({"v6-" + name, std::move(b)});
    (*expect)["v6-" + name] = err;
  };
  auto replace_chunk = [&](const ChunkAt& c, const std::vector<uint8_t>& with) {
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(c.offset));
    b.insert(b.end(), with.begin(), with.end());
    b.insert(b.end(), good.begin() + std::ptrdiff_t(c.end()), good.end());
    return b;
  };
  auto header_with = [&](const std::function<void(std::vector<uint8_t>&)>& edit) {
    std::vector<uint8_t> payload(good.begin() + std::ptrdiff_t(H.payload()),
                                 good.begin() + std::ptrdiff_t(H.payload() + H.length));
    edit(payload);
    return replace_chunk(H, make_chunk('H', payload, 6));
  };
  {
    auto b = good;
    b[L1.payload() + L1.length / 2] ^= 0x01;  // one bit: CRC-16 sees every one
    add("level-payload-bit-flip.nmsh", b, "ChecksumMismatch");
  }
  {
    auto b = good;
    b[Last.end() - 1] ^= 0x80;  // in the last chunk's stored check
    add("check-byte-flip.nmsh", b, "ChecksumMismatch");
  }
  {
    auto b = good;
    b.resize(Last.end() - 1);  // the last level's chunk one byte short
    add("truncated-in-last-level.nmsh", b, "Truncated");
  }
  {
    auto b = good;
    b.push_back(0);  // no End chunk in version 6: the stream ends with its last level
    add("trailing-byte.nmsh", b, "TrailingBytes");
  }
  {
    auto b = good;
    const auto e = make_chunk('E', {}, 6);  // the End chunk of version 5 is not part of version 6
    b.insert(b.end(), e.begin(), e.end());
    add("end-chunk-after-last-level.nmsh", b, "TrailingBytes");
  }
  {
    // An End chunk where a level chunk belongs.
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(L1.offset));
    const auto e = make_chunk('E', {}, 6);
    b.insert(b.end(), e.begin(), e.end());
    add("end-chunk-before-levels.nmsh", b, "MalformedField");
  }
  {
    // Chunk_Length as a varint that runs past 5 bytes, then one above 2^30.
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(L1.offset));
    for (uint8_t x : {uint8_t('L'), uint8_t(0xFF), uint8_t(0xFF), uint8_t(0xFF), uint8_t(0xFF), uint8_t(0xFF)})
      b.push_back(x);
    add("chunk-length-varint-too-long.nmsh", b, "LimitExceeded");
    b.resize(L1.offset);
    for (uint8_t x : {uint8_t('L'), uint8_t(0x81), uint8_t(0x80), uint8_t(0x80), uint8_t(0x80), uint8_t(0x04)})
      b.push_back(x);  // 2^30 + 1
    add("chunk-length-beyond-limit.nmsh", b, "LimitExceeded");
  }
  add("header-reserved-level-bit.nmsh", header_with([](std::vector<uint8_t>& p) { p[0] |= 0x40; }), "MalformedField");
  add("header-31-levels.nmsh", header_with([](std::vector<uint8_t>& p) { p[0] = uint8_t((p[0] & 0xE0) | 31); }),
      "LimitExceeded");
  add("header-reserved-mode-bit.nmsh", header_with([](std::vector<uint8_t>& p) {
        // Modes of level 1: after the level byte and the counts (one-byte varints here).
        const size_t at = (p[0] & 0x20) ? 6 : 4;
        p[at] |= 0x20;
      }),
      "MalformedField");
  add("header-odd-edge-sum.nmsh", header_with([](std::vector<uint8_t>& p) { p[3] ^= 1; }), "MalformedField");
  {
    // Level 1 payload replaced by bytes that are no valid range-coded level.
    std::vector<uint8_t> payload(L1.length, 0);
    for (size_t i = 0; i < payload.size(); ++i) payload[i] = uint8_t(0xFE - i);
    add("level-1-garbage-payload.nmsh", replace_chunk(L1, make_chunk('L', payload, 6)), "MalformedField");
  }
  {
    // Level 1's range-coded data with a byte more than it needs (its end rule).
    std::vector<uint8_t> payload(good.begin() + std::ptrdiff_t(L1.payload()),
                                 good.begin() + std::ptrdiff_t(L1.payload() + L1.length));
    payload.push_back(0x55);
    add("level-1-extra-byte.nmsh", replace_chunk(L1, make_chunk('L', payload, 6)), "MalformedField");
  }
  return v;
}

// Invalid variants of a valid version 7 stream (the torus with curve levels).
std::vector<std::pair<std::string, std::vector<uint8_t>>> invalid_variants_v7(
    const std::vector<uint8_t>& good, std::map<std::string, std::string>* expect) {
  std::vector<std::pair<std::string, std::vector<uint8_t>>> v;
  const std::vector<ChunkAt> cs = chunks(good);
  REQUIRE(cs.size() >= 3);
  const ChunkAt H = cs[0];
  auto add = [&](const std::string& name, std::vector<uint8_t> b, const std::string& err) {
    v.push_back({"v7-" + name, std::move(b)});
    (*expect)["v7-" + name] = err;
  };
  auto header_with = [&](const std::function<void(std::vector<uint8_t>&)>& edit) {
    std::vector<uint8_t> payload(good.begin() + std::ptrdiff_t(H.payload()),
                                 good.begin() + std::ptrdiff_t(H.payload() + H.length));
    edit(payload);
    std::vector<uint8_t> b(good.begin(), good.begin() + std::ptrdiff_t(H.offset));
    const auto c = make_chunk('H', payload, 7);
    b.insert(b.end(), c.begin(), c.end());
    b.insert(b.end(), good.begin() + std::ptrdiff_t(H.end()), good.end());
    return b;
  };
  // Modes of level 1: after the level byte and the counts (one-byte varints here).
  auto level1_modes = [](const std::vector<uint8_t>& p) { return size_t((p[0] & 0x20) ? 6 : 4); };
  {
    auto b = good;  // versions 6 and 7 share the framing: the seeded checks tell them apart
    b[4] = 6;
    add("version-byte-6.nmsh", b, "ChecksumMismatch");
  }
  add("header-reserved-mode-bit.nmsh", header_with([&](std::vector<uint8_t>& p) { p[level1_modes(p)] |= 0x40; }),
      "MalformedField");
  add("header-curve-all-vector.nmsh", header_with([&](std::vector<uint8_t>& p) { p[level1_modes(p)] |= 0x24; }),
      "MalformedField");
  return v;
}

// Inserts an ancillary chunk of unknown type after every chunk but the last (the end
// chunk, or in version 6 the last level's): a conforming decoder skips them and decodes
// the same meshes.
std::vector<uint8_t> with_unknown_chunks(const std::vector<uint8_t>& good) {
  std::vector<uint8_t> b(good.begin(), good.begin() + 5);
  const auto cs = chunks(good);
  for (size_t i = 0; i < cs.size(); ++i) {
    b.insert(b.end(), good.begin() + std::ptrdiff_t(cs[i].offset), good.begin() + std::ptrdiff_t(cs[i].end()));
    if (i + 1 < cs.size()) {
      const auto u = make_chunk(uint8_t('x' + (i % 3)), {uint8_t(i), 1, 2, 3}, good[4]);
      b.insert(b.end(), u.begin(), u.end());
    }
  }
  return b;
}

}  // namespace

TEST_CASE("writeGoldenFilesWhenAsked") {
  if (!std::getenv("NMSH_WRITE_GOLDEN")) return;
  std::ofstream hashes(kGolden + "/hashes.txt");
  hashes << "# file level vertices triangles fnv1a64(positions as f64 LE, triangles as u32 LE)\n";
  std::vector<uint8_t> first, first_v6, first_v7;
  auto record = [&](const std::string& name, const std::vector<uint8_t>& bytes, int levels) {
    write_file(kGolden + "/" + name, bytes);
    for (int k = 0; k <= levels; ++k) {
      Mesh m;
      REQUIRE(decode_nmsh(bytes.data(), bytes.size(), k, &m) == NmshError::None);
      hashes << name << " " << k << " " << m.positions.size() << " " << m.triangles.size() << " "
             << hex64(golden_hash(m)) << "\n";
    }
  };
  for (const GoldenSpec& g : golden_specs()) {
    std::vector<uint8_t> bytes;
    StreamMetadata meta;
    meta.format_version = g.version;
    meta.base_predictor = g.base_predictor;
    const QuantizedPyramid pyramid = make_pyramid(g.spec);
    if (g.source_is_base) {
      meta.source_vertices = uint32_t(pyramid.base.grid.size());
      meta.source_triangles = uint32_t(pyramid.base.triangles.size());
    }
    REQUIRE(write_nmsh(pyramid, meta, &bytes));
    if (first.empty()) first = bytes;
    if (first_v6.empty() && g.version == 6) first_v6 = bytes;
    if (g.version == 7) first_v7 = bytes;  // the last: the torus
    record(std::string(g.name) + ".nmsh", bytes, g.spec.levels);
  }
  record("octahedron-inm-3-unknown-chunks.nmsh", with_unknown_chunks(first), golden_specs()[0].spec.levels);
  record("torus-vnm-2-v6-unknown-chunks.nmsh", with_unknown_chunks(first_v6), 2);
  std::map<std::string, std::string> expect;
  std::ofstream manifest(kGolden + "/invalid/expected.txt");
  manifest << "# file error (NmshError) a conforming decoder must report\n";
  for (auto& [name, bytes] : invalid_variants(first, &expect)) {
    write_file(kGolden + "/invalid/" + name, bytes);
    manifest << name << " " << expect[name] << "\n";
  }
  for (auto& [name, bytes] : invalid_variants_v6(first_v6, &expect)) {
    write_file(kGolden + "/invalid/" + name, bytes);
    manifest << name << " " << expect[name] << "\n";
  }
  for (auto& [name, bytes] : invalid_variants_v7(first_v7, &expect)) {
    write_file(kGolden + "/invalid/" + name, bytes);
    manifest << name << " " << expect[name] << "\n";
  }
}

TEST_CASE("reencodingGoldenCoefficientsDecodesToTheSameMeshes") {
  std::ifstream list(kGolden + "/hashes.txt");
  REQUIRE_MESSAGE(list.good(), "corpus/golden/hashes.txt missing");
  std::map<std::string, int> files;
  std::string line;
  while (std::getline(list, line)) {
    if (line.empty() || line[0] == '#') continue;
    files[line.substr(0, line.find(' '))]++;
  }
  REQUIRE(!files.empty());
  for (auto& [name, levels] : files) {
    const std::string file = name;  // a copy: clang 14 cannot capture a structured binding
    CAPTURE(file);
    const std::vector<uint8_t> bytes = read_file(kGolden + "/" + name);
    QuantizedPyramid p;
    REQUIRE(decode_nmsh_pyramid(bytes.data(), bytes.size(), &p) == NmshError::None);
    std::vector<uint8_t> again;
    StreamMetadata meta;
    meta.format_version = bytes[4];  // version 1 files stay version 1
    if (bytes[4] >= 3) {  // the base predictor the file was written with
      const ChunkAt base = chunks(bytes)[1];
      meta.base_predictor = bytes[base.payload() + 16];
    }
    NmshInfo info;
    REQUIRE(nmsh_peek_header(bytes.data(), bytes.size(), &info).status == NmshStatus::HeaderReady);
    meta.source_vertices = info.source_vertices;  // version 6 omits them where they are the base's
    meta.source_triangles = info.source_triangles;
    REQUIRE(write_nmsh(p, meta, &again));
    if (name.find("unknown-chunks") == std::string::npos) CHECK(again == bytes);  // the writer is deterministic
    for (int k = 0; k < levels; ++k) {
      Mesh a, b;
      REQUIRE(decode_nmsh(bytes.data(), bytes.size(), k, &a) == NmshError::None);
      REQUIRE(decode_nmsh(again.data(), again.size(), k, &b) == NmshError::None);
      CHECK(golden_hash(a) == golden_hash(b));
    }
  }
}
