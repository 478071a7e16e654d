// Closest-point propagation: extends a band of exact surface distances over
// a whole grid by carrying each band vertex's closest surface point outward
// (a vector distance transform, after Danielsson, "Euclidean distance
// mapping", 1980, with off-lattice sites as in Mauch's closest point
// transform, swept like Zhao's fast sweeping method, 2005). Each vertex
// ends with the nearest of the points offered by its neighbours, so its
// distance is the exact distance to a real surface point: never below the
// true distance, and equal to it wherever the nearest surface point reaches
// it (almost everywhere).
//
// Used for mesh signed distance beyond the exact band (MeshField::sample),
// where it replaces fast marching: it is faster, parallel, and more
// accurate (no PDE discretisation error).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "runtime/grid.h"

namespace strata {

// A surface point relative to the grid origin.
struct SurfacePoint {
    float x, y, z;
};

struct ClosestPointOptions {
    // Rounds of the four sweeps. One round reaches every vertex from every
    // direction; more catch the odd point lost across medial surfaces.
    int rounds = 1;
};

// values: signed distances, trusted where known[i] != 0. site[i] indexes
// `points` (relative to grid.origin): the closest surface point of known
// vertex i (entries of other vertices are ignored). On return every other
// vertex holds sign * |p - points[site[i]]| with the site and the sign of
// the neighbour it took the point from (so inside and outside stay apart
// where the band separates them). Vertices no point reaches (no known
// vertex at all) hold +inf and site -1. Deterministic: the result is the
// same for any thread count.
void propagate_closest_points(const Grid& grid, std::vector<float>& values, const std::vector<std::uint8_t>& known,
                              std::span<std::int32_t> site, std::span<const SurfacePoint> points,
                              const ClosestPointOptions& options = {});

}  // namespace strata
