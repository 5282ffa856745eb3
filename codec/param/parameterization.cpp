#include "codec/param/parameterization.h"

namespace nmsh {

// Midpoint and distance of two parameter points in a chart that holds both (a hinge chart
// when one does: distances are then in the base mesh's 3D units).
bool Parameterization::midpoint(const ParamPoint& a, const ParamPoint& b, ParamPoint* mid, double* dist) const {
  const ParamPoint pts[2] = {a, b};
  Chart chart;
  if (!chart_for(pts, 2, &chart)) return false;
  Vec2 qa, qb;
  if (!to_plane(chart, a, &qa) || !to_plane(chart, b, &qb)) return false;
  const double dx = qb.x - qa.x, dy = qb.y - qa.y;
  if (dist) *dist = std::sqrt(dx * dx + dy * dy);
  ParamPoint m;
  if (!from_plane(chart, Vec2{0.5 * (qa.x + qb.x), 0.5 * (qa.y + qb.y)}, &m)) return false;
  if (mid) *mid = m;
  return true;
}

}  // namespace nmsh
