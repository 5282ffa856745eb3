// Entropy coding against its yardsticks, per symbol stream: the context-adaptive
// range coder's bits vs the zeroth-order entropy of the same symbols and vs zstd -19
// on them (zigzag LEB128 bytes). Prints the table (doctest MESSAGE, run with -s)
// and checks the coder is near-optimal where the answer is known.
#include <doctest/doctest.h>
#include <zstd.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "codec/encode/encoder.h"
#include "codec/encode/range_encoder.h"
#include "codec/encode/stream_writer.h"
#include "format/range_decoder.h"
#include "tests/encode/test_stream_pyramids.h"

using namespace nmsh;
using namespace nmsh::testing;

namespace {

double entropy_bits(const std::vector<int64_t>& v) {
  std::map<int64_t, uint64_t> hist;
  for (int64_t x : v) ++hist[x];
  double h = 0;
  for (auto& [x, c] : hist) h -= double(c) * std::log2(double(c) / double(v.size()));
  return h;
}

size_t zstd_bytes(const std::vector<int64_t>& v) {
  if (v.empty()) return 0;
  std::vector<uint8_t> raw;
  for (int64_t x : v) {
    uint64_t z = (uint64_t(x) << 1) ^ uint64_t(x >> 63);
    while (z >= 0x80) {
      raw.push_back(uint8_t(z | 0x80));
      z >>= 7;
    }
    raw.push_back(uint8_t(z));
  }
  std::vector<uint8_t> out(ZSTD_compressBound(raw.size()));
  const size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 19);
  REQUIRE(!ZSTD_isError(n));
  return n;
}

struct Row {
  uint64_t symbols = 0;
  double coded_bits = 0, h0_bits = 0;
  std::vector<int64_t> all;
};

// Per stream: coded bits and H0 summed over chunks (levels), zstd on the stream's
// symbols of all levels concatenated (one frame, zstd's best case).
std::string table(const std::string& title, const StreamStats& st, std::map<int, Row>* rows_out = nullptr) {
  std::map<int, Row> rows;
  for (const ChunkStats& c : st.levels)
    for (int s = 0; s < coding::kStreamCount; ++s) {
      if (c.symbols[s] == 0) continue;
      Row& r = rows[s];
      r.symbols += c.symbols[s];
      r.coded_bits += c.coded_bits[s];
      r.h0_bits += entropy_bits(c.values[s]);
      r.all.insert(r.all.end(), c.values[s].begin(), c.values[s].end());
    }
  std::string t = title + " (" + std::to_string(st.total_bytes) + " bytes total)\n" +
                  "| stream | symbols | coded B | H0 B | zstd-19 B | coded/H0 |\n|---|---|---|---|---|---|\n";
  for (auto& [s, r] : rows) {
    char line[200];
    std::snprintf(line, sizeof line, "| %s | %llu | %.0f | %.0f | %zu | %.3f |\n",
                  coding::stream_name(coding::Stream(s)), (unsigned long long)r.symbols, r.coded_bits / 8,
                  r.h0_bits / 8, zstd_bytes(r.all), r.h0_bits > 0 ? r.coded_bits / r.h0_bits : 0.0);
    t += line;
  }
  if (rows_out) *rows_out = std::move(rows);
  return t;
}

StreamStats stats_of(const QuantizedPyramid& p) {
  std::vector<uint8_t> bytes;
  StreamStats st;
  StreamStatsOptions opt;
  opt.collect_symbols = true;
  REQUIRE(write_nmsh(p, StreamMetadata{}, &bytes, &st, nullptr, opt));
  return st;
}

}  // namespace

TEST_CASE("rangeCoderCostIsNearTheEntropyOfIidBits") {
  // A stationary i.i.d. source: the two-rate model pays for its fast (1/8) estimate
  // with a few percent over the entropy (measured 1.6% at p = 0.5, 6.4% at p = 0.01);
  // more would mean a broken coder or model.
  std::mt19937 rng(7);
  for (double p1 : {0.5, 0.1, 0.01}) {
    std::bernoulli_distribution bit(p1);
    std::vector<uint8_t> out;
    RangeEncoder enc(&out);
    BitModel m;
    const int n = 200000;
    std::vector<int> bits(n);
    for (int& b : bits) b = bit(rng);
    for (int b : bits) enc.bit(m, b);
    enc.flush();
    const double h = -(p1 * std::log2(p1) + (1 - p1) * std::log2(1 - p1)) * n / 8;
    CAPTURE(p1);
    CHECK(double(out.size()) < h * 1.08 + 16);
    CHECK(double(out.size()) > h);  // nothing beats the entropy of an i.i.d. source
    RangeDecoder dec;
    REQUIRE(dec.init(out.data(), out.size()));
    BitModel dm;
    int wrong = 0;
    for (int b : bits) wrong += dec.bit(dm) != b;
    CHECK(wrong == 0);
    CHECK(dec.finished_exactly());
  }
}

TEST_CASE("coefficientStreamsAgainstEntropyAndZstd") {
  {
    PyramidSpec s;
    s.shape = BaseShape::Icosahedron;
    s.levels = 5;
    s.even = EvenUpdate::Scalar;
    s.step = 1.0 / 4096;
    MESSAGE(table("bumpy sphere, icosahedron base, 5 levels, VNM-like, step 1/4096", stats_of(make_pyramid(s))));
  }
  {
    PyramidSpec s;
    s.shape = BaseShape::Octahedron;
    s.levels = 5;
    s.random = true;
    s.odd = OddCoding::AllVector;
    s.even = EvenUpdate::Vector;
    std::map<int, Row> rows;
    MESSAGE(table("i.i.d. Laplacian coefficients, octahedron base, 5 levels, VVM-like", stats_of(make_pyramid(s)),
                  &rows));
    // Nothing to exploit in i.i.d. symbols: the coder must still be near H0 on the big streams.
    const Row& v = rows[int(coding::Stream::OddVector)];
    CHECK(v.coded_bits < 1.05 * v.h0_bits);
  }
  PreparedInput in;
  std::string err;
  if (!prepare_input("zone-sphere:5", PrepareOptions{}, &in, &err)) {
    MESSAGE("zone-sphere unavailable: " << err);
    return;
  }
  for (RemeshMethod m : {RemeshMethod::INM, RemeshMethod::VNM, RemeshMethod::VVM}) {
    EncodeOptions opt;
    opt.remesh.method = m;
    opt.remesh.levels = 4;
    opt.quality = 60;
    opt.fixed_quality = true;  // the table is of this exact setting, not of a rate-controlled one
    EncodeResult res;
    REQUIRE_MESSAGE(encode_mesh(in, opt, &res, &err), err);
    const char* name = m == RemeshMethod::INM ? "INM" : m == RemeshMethod::VNM ? "VNM" : "VVM";
    MESSAGE(table(std::string("remesher output, zone-sphere:5, ") + name + ", 4 levels, q 60",
                  stats_of(res.remesh.pyramid)));
  }
}
