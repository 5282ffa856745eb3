#include "format/chunk_frame.h"

#include "format/checksum.h"

namespace nmsh::wire {

namespace {
constexpr uint32_t kMaxLength = 1u << 30;  // spec section 12
constexpr size_t kPreamble = 5;

uint32_t load_le(const uint8_t* p, size_t n) {
  uint32_t v = 0;
  for (size_t i = 0; i < n; ++i) v |= uint32_t(p[i]) << (8 * i);
  return v;
}
}  // namespace

FrameRead read_chunk_frame(const uint8_t* p, size_t avail, int version, ChunkFrame* f) {
  if (avail < 1) return FrameRead::NeedMoreData;
  f->type = p[0];
  if (version < kCompactFramingVersion) {
    if (avail < 5) return FrameRead::NeedMoreData;
    f->length = load_le(p + 1, 4);
    f->head = 5;
  } else {
    // LEB128, at most 5 bytes; anything longer or above 2^32 is beyond the limit anyway.
    uint64_t v = 0;
    size_t i = 0;
    for (;; ++i) {
      if (i == 5) return FrameRead::LengthBeyondLimit;
      if (1 + i >= avail) return FrameRead::NeedMoreData;
      const uint8_t b = p[1 + i];
      v |= uint64_t(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) break;
    }
    if (v > kMaxLength) return FrameRead::LengthBeyondLimit;
    f->length = uint32_t(v);
    f->head = 2 + i;
  }
  if (f->length > kMaxLength) return FrameRead::LengthBeyondLimit;
  f->tail = chunk_tail_bytes(version, f->length);
  return FrameRead::Ok;
}

size_t chunk_tail_bytes(int version, uint32_t length) {
  return version >= kCompactFramingVersion && length <= kShortChunkMax ? 2 : 4;
}

uint32_t computed_chunk_check(const uint8_t* p, const ChunkFrame& f, int version) {
  const size_t n = f.head + f.length;
  // From version 7 the check covers the version byte first: versions 6 and 7 share the
  // framing, so a flipped version bit would otherwise go unnoticed.
  const uint8_t v = uint8_t(version);
  const bool seeded = version >= kSeededCheckVersion;
  if (f.tail == 2 && version >= kCompactFramingVersion) return crc16(p, n, seeded ? crc16(&v, 1) : 0);
  return crc32(p, n, seeded ? crc32(&v, 1) : 0);
}

uint32_t stored_chunk_check(const uint8_t* p, const ChunkFrame& f, int) {
  return load_le(p + f.head + f.length, f.tail);
}

void rewrite_chunk_check(uint8_t* p, const ChunkFrame& f, int version) {
  const uint32_t c = computed_chunk_check(p, f, version);
  for (size_t i = 0; i < f.tail; ++i) p[f.head + f.length + i] = uint8_t(c >> (8 * i));
}

void append_chunk(uint8_t type, const uint8_t* payload, size_t size, std::vector<uint8_t>* out, int version) {
  const size_t start = out->size();
  out->push_back(type);
  uint32_t n = uint32_t(size);
  if (version < kCompactFramingVersion) {
    for (int i = 0; i < 4; ++i) out->push_back(uint8_t(n >> (8 * i)));
  } else {
    while (n >= 0x80) {
      out->push_back(uint8_t(n | 0x80));
      n >>= 7;
    }
    out->push_back(uint8_t(n));
  }
  if (size) out->insert(out->end(), payload, payload + size);
  ChunkFrame f;
  f.type = type;
  f.length = uint32_t(size);
  f.head = out->size() - start - size;
  f.tail = chunk_tail_bytes(version, f.length);
  out->resize(out->size() + f.tail);
  rewrite_chunk_check(out->data() + start, f, version);
}

std::vector<ChunkSpan> list_chunks(const uint8_t* b, size_t size) {
  std::vector<ChunkSpan> out;
  if (size < kPreamble) return out;
  const int version = b[4];
  for (size_t pos = kPreamble; pos < size;) {
    ChunkSpan s;
    s.offset = pos;
    if (read_chunk_frame(b + pos, size - pos, version, &s.frame) != FrameRead::Ok) break;
    if (s.frame.total() > size - pos) break;
    out.push_back(s);
    pos += s.frame.total();
  }
  return out;
}

}  // namespace nmsh::wire
