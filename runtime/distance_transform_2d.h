// Exact Euclidean distance transform on a 2D pixel lattice (Felzenszwalb &
// Huttenlocher, "Distance Transforms of Sampled Functions", 2012): the
// lower envelope of parabolas, one pass over rows and one over columns.
#pragma once
#include <cstdint>
#include <vector>

namespace strata {

// Squared distance (in pixels) from every pixel centre to the nearest pixel
// with feature[i] != 0; +inf everywhere if there is none.
std::vector<double> squared_distance_transform(const std::vector<std::uint8_t>& feature, int width, int height);

// Signed distance (in pixels) to the boundary of the region inside[i] != 0,
// negative inside: the boundary is taken halfway between an inside and an
// outside pixel centre, so d = (distance to the other set) - 1/2.
std::vector<double> signed_distance_2d(const std::vector<std::uint8_t>& inside, int width, int height);

}  // namespace strata
