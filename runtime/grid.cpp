#include "runtime/grid.h"

#include <algorithm>
#include <cmath>

namespace strata {

Grid Grid::covering(const Box& box, int cells) {
    Vec3 s = box.size();
    double longest = std::max({s.x, s.y, s.z, 1e-12});
    Grid g;
    g.h = longest / std::max(cells, 1);
    auto count = [&](double extent) { return std::max(2, static_cast<int>(std::ceil(extent / g.h - 1e-9)) + 1); };
    g.nx = count(s.x);
    g.ny = count(s.y);
    g.nz = count(s.z);
    // Centre the lattice on the box so rounding slack is split evenly.
    Vec3 span{(g.nx - 1) * g.h, (g.ny - 1) * g.h, (g.nz - 1) * g.h};
    g.origin = box.center() - span * 0.5;
    return g;
}

}  // namespace strata
