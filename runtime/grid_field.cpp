#include "runtime/grid_field.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "runtime/errors.h"

namespace strata {

double trilinear(const Grid& g, const std::vector<float>& v, const Vec3& p) {
    double c[3];
    int i0[3];
    const int dims[3] = {g.nx, g.ny, g.nz};
    for (int d = 0; d < 3; ++d) {
        double u = (p[d] - g.origin[d]) / g.h;
        u = std::clamp(u, 0.0, static_cast<double>(dims[d] - 1));
        int i = std::min(static_cast<int>(std::floor(u)), std::max(dims[d] - 2, 0));
        i0[d] = i;
        c[d] = dims[d] > 1 ? u - i : 0.0;
    }
    auto at = [&](int di, int dj, int dk) {
        int i = std::min(i0[0] + di, g.nx - 1), j = std::min(i0[1] + dj, g.ny - 1), k = std::min(i0[2] + dk, g.nz - 1);
        return static_cast<double>(v[g.index(i, j, k)]);
    };
    double x00 = at(0, 0, 0) * (1 - c[0]) + at(1, 0, 0) * c[0];
    double x10 = at(0, 1, 0) * (1 - c[0]) + at(1, 1, 0) * c[0];
    double x01 = at(0, 0, 1) * (1 - c[0]) + at(1, 0, 1) * c[0];
    double x11 = at(0, 1, 1) * (1 - c[0]) + at(1, 1, 1) * c[0];
    double y0 = x00 * (1 - c[1]) + x10 * c[1];
    double y1 = x01 * (1 - c[1]) + x11 * c[1];
    return y0 * (1 - c[2]) + y1 * c[2];
}

bool same_lattice(const Grid& a, const Grid& b) {
    return a.nx == b.nx && a.ny == b.ny && a.nz == b.nz && a.h == b.h && a.origin == b.origin;
}

GridField::GridField(Grid grid, std::vector<float> values) : GridField(grid, std::move(values), grid.bounds()) {}

GridField::GridField(Grid grid, std::vector<float> values, Box bounds)
    : grid_(grid), values_(std::move(values)), bounds_(bounds) {
    if (values_.size() != grid_.size() || grid_.size() == 0)
        throw RuntimeError(ErrorKind::Internal, "GridField: sample count does not match the lattice");
}

double GridField::eval(const Vec3& p) const {
    double v = trilinear(grid_, values_, p);
    Box b = grid_.bounds();
    Vec3 q = cwise_max(b.lo, cwise_min(b.hi, p));
    double outside = length(p - q);
    if (outside > 0 && v >= 0) v += outside;
    return v;
}

void GridField::sample(const Grid& grid, double band, std::vector<float>& out) const {
    if (same_lattice(grid, grid_)) {
        out = values_;
        return;
    }
    Field::sample(grid, band, out);
}

}  // namespace strata
