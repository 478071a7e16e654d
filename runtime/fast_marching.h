// Fast marching (Sethian 1999) on a uniform grid: solves |grad T| = 1/F
// outward from a band of known values, keeping each value's sign.
// Used for mesh signed distance (paper §4.2), velocity-warped fields
// (§2.4, Figure 3) and re-distancing (from_volume_surface).
#pragma once
#include <cstdint>
#include <vector>

#include "runtime/grid.h"

namespace strata {

struct FastMarchingOptions {
    // Stop once |T| exceeds this (values beyond are set to +-limit with the right sign).
    double limit = 1e30;
    // Per-vertex speed F > 0 (size grid.size()), or null for F = 1 (plain distance).
    const std::vector<float>* speed = nullptr;
};

// values: signed values, trusted where known[i] != 0 (the initial band).
// On return every vertex holds a signed arrival time; the sign of an unknown
// vertex comes from the known neighbour it was reached from, so the band
// must separate inside from outside (a closed band around the zero set).
void fast_march(const Grid& grid, std::vector<float>& values, std::vector<std::uint8_t>& known,
                const FastMarchingOptions& options = {});

}  // namespace strata
