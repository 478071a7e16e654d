// Built-in procedural substances (paper §2.2): a layer subdivided into
// distinct materials by a function of position.
#pragma once
#include <cstdint>
#include <vector>

#include "runtime/scene.h"

namespace strata {

// Slabs across `axis`: material index floor((dot(p, axis/|axis|) - offset) / period)
// modulo the number of materials (non-negative for negative indices too).
Substance make_stripes(Vec3 axis, double period, double offset, std::vector<MaterialId> materials);

// materials[0] where noise(p / scale) < threshold, else materials[1]
// (Perlin noise with the given seed, values in about [-1, 1]).
Substance make_noise_threshold(std::vector<MaterialId> materials, double threshold, double scale, std::uint64_t seed);

}  // namespace strata
