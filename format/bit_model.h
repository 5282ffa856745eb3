// Adaptive binary probability model shared by the range encoder and decoder
// (spec/nmsh-format.md "Probability model"). 12-bit probability of a 0 bit with a
// count-driven adaptation rate: the first few bits of a context move it fast (like a
// frequency count), later ones by 1/2^kMaxShift, so both the tiny base chunk and the
// big fine levels are coded well.
#pragma once
#include <bit>
#include <cstdint>

namespace nmsh {

struct BitModel {
  static constexpr int kBits = 12;
  static constexpr uint32_t kOne = 1u << kBits;  // probability 1.0
  static constexpr uint8_t kMaxShift = 5;

  uint16_t p0 = kOne / 2;  // P(bit = 0) * 4096, always in [1, 4095]
  uint8_t shift = 1;       // adaptation rate; grows 1, 2, 2, 3, 3, 3, 3, 4, ... up to kMaxShift
  uint8_t count = 0;       // bits seen, saturating

  void update(int bit) {
    if (bit) p0 = static_cast<uint16_t>(p0 - (p0 >> shift));
    else p0 = static_cast<uint16_t>(p0 + ((kOne - p0) >> shift));
    if (shift < kMaxShift) {
      ++count;
      // shift = bit width of (count + 1): rate ~ 1/(count + 2), a frequency count.
      const int w = std::bit_width(count + 1u);
      shift = static_cast<uint8_t>(w < kMaxShift ? w : kMaxShift);
    }
  }
};

}  // namespace nmsh
