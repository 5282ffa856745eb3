// The chunk frame of every version (spec/nmsh-format.md section 4): Chunk_Type, then
// Chunk_Length (u32 up to version 5, a varint from version 6), the payload, and the
// chunk's check (CRC-32 up to version 5; from version 6 CRC-16 for payloads up to
// kShortChunkMax bytes, CRC-32 above). Read and written here only, so the decoder, the
// writer, the tests and the fuzz harness agree on it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace nmsh::wire {

inline constexpr int kCompactFramingVersion = 6;  // varint lengths, CRC-16 on short chunks, no End chunk
inline constexpr int kSeededCheckVersion = 7;     // chunk checks start with the version byte
inline constexpr uint32_t kShortChunkMax = 4080;  // CRC-16 keeps Hamming distance 4 up to 4,093 checked bytes

struct ChunkFrame {
  uint8_t type = 0;
  uint32_t length = 0;  // payload bytes
  size_t head = 0;      // Chunk_Type and Chunk_Length bytes
  size_t tail = 0;      // check bytes
  size_t total() const { return head + length + tail; }
};

enum class FrameRead {
  Ok,                 // *frame is set (the chunk's bytes may still be incomplete: compare total())
  NeedMoreData,       // Chunk_Type and Chunk_Length have not all arrived
  LengthBeyondLimit,  // Chunk_Length above 2^30 (or a varint that does not fit in 32 bits)
};

// Reads the frame head at p (avail bytes there) of a stream of `version`.
FrameRead read_chunk_frame(const uint8_t* p, size_t avail, int version, ChunkFrame* frame);

// Check bytes after a payload of `length` bytes.
size_t chunk_tail_bytes(int version, uint32_t length);

// The check of the complete chunk at p (head and payload), and the one stored in its tail.
uint32_t computed_chunk_check(const uint8_t* p, const ChunkFrame& frame, int version);
uint32_t stored_chunk_check(const uint8_t* p, const ChunkFrame& frame, int version);

// Overwrites the stored check of the complete chunk at p with the right one (tests, fuzzing).
void rewrite_chunk_check(uint8_t* p, const ChunkFrame& frame, int version);

// Appends Chunk_Type, Chunk_Length, the payload and its check, in the framing of `version`
// (the default: the u32 length and CRC-32 of versions 1 to 5).
void append_chunk(uint8_t type, const uint8_t* payload, size_t size, std::vector<uint8_t>* out, int version = 5);

// The complete chunks of a stream (version from its 5th byte), from the preamble on, up
// to the first frame that is incomplete or invalid.
struct ChunkSpan {
  size_t offset = 0;  // of Chunk_Type
  ChunkFrame frame;
  size_t payload() const { return offset + frame.head; }
  size_t end() const { return offset + frame.total(); }
};
std::vector<ChunkSpan> list_chunks(const uint8_t* bytes, size_t size);

}  // namespace nmsh::wire
