// Looking at a parameterization: the input coloured by base face (one colour per patch),
// written as binary PLY with per-vertex RGB.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "codec/param/parameterization.h"

namespace nmsh {

// A distinct, deterministic colour per base face (golden-ratio hue walk).
std::array<uint8_t, 3> patch_color(uint32_t base_face);


// The input of `param`, each vertex coloured by the base face it maps into.
bool write_patch_ply(const std::string& path, const Parameterization& param, std::string& error);

}  // namespace nmsh
