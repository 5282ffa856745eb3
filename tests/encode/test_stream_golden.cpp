// Golden files (corpus/golden/): re-encoding a golden stream's coefficients gives a
// stream that decodes to the same meshes; with NMSH_WRITE_GOLDEN=1 in the environment
// this test (re)writes the golden files, their hashes and the invalid files.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>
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
};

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

// Offsets of the chunks after the 5-byte preamble.
struct ChunkAt {
  size_t offset;
  uint8_t type;
  uint32_t length;
};
std::vector<ChunkAt> chunks(const std::vector<uint8_t>& b) {
  std::vector<ChunkAt> out;
  for (size_t pos = 5; pos + 9 <= b.size();) {
    const uint32_t len = wire::load_u32(&b[pos + 1]);
    out.push_back({pos, b[pos], len});
    pos += 9 + size_t(len);
  }
  return out;
}
void fix_crc(std::vector<uint8_t>& b, const ChunkAt& c) {
  const uint32_t crc = crc32(&b[c.offset], 5 + c.length);
  for (int i = 0; i < 4; ++i) b[c.offset + 5 + c.length + i] = uint8_t(crc >> (8 * i));
}
std::vector<uint8_t> make_chunk(uint8_t type, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out;
  wire::append_chunk(type, payload.data(), payload.size(), &out);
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

// Inserts an ancillary chunk of unknown type after every chunk but the end chunk:
// a conforming decoder skips them and decodes the same meshes.
std::vector<uint8_t> with_unknown_chunks(const std::vector<uint8_t>& good) {
  std::vector<uint8_t> b(good.begin(), good.begin() + 5);
  const auto cs = chunks(good);
  for (size_t i = 0; i < cs.size(); ++i) {
    b.insert(b.end(), good.begin() + std::ptrdiff_t(cs[i].offset),
             good.begin() + std::ptrdiff_t(cs[i].offset + 9 + cs[i].length));
    if (i + 1 < cs.size()) {
      const auto u = make_chunk(uint8_t('x' + (i % 3)), {uint8_t(i), 1, 2, 3});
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
  std::vector<uint8_t> first;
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
    REQUIRE(write_nmsh(make_pyramid(g.spec), meta, &bytes));
    if (first.empty()) first = bytes;
    record(std::string(g.name) + ".nmsh", bytes, g.spec.levels);
  }
  record("octahedron-inm-3-unknown-chunks.nmsh", with_unknown_chunks(first), golden_specs()[0].spec.levels);
  std::map<std::string, std::string> expect;
  std::ofstream manifest(kGolden + "/invalid/expected.txt");
  manifest << "# file error (NmshError) a conforming decoder must report\n";
  for (auto& [name, bytes] : invalid_variants(first, &expect)) {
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
      meta.base_predictor = bytes[base.offset + 5 + 16];
    }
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
