// Binary range decoder (spec/nmsh-format.md "Range coder"): LZMA's carry-less
// decoder with 15-bit probabilities. Safe on hostile bytes: reading past the end of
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
  // compact (version 6, spec section 11.1): no leading zero byte, and the field may end
  // up to kCompactSlack bytes early, read as zeros (the writer drops the flush's final
  // zero bytes): any size, even 0, may start.
  bool init(const uint8_t* data, size_t size, bool compact = false) {
    begin_ = cur_ = data;
    end_ = data + size;
    range_ = 0xFFFFFFFFu;
    code_ = 0;
    overrun_ = 0;
    slack_ = compact ? kCompactSlack : 0;
    if (!compact && (size < 5 || data[0] != 0)) return false;
    for (int i = compact ? 1 : 0; i < 5; ++i) code_ = (code_ << 8) | next_byte();
    return code_ < range_;
  }
  static constexpr size_t kCompactSlack = 4;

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

  // True once the decoder needed more bytes beyond the data than the field may leave
  // out (none, or up to 4 zeros in compact mode): a conforming stream never does.
  bool overran() const { return overrun_ > slack_; }
  // Bytes consumed so far, including the 5 initial ones (past-the-end reads included).
  size_t consumed(const uint8_t* begin) const { return size_t(cur_ - begin) + overrun_; }
  // A conforming range-coded field is consumed exactly (spec "Range coder", end of data):
  // every byte read, none past the end; compact: it ends as the writer ends it (below).
  bool finished_exactly() const {
    if (cur_ != end_ || overrun_ > slack_) return false;
    return slack_ == 0 ? overrun_ == 0 : compact_end_is_canonical();
  }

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

  // Compact mode (spec section 11.1): the last 4 bytes taken, W (zeros past the end), are
  // the writer's final value, which it picks from [Low, Low + Range) with Low = W - Code:
  // 0 when that holds a multiple of 2^32, else the first multiple of 2^24; and it drops
  // W's zero bytes at the end, so exactly that many were read past the end. One field, one
  // byte string: an extra or missing byte, or other final bytes, are malformed.
  bool compact_end_is_canonical() const {
    const size_t size = size_t(end_ - begin_), taken = size + overrun_;  // taken >= 4
    uint32_t w = 0;
    for (size_t i = taken - 4; i < taken; ++i) w = (w << 8) | (i < size ? begin_[i] : 0u);
    const uint32_t low = w - code_;
    const bool at32 = low == 0 || uint64_t(low) + range_ > (uint64_t(1) << 32);
    const uint32_t want = at32 ? 0u : (low + 0xFFFFFFu) & 0xFF000000u;  // low <= 2^32 - 2^24 here
    if (w != want) return false;
    return overrun_ == (w == 0 ? 4u : 3u);
  }

  const uint8_t* begin_ = nullptr;
  const uint8_t* cur_ = nullptr;
  const uint8_t* end_ = nullptr;
  uint32_t range_ = 0, code_ = 0;
  size_t overrun_ = 0;
  size_t slack_ = 0;
};

}  // namespace nmsh
