// Repair of real input files into a manifold, consistently oriented triangle mesh.
//
// Real exports (STL soups, OBJ with seams, 3ds Max / CAD output) carry bowtie vertices,
// edges shared by three or more faces, flipped faces, duplicate and zero-area faces. Each is
// repaired the way a user who wants "the same surface, encodable" expects; each kind is
// counted in RepairCounts and listed by repair_lines() (one line per kind, with a count).
// Steps, in the order they must run (see repair.cpp for why):
//   1. drop faces that name one vertex twice;
//   2. weld exactly equal positions on a seam (boundary vertices) or a zero-length edge;
//   3. drop duplicate faces (same vertex set, either orientation: keep the first);
//   4. cut non-manifold edges into manifold sheets (faces paired around the edge by angle),
//      then give every fan of faces at a vertex its own vertex;
//   5. orient every component consistently (closed ones outward, open ones towards the
//      orientation of most of their area); a non-orientable one is cut along its seam;
//   6. zero-area faces: flip their longest edge, or drop them when no flip is possible;
//   7. drop unreferenced vertices.
// Linear or n log n in the mesh size: flat arrays, sorting and union-find, no per-vertex maps.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

// A face that names one vertex twice.
inline bool repeats_vertex(const Tri& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

// Exact test: corners exactly collinear or coincident (slivers, however thin, are not).
inline bool zero_area(const Mesh& m, const Tri& t) {
  const Vec3 n = cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
  return n.x == 0 && n.y == 0 && n.z == 0;
}

// Net effect of the repair, counted against the input (a weld that a later step undoes
// counts as neither a merge nor a split).
struct RepairCounts {
  size_t repeated_index_faces = 0;      // faces naming one vertex twice, dropped
  size_t merged_vertices = 0;           // input vertices welded into another (exactly equal positions)
  size_t merged_places = 0;             // output vertices that several input vertices were welded into
  size_t kept_apart_vertices = 0;       // coincident vertices left distinct (not on a seam)
  size_t collapsed_faces = 0;           // zero-area faces collapsed by the weld (a zero-length edge)
  size_t duplicate_faces = 0;           // faces with the vertex set of an earlier face, dropped
  size_t reversed_duplicate_faces = 0;  //   of which with the opposite orientation
  size_t cut_edges = 0;                 // input edges of 3+ faces cut into manifold sheets
  size_t split_vertices = 0;            // input vertices given one copy per fan
  size_t added_vertices = 0;            //   copies added
  size_t flipped_faces = 0;             // faces reversed to orient their component
  size_t reoriented_components = 0;     //   components in which faces were reversed
  size_t orientation_cuts = 0;          // edges cut to make a non-orientable surface orientable
  size_t zero_area_flips = 0;           // edges flipped to remove zero-area faces
  size_t zero_area_faces = 0;           // zero-area faces dropped (no flip possible)
  size_t unreferenced_vertices = 0;     // input vertices no face of the result uses

  // Every counter by a stable snake_case name, for --stats JSON.
  std::vector<std::pair<std::string, size_t>> fields() const;
  bool any() const;
};

// One human-readable line per kind with a non-zero count, in repair order.
std::vector<std::string> repair_lines(const RepairCounts& c);

// Cheap scan (no topology): a face naming a vertex twice or of zero area, an unreferenced
// vertex, or two vertices at one position. False means only the topology may need repair.
bool needs_vertex_or_face_repair(const Mesh& m);

// Repairs `mesh` in place. Requires finite coordinates and in-range indices. Returns false,
// with a reason in `why`, only when nothing is left (no face with three distinct corners and
// non-zero area); otherwise the result is manifold and consistently oriented.
bool repair_mesh(Mesh& mesh, RepairCounts& counts, std::string& why);

}  // namespace nmsh
