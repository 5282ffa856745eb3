#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/header.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "format/checksum.h"
#include "format/refine.h"

namespace nmsh::wire {

uint64_t load_u64(const uint8_t* p) { return uint64_t(load_u32(p)) | uint64_t(load_u32(p + 4)) << 32; }
double load_f64(const uint8_t* p) {
  const uint64_t u = load_u64(p);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}
float load_f32(const uint8_t* p) {
  const uint32_t u = load_u32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void put_u32(uint32_t v, std::vector<uint8_t>* out) {
  for (int i = 0; i < 4; ++i) out->push_back(uint8_t(v >> (8 * i)));
}
void put_f64(double v, std::vector<uint8_t>* out) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  put_u32(uint32_t(u), out);
  put_u32(uint32_t(u >> 32), out);
}
void put_f32(float v, std::vector<uint8_t>* out) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  put_u32(u, out);
}
void put_varint(uint32_t v, std::vector<uint8_t>* out) {
  while (v >= 0x80) {
    out->push_back(uint8_t(v | 0x80));
    v >>= 7;
  }
  out->push_back(uint8_t(v));
}

namespace {
// Spec section 12: V, E and F are below 2^31 at every level (indices are u32).
constexpr uint64_t kIndexLimit = uint64_t(1) << 31;

// Bounds-checked little reader over the header payload.
struct Reader {
  const uint8_t* p;
  size_t n, pos = 0;
  bool short_read = false;
  bool bad_varint = false;
  bool take(size_t k) {
    if (n - pos < k) {
      short_read = true;
      return false;
    }
    return true;
  }
  uint8_t u8() { return take(1) ? p[pos++] : 0; }
  double f64() {
    if (!take(8)) return 0;
    pos += 8;
    return load_f64(p + pos - 8);
  }
  float f32() {
    if (!take(4)) return 0;
    pos += 4;
    return load_f32(p + pos - 4);
  }
  // LEB128, at most 5 bytes, value < 2^32.
  uint32_t varint() {
    uint32_t v = 0;
    for (int i = 0; i < 5; ++i) {
      if (!take(1)) return 0;
      const uint8_t b = p[pos++];
      if (i == 4 && b > 0x0F) {
        bad_varint = true;
        return 0;
      }
      v |= uint32_t(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) return v;
    }
    return v;
  }
};
}  // namespace

NmshError parse_header_payload(const uint8_t* p, size_t size, const NmshLimits& limits, NmshInfo* info,
                               std::string* detail) {
  auto malformed = [&](const std::string& what) {
    *detail = "header chunk: " + what;
    return NmshError::MalformedField;
  };
  Reader r{p, size};
  const bool compact = info->version >= kCompactFramingVersion;
  int L = 0;
  uint32_t V = 0, F = 0;
  uint64_t E = 0;  // 64 bits: version 6's (3 F0 + boundary) / 2 can reach 2^33 - 2
  bool odd_edge_sum = false;  // version 6: 3 F0 + boundary edges must be even
  if (compact) {
    // Version 6: Level_Count and the flags share a byte, E0 comes as the boundary edges
    // 2 E0 - 3 F0, the source counts are optional and the source bounding box is gone.
    const uint8_t levels = r.u8();
    L = levels & 0x1F;
    info->flags = levels & 0xC0;  // reserved
    V = r.varint();
    F = r.varint();
    const uint32_t boundary = r.varint();
    const uint64_t twice_e = 3 * uint64_t(F) + boundary;
    if (r.bad_varint) return malformed("a count does not fit in 32 bits");
    if (r.short_read) return malformed("payload too short (" + std::to_string(size) + " bytes)");
    if (info->flags)
      return malformed("reserved flag bits set (Level_Byte = " + std::to_string(levels) + ")");
    odd_edge_sum = twice_e & 1;
    // Not clamped to 32 bits: the validity checks below see the E0 the spec derives (a
    // consistent E0 >= 2^32 is *limit exceeded*, not an inconsistent one).
    E = twice_e / 2;
    const bool source_counts = levels & kHeaderSourceCounts;
    info->source_vertices = source_counts ? r.varint() : V;
    info->source_triangles = source_counts ? r.varint() : F;
    for (int k = 0; k < 3; ++k) info->source_bbox_min[k] = info->source_bbox_max[k] = 0;
  } else {
    info->flags = r.u8();
    L = r.u8();
    V = r.varint(), E = r.varint(), F = r.varint();
    info->source_vertices = r.varint();
    info->source_triangles = r.varint();
    for (int k = 0; k < 3; ++k) info->source_bbox_min[k] = r.f32();
    for (int k = 0; k < 3; ++k) info->source_bbox_max[k] = r.f32();
  }
  if (r.bad_varint) return malformed("a count does not fit in 32 bits");
  if (r.short_read) return malformed("payload too short (" + std::to_string(size) + " bytes)");
  if (!compact && info->flags != 0)
    return malformed("reserved flag bits set (Flags = " + std::to_string(info->flags) + ")");
  if (L > kFormatMaxLevels || L > limits.max_levels) {
    *detail = "header chunk: " + std::to_string(L) + " levels exceed the limit of " +
              std::to_string(std::min(kFormatMaxLevels, limits.max_levels));
    return NmshError::LimitExceeded;
  }
  if (odd_edge_sum) return malformed("base boundary edge count and triangle count have an odd sum");
  if (F < 1 || V < 3 || E < 3) return malformed("base mesh needs at least 3 vertices, 3 edges and 1 triangle");
  // Spec section 5: each edge has one or two triangles (E <= 3F, 3F <= 2E), every vertex
  // is in a triangle (V <= 3F), two vertices share at most one edge (E <= V(V-1)/2), and
  // the Euler bound V - E + F <= 2V/3 (at most 2 per component of 3 or more vertices).
  // Together they bound F by V^2: 3 vertices carry at most 2 triangles.
  const uint64_t v = V, e = E, f = F;
  if (e > 3 * f || 3 * f > 2 * e || v > 3 * f || e > v * (v - 1) / 2 || v + 3 * f > 3 * e)
    return malformed("base counts are inconsistent (V=" + std::to_string(V) + ", E=" + std::to_string(E) +
                     ", F=" + std::to_string(F) + ")");
  info->level_count = L;
  info->levels.assign(size_t(L) + 1, NmshLevelInfo{});
  for (int l = 0; l <= L; ++l) {
    const LevelCounts c = level_counts(V, E, F, l);
    if (c.vertices >= kIndexLimit || c.edges >= kIndexLimit || c.triangles >= kIndexLimit) {
      *detail = "header chunk: level " + std::to_string(l) + " would have " + std::to_string(c.vertices) +
                " vertices, " + std::to_string(c.edges) + " edges and " + std::to_string(c.triangles) +
                " triangles, beyond the format's limit of 2^31 - 1 each";
      return NmshError::LimitExceeded;
    }
    info->levels[l].vertices = c.vertices;
    info->levels[l].edges = c.edges;
    info->levels[l].triangles = c.triangles;
  }
  for (int l = 1; l <= L; ++l) {
    LevelParams& lp = info->levels[l].params;
    uint8_t modes = 0;
    if (compact) {  // Modes first: bit 4 says whether Tangent_Step follows Step
      modes = r.u8();
      lp.step = r.f32();
      lp.tangent_step = modes & kModesOwnTangentStep ? r.f32() : lp.step;
    } else {
      lp.step = info->version >= 2 ? r.f32() : r.f64();
      lp.tangent_step = info->version >= 2 ? r.f32() : r.f64();
      modes = r.u8();
    }
    if (r.short_read) return malformed("payload too short for " + std::to_string(L) + " levels");
    const std::string which = "level " + std::to_string(l) + ": ";
    if (!std::isfinite(lp.step) || !std::isfinite(lp.tangent_step) || lp.step < 0 || lp.tangent_step < 0)
      return malformed(which + "quantization steps must be finite and non-negative");
    if ((modes & 3) == 3) return malformed(which + "invalid even-update mode 3");
    // Bit 3 (the butterfly predictor) exists from version 2 on, bit 4 (own tangent step)
    // from 6, bit 5 (the curve predictor) from 7.
    const uint8_t reserved = info->version >= kCurvePredictorVersion ? 0xC0
                             : compact                                ? 0xE0
                             : info->version >= 2                     ? 0xF0
                                                                      : 0xF8;
    if (modes & reserved) return malformed(which + "reserved mode bits set (Modes = " + std::to_string(modes) + ")");
    lp.even = static_cast<EvenUpdate>(modes & 3);
    lp.odd = static_cast<OddCoding>((modes >> 2) & 1);
    lp.predictor = static_cast<OddPredictor>((modes >> 3) & 1);
    lp.curve = modes & kModesCurvePredictor;
    if (lp.curve && lp.odd == OddCoding::AllVector)
      return malformed(which + "the curve predictor needs flagged odd coding");
  }
  if (r.pos != size) return malformed(std::to_string(size - r.pos) + " unexpected bytes at the end of the payload");
  return NmshError::None;
}

