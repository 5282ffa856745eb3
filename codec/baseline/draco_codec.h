// Draco, the comparison baseline: nmsh::Mesh -> Draco bytes -> nmsh::Mesh through the
// Draco library the project links (1.5.5), positions only, as draco_encoder does it
// (-qp BITS -cl LEVEL: speed options 10 - LEVEL for both encoding and decoding).
//
// Draco keeps the vertex and face counts but reorders vertices; at coarse quantization
// it leaves zero-area triangles. Positions go through float32 (Draco's attribute type).
// Neither call throws; both return false with a one-line message on failure.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/mesh.h"

namespace nmsh {

struct DracoSettings {
  int quantization_bits = 11;   // position quantization, 1..30 (draco_encoder -qp)
  int compression_level = 7;    // 0..10 (draco_encoder -cl; 7 is its default)
};

// Encodes positions and triangles. *seconds (if given) is the wall time of the Draco
// encode call only, not of copying `mesh` into Draco's structures.
bool draco_encode(const Mesh& mesh, const DracoSettings& settings, std::vector<uint8_t>* out, double* seconds,
                  std::string* error);

// Decodes a Draco mesh buffer into *out (replaced). *seconds (if given) is the wall time of
// the Draco decode call plus the copy into *out (the caller gets an nmsh::Mesh, as from
// decode_nmsh). Fails on bytes that are not a Draco triangle mesh with 3-D positions.
bool draco_decode(const uint8_t* data, size_t size, Mesh* out, double* seconds, std::string* error);

}  // namespace nmsh
