// Signs for the vertices outside a closed band, without distances: each
// 6-connected region of unknown vertices takes the sign of the first band
// vertex it touches (regions are bounded by the band, so one sign each).
// Cheaper than fast marching when values beyond the band are not needed.
#pragma once
#include <cstdint>
#include <vector>

#include "runtime/grid.h"

namespace strata {

// values: signed values, trusted where known[i] != 0. Every other vertex is
// set to +magnitude or -magnitude. Deterministic (scan in index order).
void fill_signs_outside_band(const Grid& grid, std::vector<float>& values, const std::vector<std::uint8_t>& known,
                             float magnitude);

}  // namespace strata
