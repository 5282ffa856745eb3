// The decoder's memory estimate (decoder_memory_bytes, what NmshLimits::max_memory
// is checked against) on pyramids big enough for the per-element terms to dominate:
// an upper bound of the decoder's real heap peak (this binary's operator new), and not
// a loose one, so that the default limit means what it says.
#include <doctest/doctest.h>

#include "codec/encode/stream_writer.h"
#include "format/nmsh_decoder.h"
#include "tests/encode/test_stream_pyramids.h"
#include "tests/format/test_heap_peak.h"

using namespace nmsh;
using namespace nmsh::testing;

TEST_CASE("theMemoryEstimateBoundsTheRealPeakWithinAFactorOfTwo") {
  struct Case {
    BaseShape shape;
    int levels;
    EvenUpdate even;
    OddCoding odd;
    OddPredictor predictor;
  };
  for (const Case& k : {Case{BaseShape::Icosahedron, 6, EvenUpdate::Scalar, OddCoding::Flagged, OddPredictor::Butterfly},
                        Case{BaseShape::TwoOctahedra, 6, EvenUpdate::Vector, OddCoding::AllVector, OddPredictor::Midpoint},
                        Case{BaseShape::OpenSquare, 7, EvenUpdate::None, OddCoding::Flagged, OddPredictor::Butterfly}}) {
    PyramidSpec spec;
    spec.shape = k.shape;
    spec.levels = k.levels;
    spec.even = k.even;
    spec.odd = k.odd;
    spec.predictor = k.predictor;
    spec.random = true;
    std::vector<uint8_t> bytes;
    REQUIRE(write_nmsh(make_pyramid(spec), StreamMetadata{}, &bytes));
    NmshInfo info;
    REQUIRE(nmsh_peek_header(bytes.data(), bytes.size(), &info).status == NmshStatus::HeaderReady);
    for (bool keep : {false, true}) {
      const uint64_t estimate = decoder_memory_bytes(info, info.level_count, keep);
      size_t peak = 0;
      if (keep) {
        QuantizedPyramid q;
        peak = peak_during([&] { REQUIRE(decode_nmsh_pyramid(bytes.data(), bytes.size(), &q) == NmshError::None); });
      } else {
        Mesh m;
        peak = peak_during([&] { REQUIRE(decode_nmsh(bytes.data(), bytes.size(), -1, &m) == NmshError::None); });
      }
      MESSAGE(info.levels[info.level_count].vertices << " vertices, keep_pyramid " << keep << ": peak heap " << peak
                                                     << " bytes, estimate " << estimate);
      CHECK(peak <= estimate);
      CHECK(estimate <= 2 * peak);
    }
  }
}
