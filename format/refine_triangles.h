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
// The children of coarse triangles [begin, end) only.
void refine_triangles_range(const TopologyView& coarse, Tri* fine, size_t begin, size_t end);

}  // namespace nmsh
