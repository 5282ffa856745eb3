// Binary range encoder, the exact inverse of format/range_decoder.h (LZMA's encoder
// with carry propagation through a cached byte). Also estimates the cost of each
// bit (-log2 p) so the stream writer can report bits per symbol stream.
#pragma once
#include <cstdint>
#include <vector>

#include "format/bit_model.h"

namespace nmsh {

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<uint8_t>* out) : out_(out) {}

  void bit(BitModel& m, int b);
  // n (0..31) equiprobable bits of v, most significant first.
  void direct_bits(uint32_t v, int n);
  // Writes the final bytes; the decoder then consumes exactly what was written.
  void flush();

  // Model cost of everything coded so far, in bits (sum of -log2 p over coded bits).
  double cost_bits() const { return cost_; }

 private:
  void shift_low();

  std::vector<uint8_t>* out_;
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  double cost_ = 0;
};

}  // namespace nmsh
