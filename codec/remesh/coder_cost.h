// What the range coder would spend, without coding: for encoder choices made by the
// coder's own cost (format/coefficient_coding.h and format/base_coding.h are templates
// over a coder; these are coders that write nothing).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "format/bit_model.h"
#include "format/coefficient_coding.h"

namespace nmsh {

// -log2 of the probability the model gives bit b (tabulated on the top 12 of its 15 bits).
inline double bit_cost(const BitModel& m, int b) {
  struct Table {
    std::array<float, 4097> bits;
    Table() {
      for (int i = 0; i <= 4096; ++i) bits[i] = float(-std::log2(std::max(i, 1) / 4096.0));
    }
  };
  static const Table table;
  const uint32_t p0 = m.p0();
  return table.bits[(b ? BitModel::kOne - p0 : p0) >> 3];
}

// Codes like the range encoder and writes nothing: sums the cost (count) and adapts the
// models as the encoder would (adapt). Without adapt it prices a value under the models
// as they stand; without count it only moves the models on.
struct CostingCoder {
  static constexpr bool kEncoding = true;
  double bits = 0;
  bool count = true, adapt = true;
  int bit(BitModel& m, int b) {
    if (count) bits += bit_cost(m, b);
    if (adapt) m.update(b);
    return b;
  }
  uint32_t direct(uint32_t v, int n) {
    if (count) bits += n;
    return v;
  }
  void stream(coding::Stream) {}
  void symbol(int64_t) {}
  bool ok() const { return true; }
};

}  // namespace nmsh
