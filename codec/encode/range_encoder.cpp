#include "codec/encode/range_encoder.h"

#include <cmath>

namespace nmsh {

namespace {
// -log2(p / 4096) for every 12-bit probability, computed once.
struct CostTable {
  double c[BitModel::kOne + 1];
  CostTable() {
    c[0] = 64;
    for (uint32_t p = 1; p <= BitModel::kOne; ++p) c[p] = -std::log2(double(p) / BitModel::kOne);
  }
};
const CostTable& cost_table() {
  static const CostTable t;
  return t;
}
}  // namespace

void RangeEncoder::shift_low() {
  if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
    uint8_t temp = cache_;
    do {
      out_->push_back(static_cast<uint8_t>(temp + carry));
      temp = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::bit(BitModel& m, int b) {
  const uint32_t bound = (range_ >> BitModel::kBits) * m.p0();
  const CostTable& ct = cost_table();
  if (b == 0) {
    cost_ += ct.c[m.p0()];
    range_ = bound;
  } else {
    cost_ += ct.c[BitModel::kOne - m.p0()];
    low_ += bound;
    range_ -= bound;
  }
  m.update(b);
  while (range_ < (1u << 24)) {
    range_ <<= 8;
    shift_low();
  }
}

void RangeEncoder::direct_bits(uint32_t v, int n) {
  for (int i = n - 1; i >= 0; --i) {
    range_ >>= 1;
    if ((v >> i) & 1) low_ += range_;
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      shift_low();
    }
  }
  cost_ += n;
}

void RangeEncoder::flush() {
  if (compact_) {
    // Any value in [Low, Low + Range) decodes the same symbols: take the one with the most
    // zero bytes at the end (a multiple of 2^32, which carries into the bytes before, or
    // else of 2^24, which Range >= 2^24 always allows), since the decoder reads them back
    // as zeros once they are dropped.
    const uint64_t end = low_ + range_;
    const uint64_t at32 = (low_ + 0xFFFFFFFFu) & ~uint64_t(0xFFFFFFFFu);
    low_ = at32 < end ? at32 : (low_ + 0xFFFFFFu) & ~uint64_t(0xFFFFFFu);
  }
  for (int i = 0; i < 5; ++i) shift_low();
  if (!compact_) return;
  out_->erase(out_->begin() + std::ptrdiff_t(start_));  // LZMA's first byte, always 0
  // The last 4 bytes are Low's: drop those that are zero (never bytes before them).
  for (int i = 0; i < 4 && out_->size() > start_ && out_->back() == 0; ++i) out_->pop_back();
}

}  // namespace nmsh
