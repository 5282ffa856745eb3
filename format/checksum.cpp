#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/checksum.h"

#include <array>

namespace nmsh {

namespace {
// Slicing-by-4 tables: decode checksums run over every byte, so a table per byte lane.
struct Crc32Tables {
  std::array<std::array<uint32_t, 256>, 4> t{};
  constexpr Crc32Tables() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 4; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  }
};
constexpr Crc32Tables kTables;
}  // namespace

uint32_t crc32(const void* data, size_t size, uint32_t crc) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint32_t c = ~crc;
  while (size >= 4) {
    c ^= uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
    c = kTables.t[3][c & 0xFF] ^ kTables.t[2][(c >> 8) & 0xFF] ^ kTables.t[1][(c >> 16) & 0xFF] ^
        kTables.t[0][c >> 24];
    p += 4;
    size -= 4;
  }
  while (size--) c = kTables.t[0][(c ^ *p++) & 0xFF] ^ (c >> 8);
  return ~c;
}

namespace {
struct Crc16Table {
  std::array<uint16_t, 256> t{};
  constexpr Crc16Table() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0x8408u ^ (c >> 1) : c >> 1;
      t[i] = uint16_t(c);
    }
  }
};
constexpr Crc16Table kTable16;
}  // namespace

uint16_t crc16(const void* data, size_t size, uint16_t crc) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint32_t c = uint16_t(~crc);
  while (size--) c = kTable16.t[(c ^ *p++) & 0xFF] ^ (c >> 8);
  return uint16_t(~c);
}

}  // namespace nmsh