void write_header_payload(const NmshInfo& info, std::vector<uint8_t>* out) {
  const NmshLevelInfo& base = info.levels[0];
  const bool compact = info.version >= kCompactFramingVersion;
  if (compact) {
    const bool counts = !(info.level_count == 0 && info.source_vertices == base.vertices &&
                          info.source_triangles == base.triangles);
    out->push_back(uint8_t(info.level_count | (counts ? kHeaderSourceCounts : 0)));
    put_varint(uint32_t(base.vertices), out);
    put_varint(uint32_t(base.triangles), out);
    put_varint(uint32_t(2 * base.edges - 3 * base.triangles), out);
    if (counts) {
      put_varint(info.source_vertices, out);
      put_varint(info.source_triangles, out);
    }
  } else {
    out->push_back(info.flags);
    out->push_back(uint8_t(info.level_count));
    put_varint(uint32_t(base.vertices), out);
    put_varint(uint32_t(base.edges), out);
    put_varint(uint32_t(base.triangles), out);
    put_varint(info.source_vertices, out);
    put_varint(info.source_triangles, out);
    for (int k = 0; k < 3; ++k) put_f32(info.source_bbox_min[k], out);
    for (int k = 0; k < 3; ++k) put_f32(info.source_bbox_max[k], out);
  }
  for (int l = 1; l <= info.level_count; ++l) {
    const LevelParams& lp = info.levels[l].params;
    const uint8_t modes = uint8_t(uint8_t(lp.even) | uint8_t(lp.odd) << 2 | uint8_t(lp.predictor) << 3 |
                                  (lp.curve ? kModesCurvePredictor : 0));
    if (compact) {
      // Bit patterns compared: a -0 tangent step beside a +0 step is still written.
      const bool own_tangent = std::signbit(lp.tangent_step) != std::signbit(lp.step) ||
                               float(lp.tangent_step) != float(lp.step);
      out->push_back(uint8_t(modes | (own_tangent ? kModesOwnTangentStep : 0)));
      put_f32(float(lp.step), out);
      if (own_tangent) put_f32(float(lp.tangent_step), out);
    } else {
      if (info.version >= 2) {
        put_f32(float(lp.step), out);
        put_f32(float(lp.tangent_step), out);
      } else {
        put_f64(lp.step, out);
        put_f64(lp.tangent_step, out);
      }
      out->push_back(modes);
    }
  }
}

}  // namespace nmsh::wire
