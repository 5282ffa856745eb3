// Binary range encoder, the exact inverse of format/range_decoder.h (LZMA's encoder
// with carry propagation through a cached byte). Also estimates the cost of each
// bit (-log2 p) so the stream writer can report bits per symbol stream.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "format/bit_model.h"

namespace nmsh {

class RangeEncoder {
 public:
  // compact (format version 6, spec section 11.1): the field starts without LZMA's
  // leading zero byte and ends with the fewest bytes a decoder that reads zeros past the
  // end needs.
  explicit RangeEncoder(std::vector<uint8_t>* out, bool compact = false)
      : out_(out), start_(out->size()), compact_(compact) {}

  void bit(BitModel& m, int b);
  // n (0..31) equiprobable bits of v, most significant first.
  void direct_bits(uint32_t v, int n);
  // Writes the final bytes; the decoder then consumes exactly what was written (compact:
  // and up to 4 zero bytes past it).
  void flush();

  // Model cost of everything coded so far, in bits (sum of -log2 p over coded bits).
  double cost_bits() const { return cost_; }

 private:
  void shift_low();

  std::vector<uint8_t>* out_;
  size_t start_;  // where this field's bytes begin in *out_
  bool compact_;
  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  double cost_ = 0;
};

}  // namespace nmsh
