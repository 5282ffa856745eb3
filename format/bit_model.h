// Adaptive binary probability model shared by the range encoder and decoder
// (spec/nmsh-format.md "Probability model"): the mean of two 15-bit estimates of
// P(bit = 0), a fast one (rate 1/8) that follows local statistics and a slow one
// (rate 1/128) that averages out noise. Both start like a frequency count (rate
// 1/2, 1/4, 1/4, 1/8, ...: shift = bit width of the bits seen + 1) so the few
// symbols of a small base or level chunk are coded well too. Chosen by measurement
// (spec "Changelog" has the comparison).
#pragma once
#include <array>
#include <bit>
#include <cstdint>

// For the few calls of the decoder's per-bit loop that clang (and so emscripten) would
// otherwise leave out of line: 8 % of the WASM decode time went to calling bit().
#if defined(__GNUC__)
#define NMSH_HOT_INLINE inline __attribute__((always_inline))
#define NMSH_OUT_OF_LINE __attribute__((noinline))
#define NMSH_HOT_INLINE_LAMBDA __attribute__((always_inline))
#else
#define NMSH_HOT_INLINE_LAMBDA
#define NMSH_HOT_INLINE inline
#define NMSH_OUT_OF_LINE
#endif

namespace nmsh {

namespace detail {
// Per count: the fast shift min(w, 3) | the slow shift min(w, 7) << 4, with w the bit
// width of count + 1 (a table lookup instead of bit_width and two minima per bit).
inline constexpr std::array<uint8_t, 256> make_bit_model_shifts(int fast, int slow) {
  std::array<uint8_t, 256> v{};
  for (int c = 0; c < 256; ++c) {
    const int w = std::bit_width(unsigned(c) + 1u);
    v[c] = uint8_t((w < fast ? w : fast) | (w < slow ? w : slow) << 4);
  }
  return v;
}
}  // namespace detail

struct BitModel {
  static constexpr int kBits = 15;
  static constexpr uint32_t kOne = 1u << kBits;  // probability 1.0
  static constexpr int kFastShift = 3, kSlowShift = 7;

  uint16_t fast = kOne / 2, slow = kOne / 2;  // each in [1, kOne - 1]
  uint8_t count = 0;                          // bits seen, saturating at 255

  // P(bit = 0) * 2^15, in [1, 2^15 - 1].
  uint32_t p0() const { return (uint32_t(fast) + slow) >> 1; }

  // A branch on the bit rather than both candidates and a select: at the rates a viewer
  // streams (about 70 dB) nearly every decision is the likely one, so the branch predicts
  // and half the arithmetic is skipped (WASM decode 1-9 % faster on horse and igea at
  // 70 dB, 1-2 % at 76 dB, 5 % slower on horse at 85 dB: web/README.md, eighth session).
  NMSH_HOT_INLINE void update(int bit) {
    static constexpr std::array<uint8_t, 256> kShifts = detail::make_bit_model_shifts(kFastShift, kSlowShift);
    const uint32_t shifts = kShifts[count];
    if (bit) {
      fast = down(fast, shifts & 15);
      slow = down(slow, shifts >> 4);
    } else {
      fast = up(fast, shifts & 15);
      slow = up(slow, shifts >> 4);
    }
    count = uint8_t(count + (count < 255));
  }

 private:
  static uint16_t down(uint16_t p, uint32_t shift) { return static_cast<uint16_t>(p - (p >> shift)); }
  static uint16_t up(uint16_t p, uint32_t shift) { return static_cast<uint16_t>(p + ((kOne - p) >> shift)); }
};

}  // namespace nmsh
