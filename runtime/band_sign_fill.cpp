#include "runtime/band_sign_fill.h"

#include <cmath>

namespace strata {

void fill_signs_outside_band(const Grid& grid, std::vector<float>& values, const std::vector<std::uint8_t>& known,
                             float magnitude) {
    const std::size_t n = grid.size();
    std::vector<std::uint8_t> seen(n, 0);
    std::vector<std::size_t> region;
    const std::size_t sx = 1, sy = static_cast<std::size_t>(grid.nx), sz = sy * grid.ny;
    for (std::size_t start = 0; start < n; ++start) {
        if (known[start] || seen[start]) continue;
        region.clear();
        region.push_back(start);
        seen[start] = 1;
        int sign = 0;
        for (std::size_t q = 0; q < region.size(); ++q) {
            const std::size_t v = region[q];
            const std::size_t k = v / sz, j = (v - k * sz) / sy, i = v - k * sz - j * sy;
            auto visit = [&](std::size_t w) {
                if (known[w]) {
                    if (sign == 0) sign = std::signbit(values[w]) ? -1 : 1;
                } else if (!seen[w]) {
                    seen[w] = 1;
                    region.push_back(w);
                }
            };
            if (i > 0) visit(v - sx);
            if (i + 1 < static_cast<std::size_t>(grid.nx)) visit(v + sx);
            if (j > 0) visit(v - sy);
            if (j + 1 < static_cast<std::size_t>(grid.ny)) visit(v + sy);
            if (k > 0) visit(v - sz);
            if (k + 1 < static_cast<std::size_t>(grid.nz)) visit(v + sz);
        }
        const float value = sign < 0 ? -magnitude : magnitude;
        for (std::size_t v : region) values[v] = value;
    }
}

}  // namespace strata
