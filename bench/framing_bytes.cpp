// Where the bytes of .nmsh files go, and what the same pyramids cost in another format
// version: for each FILE, the pyramid it carries is decoded and written again in versions
// 5 and 6 (the same coefficients, base grid and steps, so the same decoded meshes), and
// each stream's bytes are split into preamble, chunk frames (type + length + check), the
// header's fields, the base chunk's fixed fields, the range-coded data and the End chunk.
// One JSON line per (file, version).
//
// Not built by CMake; by hand, after a build:
//   g++ -O2 -std=c++20 -I. bench/framing_bytes.cpp build/libnmsh_encode.a build/libnmsh_decoder.a \
//       build/libnmsh_common.a -ltbb -lpthread -o /tmp/framing_bytes && /tmp/framing_bytes FILE.nmsh...
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "codec/encode/stream_writer.h"
#include "format/header.h"
#include "format/nmsh_decoder.h"

using namespace nmsh;

namespace {

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// Header payload bytes by field: the bounding box (versions 1 to 5), the level
// parameters, and the rest (flags, level count, counts).
struct HeaderSplit {
  size_t bbox = 0, level_params = 0, counts = 0;
};
HeaderSplit split_header(const NmshInfo& info, size_t payload) {
  HeaderSplit h;
  const bool compact = info.version >= wire::kCompactFramingVersion;
  if (!compact) h.bbox = 24;
  for (int l = 1; l <= info.level_count; ++l) {
    const LevelParams& p = info.levels[l].params;
    h.level_params += info.version == 1 ? 17 : !compact ? 9 : p.tangent_step == p.step ? 5 : 9;
  }
  h.counts = payload - h.bbox - h.level_params;
  return h;
}

void report(const std::string& name, const std::vector<uint8_t>& b) {
  NmshInfo info;
  QuantizedPyramid p;
  if (decode_nmsh_pyramid(b.data(), b.size(), &p, &info) != NmshError::None) {
    std::printf("{\"file\": \"%s\", \"error\": \"does not decode\"}\n", name.c_str());
    return;
  }
  size_t frames = 0, end = 0, base_fixed = 0, coded = 0, levels_coded = 0;
  HeaderSplit h;
  for (const wire::ChunkSpan& c : wire::list_chunks(b.data(), b.size())) {
    const size_t frame = c.frame.head + c.frame.tail;
    if (c.frame.type == wire::kEndChunk) {
      end += c.frame.total();
      continue;
    }
    frames += frame;
    if (c.frame.type == wire::kHeaderChunk) h = split_header(info, c.frame.length);
    if (c.frame.type == wire::kBaseChunk) {
      base_fixed = wire::base_fixed_bytes(info.version);
      coded += c.frame.length - base_fixed;
    }
    if (c.frame.type == wire::kLevelChunk) levels_coded += c.frame.length;
  }
  std::printf(
      "{\"file\": \"%s\", \"version\": %d, \"levels\": %d, \"bytes\": %zu, \"preamble\": 5, \"frames\": %zu, "
      "\"end_chunk\": %zu, \"header_counts\": %zu, \"header_bbox\": %zu, \"header_level_params\": %zu, "
      "\"base_fixed\": %zu, \"base_coded\": %zu, \"levels_coded\": %zu}\n",
      name.c_str(), info.version, info.level_count, b.size(), frames, end, h.counts, h.bbox, h.level_params,
      base_fixed, coded, levels_coded);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: framing_bytes FILE.nmsh...\n");
    return 1;
  }
  for (int i = 1; i < argc; ++i) {
    const std::vector<uint8_t> in = read_file(argv[i]);
    QuantizedPyramid p;
    NmshInfo info;
    std::string detail;
    if (decode_nmsh_pyramid(in.data(), in.size(), &p, &info, &detail) != NmshError::None) {
      std::fprintf(stderr, "framing_bytes: error: %s: %s\n", argv[i], detail.c_str());
      return 1;
    }
    for (int version : {5, 6}) {
      StreamMetadata meta;
      meta.format_version = version;
      meta.source_vertices = info.source_vertices;
      meta.source_triangles = info.source_triangles;
      for (int d = 0; d < 3; ++d) {
        meta.source_bbox_min[d] = info.source_bbox_min[d];
        meta.source_bbox_max[d] = info.source_bbox_max[d];
      }
      std::vector<uint8_t> out;
      if (!write_nmsh(p, meta, &out, nullptr, &detail)) {
        std::fprintf(stderr, "framing_bytes: error: %s: %s\n", argv[i], detail.c_str());
        return 1;
      }
      Mesh a, b;
      if (decode_nmsh(in.data(), in.size(), -1, &a) != NmshError::None ||
          decode_nmsh(out.data(), out.size(), -1, &b) != NmshError::None || a.positions != b.positions ||
          a.triangles != b.triangles) {
        std::fprintf(stderr, "framing_bytes: error: %s: version %d does not decode to the same mesh\n", argv[i],
                     version);
        return 1;
      }
      report(argv[i], out);
    }
  }
  return 0;
}
