// Input validation and safe repair. Every problem is reported as one line naming the
// file ("horse.ply: non-manifold edge (12, 873) shared by 3 faces"); the caller prints it
// and exits non-zero. Repairs are listed so the user knows what was changed.
#pragma once
#include <string>
#include <vector>

#include "codec/mesh/repair.h"
#include "common/mesh.h"

namespace nmsh {

struct ValidationOptions {
  bool repair = true;  // repair into a manifold, consistently oriented mesh (see repair.h)
};

struct ValidationReport {
  std::vector<std::string> repairs;   // one line per repair kind, with counts
  RepairCounts counts;                // the same, machine-readable (all zero without repair)
  size_t components = 0;              // connected components (by shared vertices)
  size_t boundary_loops = 0;
  int euler_characteristic = 0;       // V - E + F
  int genus = 0;                      // (2C - chi - loops) / 2, summed over components
};

// Validate `mesh` (named `name` in messages) and, when allowed, repair it.
// Returns false with a one-line `error` for: empty mesh (also: nothing left once the
// degenerate faces are gone), NaN/Inf coordinates, out-of-range indices. Without repair
// also for degenerate faces, duplicate faces, non-manifold edges or vertices and
// inconsistent orientation; with repair those are fixed and counted.
bool validate_mesh(const std::string& name, Mesh& mesh, const ValidationOptions& opt,
                   ValidationReport& report, std::string& error);

// Connected components by shared vertices: component id per vertex, and the count.
size_t connected_components(const Mesh& mesh, std::vector<uint32_t>& vertex_component);

}  // namespace nmsh
