// The remesher's command-line options, shared by nmenc and nmremesh: parsed and
// checked in one place so both tools spell and bound them the same way.
#pragma once
#include <string>

#include "codec/encode/pipeline.h"
#include "codec/remesh/remesher.h"
#include "common/cli.h"

namespace nmsh::cli {

// True if `a` is one of --method, --levels, --aperture, --foot-reach, --vnm-levels,
// --base-size, --feature-angle (its value read with `value()`); fails with a one-line message
// on a bad value.
template <class Value>
bool remesh_flag(const std::string& a, Value&& value, RemeshOptions* r, int* vnm_levels, PrepareOptions* p) {
  if (a == "--method") {
    const std::string v = value();
    if (!parse_method(v, &r->method)) fail("--method must be one of inm, vnm, vvm, got '" + v + "'");
  } else if (a == "--levels") {
    r->levels = int_option(a, value(), 0, 10);
  } else if (a == "--aperture") {
    r->aperture = number(a, value());  // range: check_remesh_flags
  } else if (a == "--foot-reach") {
    r->foot_reach = number(a, value());
  } else if (a == "--vnm-levels") {
    *vnm_levels = int_option(a, value(), 0, 10);
  } else if (a == "--feature-angle") {
    // One knob for both stages: the parameterization keeps such edges on base edges, the
    // remesher keeps the odd vertices along them on the crease.
    r->crease_angle_deg = p->param.feature_angle_deg = number(a, value(), 0, 180);
  } else if (a == "--base-size") {
    p->param.target_base_vertices = int_option(a, value(), 0, 1 << 30);  // 0: automatic
  } else {
    return false;
  }
  return true;
}

// Ranges of the shared options, checked after parsing.
inline void check_remesh_flags(const RemeshOptions& r, int vnm_levels) {
  if (r.levels < 0 || r.levels > 10) fail("--levels must be 0..10");
  if (!(r.aperture > 0 && r.aperture <= 1)) fail("--aperture must be in (0, 1]");
  if (!(r.foot_reach >= 0 && r.foot_reach <= 2.5)) fail("--foot-reach must be in [0, 2.5]");
  if (vnm_levels < 0) fail("--vnm-levels must be >= 0");
}

}  // namespace nmsh::cli
