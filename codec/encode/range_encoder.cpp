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
  for (int i = 0; i < 5; ++i) shift_low();
}

}  // namespace nmsh
