// A uniform lattice of points: origin + spacing h, nx*ny*nz vertices.
// Fields are sampled on it, and the lattice mesher cuts its cubes into tets.
#pragma once
#include <cstddef>
#include <cstdint>

#include "runtime/vec3.h"

namespace strata {

struct Grid {
    Vec3 origin;
    double h = 1.0;
    int nx = 0, ny = 0, nz = 0;  // vertex counts along each axis

    std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
    std::size_t index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * ny + j) * nx + i;
    }
    Vec3 point(int i, int j, int k) const { return origin + Vec3{i * h, j * h, k * h}; }
    Box bounds() const { return {origin, point(nx - 1, ny - 1, nz - 1)}; }

    // The grid covering `box` with `cells` cells along its longest axis
    // (at least 1 cell on every axis).
    static Grid covering(const Box& box, int cells);
};

}  // namespace strata
