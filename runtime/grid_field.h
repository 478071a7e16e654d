// A field stored as samples on a lattice, evaluated by trilinear
// interpolation. Used for fields computed by fast marching (velocity-warped
// fields, from_volume_surface, mesh distances) and for --dump-field.
#pragma once
#include <vector>

#include "runtime/field.h"

namespace strata {

class GridField : public Field {
public:
    // `values` has grid.size() samples. `bounds` is what bounds() reports
    // (the box holding the zero set and the inside); default: the grid's box.
    GridField(Grid grid, std::vector<float> values);
    GridField(Grid grid, std::vector<float> values, Box bounds);

    // Trilinear inside the lattice. Outside it, the value at the nearest
    // lattice point, plus the distance to the lattice box when that value is
    // positive (so far-away points stay outside and grow like a distance).
    double eval(const Vec3& p) const override;
    Box bounds() const override { return bounds_; }
    // Copies the samples when `grid` is this field's own lattice.
    void sample(const Grid& grid, double band, std::vector<float>& out) const override;

    const Grid& grid() const { return grid_; }
    const std::vector<float>& values() const { return values_; }

private:
    Grid grid_;
    std::vector<float> values_;
    Box bounds_;
};

// Trilinear interpolation of `values` (grid.size() samples) at p, clamping p
// to the lattice box. Shared by the grid-backed fields.
double trilinear(const Grid& grid, const std::vector<float>& values, const Vec3& p);

// True when two lattices are the same vertices (origin, spacing, counts).
bool same_lattice(const Grid& a, const Grid& b);

}  // namespace strata
