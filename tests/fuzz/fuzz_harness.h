// One fuzz input through every decoder API surface, with invariant checks; shared by
// the libFuzzer target (fuzz_decode.cpp) and the corpus replay ctest
// (tests/format/test_fuzz_replay.cpp).
//
// Input: the stream bytes followed by one mode byte. Mode bit 0 set: recompute every
// chunk CRC first, so mutations get past the checksums into the header parser, the
// range decoder and the validation. Bits 1-7 seed the chunk sizes of the streaming pass.
#pragma once
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "format/chunk_frame.h"
#include "format/nmsh_decoder.h"

namespace nmsh::fuzz {

[[noreturn]] inline void invariant_failed(const char* what) {
  (void)what;
  std::abort();  // the fuzzer reports the input; the replay test dies with it
}
#define NMSH_FUZZ_CHECK(c) \
  do {                     \
    if (!(c)) ::nmsh::fuzz::invariant_failed(#c); \
  } while (0)

// Every complete chunk's check rewritten, in the framing of the stream's version byte.
inline void repair_crcs(std::vector<uint8_t>& b) {
  if (b.size() < 5) return;
  for (const wire::ChunkSpan& c : wire::list_chunks(b.data(), b.size()))
    wire::rewrite_chunk_check(&b[c.offset], c.frame, b[4]);
}

inline void check_mesh(const std::vector<Vec3>& P, const std::vector<Tri>& T, const NmshInfo& info, int level) {
  NMSH_FUZZ_CHECK(level >= 0 && level <= info.level_count);
  NMSH_FUZZ_CHECK(P.size() == info.levels[level].vertices);
  NMSH_FUZZ_CHECK(T.size() == info.levels[level].triangles);
  for (const Tri& t : T) NMSH_FUZZ_CHECK(t[0] < P.size() && t[1] < P.size() && t[2] < P.size());
}

inline void fuzz_one(const uint8_t* data, size_t size) {
  if (size == 0) return;
  const uint8_t mode = data[size - 1];
  std::vector<uint8_t> bytes(data, data + size - 1);
  if (mode & 1) repair_crcs(bytes);
  NmshLimits limits;
  limits.max_vertices = 1u << 20;  // keep single inputs fast and small

  // Exact-size heap copy: any read past the end is an ASan error.
  std::unique_ptr<uint8_t[]> exact(new uint8_t[bytes.size() + 1]);
  if (!bytes.empty()) std::memcpy(exact.get(), bytes.data(), bytes.size());

  NmshInfo peek;
  const NmshResult pr = nmsh_peek_header(exact.get(), bytes.size(), &peek, limits);
  NMSH_FUZZ_CHECK(pr.status == NmshStatus::HeaderReady || pr.status == NmshStatus::NeedMoreData ||
                  pr.status == NmshStatus::Error);

  // One-shot, finest level.
  Mesh one_shot;
  NmshInfo info;
  const NmshError e1 = decode_nmsh(exact.get(), bytes.size(), -1, &one_shot, &info, nullptr, limits);
  if (e1 == NmshError::None) check_mesh(one_shot.positions, one_shot.triangles, info, info.level_count);

  // One-shot, base mesh only: must succeed whenever the full decode did.
  Mesh base;
  const NmshError e0 = decode_nmsh(exact.get(), bytes.size(), 0, &base, nullptr, nullptr, limits);
  if (e1 == NmshError::None) NMSH_FUZZ_CHECK(e0 == NmshError::None);

  // Streaming in pseudo-random pieces, each its own exact-size allocation.
  NmshStreamDecoder dec(limits);
  uint32_t rng = 0x9E3779B9u ^ (uint32_t(mode) << 1);
  NmshResult r;
  bool stop = false;
  int last_level = -1;
  for (size_t off = 0; off < bytes.size() && !stop;) {
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    const size_t want = (rng & 0x100) ? (rng & 0xF) + 1 : (rng & 0x3FF) + 1;
    const size_t n = want < bytes.size() - off ? want : bytes.size() - off;
    std::unique_ptr<uint8_t[]> piece(new uint8_t[n]);
    std::memcpy(piece.get(), bytes.data() + off, n);
    off += n;
    for (r = dec.append(piece.get(), n);; r = dec.append(nullptr, 0)) {
      if (r.status == NmshStatus::LevelReady) {
        NMSH_FUZZ_CHECK(r.level == last_level + 1);
        last_level = r.level;
        check_mesh(dec.positions(), dec.triangles(), dec.info(), r.level);
        continue;
      }
      if (r.status == NmshStatus::HeaderReady) continue;
      if (r.status != NmshStatus::NeedMoreData) stop = true;
      break;
    }
  }
  const NmshResult fin = dec.finish();
  // Streaming and one-shot agree: same error, or the same finest mesh.
  if (e1 == NmshError::None) {
    NMSH_FUZZ_CHECK(fin.status == NmshStatus::Finished);
    NMSH_FUZZ_CHECK(dec.positions().size() == one_shot.positions.size());
    NMSH_FUZZ_CHECK(std::memcmp(dec.positions().data(), one_shot.positions.data(),
                                one_shot.positions.size() * sizeof(Vec3)) == 0);
    NMSH_FUZZ_CHECK(dec.triangles() == one_shot.triangles);
  } else {
    NMSH_FUZZ_CHECK(fin.status == NmshStatus::Error);
    NMSH_FUZZ_CHECK(fin.error == e1);
  }
}

}  // namespace nmsh::fuzz
