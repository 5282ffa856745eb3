// The fine triangles of one 1-to-4 refinement without the fine edge structure: what
// the decoder needs for the last level it decodes (no level follows that would use the
// edges). Produces exactly refine_topology's triangles (format/refine.h).
#pragma once
#include <vector>

#include "format/refine.h"

namespace nmsh {

void refine_triangles(const LevelTopology& coarse, std::vector<Tri>* fine);
// The same into 4F triangles the caller sized.
void refine_triangles(const TopologyView& coarse, Tri* fine);

}  // namespace nmsh
