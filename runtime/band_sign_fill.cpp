#include "runtime/band_sign_fill.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <deque>

namespace strata {

// Rows along x first (in parallel): a run of unknown vertices that touches
// a band vertex takes that vertex's sign (the run is connected, and the band
// vertex next to it lies on its side of the surface). Rows with no band
// vertex at all are one run each; they take the sign of a neighbouring row
// (j +- 1, k +- 1) at a vertex where that row is signed, breadth first.
void fill_signs_outside_band(const Grid& grid, std::vector<float>& values, const std::vector<std::uint8_t>& known,
                             float magnitude) {
    const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
    const std::size_t rows = static_cast<std::size_t>(ny) * nz;
    // Per row: 0 unresolved (no band vertex), 1 resolved.
    std::vector<std::uint8_t> resolved(rows, 0);
    tbb::parallel_for(std::size_t{0}, rows, [&](std::size_t r) {
        float* v = values.data() + r * nx;
        const std::uint8_t* kn = known.data() + r * nx;
        int first_band = -1;
        for (int i = 0; i < nx; ++i)
            if (kn[i]) {
                first_band = i;
                break;
            }
        if (first_band < 0) return;
        resolved[r] = 1;
        // Left of the first band vertex: its sign.
        const float lead = std::signbit(v[first_band]) ? -magnitude : magnitude;
        for (int i = 0; i < first_band; ++i) v[i] = lead;
        float current = lead;
        for (int i = first_band; i < nx; ++i) {
            if (kn[i]) current = std::signbit(v[i]) ? -magnitude : magnitude;
            else v[i] = current;  // the band vertex on the left bounds this run
        }
    });
    // Rows without band: breadth first from resolved rows, in row order.
    std::deque<std::size_t> queue;
    auto try_resolve = [&](std::size_t r) {
        const int j = static_cast<int>(r % ny), k = static_cast<int>(r / ny);
        const std::size_t nb[4] = {j > 0 ? r - 1 : rows, j + 1 < ny ? r + 1 : rows, k > 0 ? r - ny : rows,
                                   k + 1 < nz ? r + ny : rows};
        for (std::size_t q : nb) {
            if (q == rows || !resolved[q]) continue;
            // The whole row r is one run of unknown vertices next to row q: any
            // vertex of q gives the sign (band or signed unknown alike).
            const float s = std::signbit(values[q * nx]) ? -magnitude : magnitude;
            float* v = values.data() + r * nx;
            for (int i = 0; i < nx; ++i) v[i] = s;
            resolved[r] = 1;
            return true;
        }
        return false;
    };
    for (std::size_t r = 0; r < rows; ++r)
        if (!resolved[r]) queue.push_back(r);
    // Repeated passes in a fixed order keep the result deterministic; each
    // pass resolves at least the rows next to resolved ones.
    bool progress = true;
    while (!queue.empty() && progress) {
        progress = false;
        std::deque<std::size_t> next;
        for (std::size_t r : queue) {
            if (try_resolve(r)) progress = true;
            else next.push_back(r);
        }
        queue.swap(next);
    }
    for (std::size_t r : queue) {  // no band anywhere: outside
        float* v = values.data() + r * nx;
        for (int i = 0; i < nx; ++i) v[i] = magnitude;
    }
}

}  // namespace strata
