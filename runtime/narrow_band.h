// The initial band for fast marching, from where an interface crosses the
// lattice edges: each vertex with a neighbour on the other side gets its
// signed distance to the interface, estimated from the crossing points.
// Shared by velocity-warped fields and re-distancing (from_volume_surface).
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/grid.h"

namespace strata {

// inside[i] != 0 for vertices inside the interface. For every lattice edge
// u-w whose ends differ, fraction(u, w) gives where the interface crosses it,
// as a fraction in [0, 1] of the way from u to w. Each vertex with such an
// edge gets the distance to the plane through its nearest crossing along each
// axis, 1 / sqrt(sum_d 1/theta_d^2) (exact for a planar interface); if `phi`
// is given (a signed field whose zero set is the interface), the estimate
// |phi| / |grad phi| (exact for a distance field), capped by the nearest
// crossing, is used instead. Values are negative
// inside; known[i] = 1 for the band vertices, 0 elsewhere (value 0 there).
void band_from_crossings(const Grid& grid, const std::vector<std::uint8_t>& inside,
                         const std::function<double(std::size_t u, std::size_t w)>& fraction,
                         const std::vector<float>* phi, std::vector<float>& values, std::vector<std::uint8_t>& known);

// The same for the zero set of sampled values phi (inside: phi <= 0), with
// the linear crossing of each edge.
void band_from_samples(const Grid& grid, const std::vector<float>& phi, std::vector<float>& values,
                       std::vector<std::uint8_t>& known);

}  // namespace strata
