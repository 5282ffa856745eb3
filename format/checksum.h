// CRC-32 (ISO-HDLC / zlib / PNG: reflected polynomial 0xEDB88320, initial value and
// final xor 0xFFFFFFFF). Every .nmsh chunk carries one (spec/nmsh-format.md "Chunks").
// Written here so the decoder needs no zlib/zstd.
#pragma once
#include <cstddef>
#include <cstdint>

namespace nmsh {

// CRC-32 of `size` bytes. Chain calls by passing the previous result as `crc`
// (start with 0): crc32(b, n2, crc32(a, n1)) == crc32 of a followed by b.
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

// CRC-16/IBM-SDLC (X.25, HDLC's 16-bit frame check: reflected polynomial 0x8408, initial
// value and final xor 0xFFFF; "123456789" gives 0x906E): the check of version 6 chunks up
// to 4,080 payload bytes, where it detects every error of up to 3 bits and every burst of
// up to 16 (Hamming distance 4 up to 4,093 bytes). Chained like crc32.
uint16_t crc16(const void* data, size_t size, uint16_t crc = 0);

}  // namespace nmsh
