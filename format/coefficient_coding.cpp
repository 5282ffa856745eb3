#include "common/strict_fp.h"
NMSH_STRICT_FP_BEGIN  // the whole file: spec section 1 arithmetic

#include "format/coefficient_coding.h"

#include <algorithm>
#include <cmath>

namespace nmsh::coding {

const char* stream_name(Stream s) {
  switch (s) {
    case Stream::BaseConnectivity: return "base_connectivity";
    case Stream::BasePositions: return "base_positions";
    case Stream::Flags: return "flags";
    case Stream::OddScalar: return "odd_scalar";
    case Stream::OddVector: return "odd_vector";
    case Stream::Even: return "even";
    case Stream::Count: break;
  }
  return "?";
}

void collect_parent(const QuantizedLevel& q, uint32_t V, uint32_t E, std::vector<int32_t>* coef,
                    std::vector<uint8_t>* flag) {
  resize_for_overwrite(*coef, size_t(V) + E);
  resize_for_overwrite(*flag, size_t(V) + E);
  int32_t* c = coef->data();
  uint8_t* f = flag->data();
  if (q.params.even == EvenUpdate::Scalar)
    std::copy(q.even_scalar.begin(), q.even_scalar.begin() + V, c);
  else if (q.params.even == EvenUpdate::Vector)
    for (uint32_t i = 0; i < V; ++i) c[i] = q.even_vector[i][0];
  else
    std::fill(c, c + V, 0);
  std::fill(f, f + V, uint8_t(0));
  for (uint32_t e = 0; e < E; ++e) {
    const bool nn = q.non_normal[e] != 0;
    c[V + e] = nn ? q.odd_vector[e][0] : q.odd_scalar[e];
    f[V + e] = nn ? 1 : 0;
  }
}

void offset_hints(const std::vector<double>& offset, double step, std::vector<uint32_t>* hint) {
  resize_for_overwrite(*hint, offset.size());
  // 4x: the activity buckets are logarithmic, and a quarter-step offset already tells
  // (q50, bytes without / with the hint at 1x, 4x: rocker-arm 5,223 / 5,191 / 5,106,
  // bunny 7,585 / 7,561 / 7,496; 8x and 16x no better).
  for (size_t e = 0; e < offset.size(); ++e) (*hint)[e] = offset_hint(offset[e], step);
}

}  // namespace nmsh::coding
