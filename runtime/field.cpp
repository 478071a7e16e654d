#include "runtime/field.h"

#include <tbb/parallel_for.h>

namespace strata {

void Field::sample(const Grid& grid, double /*band*/, std::vector<float>& out) const {
    out.resize(grid.size());
    tbb::parallel_for(0, grid.nz, [&](int k) {
        for (int j = 0; j < grid.ny; ++j)
            for (int i = 0; i < grid.nx; ++i) out[grid.index(i, j, k)] = static_cast<float>(eval(grid.point(i, j, k)));
    });
}

}  // namespace strata
