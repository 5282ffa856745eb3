// Mesh file reading and writing: PLY (ASCII, binary little/big endian), OBJ, OFF, STL
// (ASCII and binary). Polygons are fan-triangulated on read. Writers: binary PLY, OBJ, OFF.
//
// Safe on untrusted input: never throws, never crashes; on failure returns false and sets
// `error` to a one-line message that names the file and the problem
// ("bunny.ply: truncated binary vertex data at vertex 1203 of 35947").
// Reading does not validate topology (see codec/validate.h); it rejects only what
// cannot be read: bad syntax, truncation, out-of-range indices, NaN/Inf coordinates.
#pragma once
#include <string>

#include "common/mesh.h"

namespace nmsh {

enum class MeshFormat { Unknown, Ply, Obj, Off, Stl };

// Format from the file name's extension (case-insensitive).
MeshFormat mesh_format_from_path(const std::string& path);

// Read a mesh; the format is chosen from the extension, or sniffed from content if unknown.
bool read_mesh(const std::string& path, Mesh& out, std::string& error);

// Parse from memory (`name` is used in error messages only).
bool read_mesh_from_memory(const std::string& name, MeshFormat fmt, const void* data, size_t size,
                           Mesh& out, std::string& error);

// Write a mesh: binary little-endian PLY (float32 x y z; double with `double_precision`, or
// when float32 would move a coordinate by more than 1e-6 of the bounding-box diagonal, as
// for a model far from the origin), OBJ or OFF (17 significant digits, lossless for
// doubles), chosen from the extension.
bool write_mesh(const std::string& path, const Mesh& m, std::string& error, bool double_precision = false);
// Whether float32 keeps every coordinate of m within 1e-6 of its bounding-box diagonal.
bool float32_suffices(const Mesh& m);

// Binary PLY with per-vertex RGB colours (for looking at patch layouts and non-normal
// vertices); `rgb` has one entry per vertex.
bool write_colored_ply(const std::string& path, const Mesh& m, const std::vector<std::array<uint8_t, 3>>& rgb,
                       std::string& error);

}  // namespace nmsh
