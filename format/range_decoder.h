// Binary range decoder (spec/nmsh-format.md "Range coder"): LZMA's carry-less
// decoder with 12-bit probabilities. Safe on hostile bytes: reading past the end of
// the data yields zero bytes and counts them, so callers check overran() instead of
// bounds-checking every bit. Inline because it is the decoder's hot loop.
#pragma once
#include <cstddef>
#include <cstdint>

#include "format/bit_model.h"

namespace nmsh {

class RangeDecoder {
 public:
  // Starts decoding `size` bytes. False if the data cannot be a range-coded stream
  // (fewer than 5 bytes, first byte not 0, or the initial code not below the range).
  bool init(const uint8_t* data, size_t size) {
    cur_ = data;
    end_ = data + size;
    range_ = 0xFFFFFFFFu;
    code_ = 0;
    overrun_ = 0;
    if (size < 5 || data[0] != 0) return false;
    for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next_byte();
    return code_ < range_;
  }

  NMSH_HOT_INLINE int bit(BitModel& m) {
    const uint32_t bound = (range_ >> BitModel::kBits) * m.p0();
    // Selects rather than a branch on the (unpredictable) decoded bit.
    const int b = code_ >= bound;
    code_ = b ? code_ - bound : code_;
    range_ = b ? range_ - bound : bound;
    m.update(b);
    normalize();
    return b;
  }

  // n (0..31) equiprobable bits, most significant first.
  uint32_t direct_bits(int n) {
    uint32_t v = 0;
    for (int i = 0; i < n; ++i) {
      range_ >>= 1;
      uint32_t b = 0;
      if (code_ >= range_) {
        code_ -= range_;
        b = 1;
      }
      v = (v << 1) | b;
      normalize();
    }
    return v;
  }

  // True once the decoder needed bytes beyond the data (a conforming stream never does).
  bool overran() const { return overrun_ != 0; }
  // Bytes consumed so far, including the 5 initial ones (past-the-end reads included).
  size_t consumed(const uint8_t* begin) const { return size_t(cur_ - begin) + overrun_; }
  // A conforming range-coded field is consumed exactly (spec "Range coder", end of data).
  bool finished_exactly() const { return overrun_ == 0 && cur_ == end_; }

 private:
  uint8_t next_byte() {
    if (cur_ < end_) return *cur_++;
    ++overrun_;
    return 0;
  }
  NMSH_HOT_INLINE void normalize() {
    while (range_ < (1u << 24)) {  // up to twice: a bit can leave as little as 2^12
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }

  const uint8_t* cur_ = nullptr;
  const uint8_t* end_ = nullptr;
  uint32_t range_ = 0, code_ = 0;
  size_t overrun_ = 0;
};

}  // namespace nmsh
