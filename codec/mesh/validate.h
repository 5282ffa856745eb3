// Input validation and safe repair. Every problem is reported as one line naming the
// file ("horse.ply: non-manifold edge (12, 873) shared by 3 faces"); the caller prints it
// and exits non-zero. Repairs are listed so the user knows what was changed.
#pragma once
#include <string>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

struct ValidationOptions {
  bool repair = true;  // remove unreferenced / exactly duplicated vertices, collapse zero-area faces
};

struct ValidationReport {
  std::vector<std::string> repairs;   // one line per repair kind, with counts
  size_t components = 0;              // connected components (by shared vertices)
  size_t boundary_loops = 0;
  int euler_characteristic = 0;       // V - E + F
  int genus = 0;                      // (2C - chi - loops) / 2, summed over components
};

// Validate `mesh` (named `name` in messages); repair what is safe when allowed.
// Returns false with a one-line `error` for: empty mesh, NaN/Inf coordinates,
// out-of-range indices, degenerate faces that cannot be collapsed, duplicate faces,
// non-manifold edges or vertices, inconsistent orientation.
bool validate_mesh(const std::string& name, Mesh& mesh, const ValidationOptions& opt,
                   ValidationReport& report, std::string& error);

// Connected components by shared vertices: component id per vertex, and the count.
size_t connected_components(const Mesh& mesh, std::vector<uint32_t>& vertex_component);

}  // namespace nmsh
