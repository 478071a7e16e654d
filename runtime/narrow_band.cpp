#include "runtime/narrow_band.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace strata {

void band_from_crossings(const Grid& g, const std::vector<std::uint8_t>& inside,
                         const std::function<double(std::size_t, std::size_t)>& fraction,
                         const std::vector<float>* phi, std::vector<float>& values, std::vector<std::uint8_t>& known) {
    values.assign(g.size(), 0.f);
    known.assign(g.size(), 0);
    const std::ptrdiff_t stride[3] = {1, g.nx, static_cast<std::ptrdiff_t>(g.nx) * g.ny};
    const int dims[3] = {g.nx, g.ny, g.nz};
    // Each vertex is written only by its own iteration: deterministic for any thread count.
    tbb::parallel_for(0, g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const int c[3] = {i, j, k};
                const std::size_t u = g.index(i, j, k);
                const bool in_u = inside[u] != 0;
                double theta[3];
                bool any = false;
                for (int d = 0; d < 3; ++d) {
                    theta[d] = std::numeric_limits<double>::infinity();
                    for (int dir = -1; dir <= 1; dir += 2) {
                        int cn = c[d] + dir;
                        if (cn < 0 || cn >= dims[d]) continue;
                        std::size_t w = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + dir * stride[d]);
                        if ((inside[w] != 0) == in_u) continue;
                        double t = std::clamp(fraction(u, w), 0.0, 1.0);
                        theta[d] = std::min(theta[d], t * g.h);
                        any = true;
                    }
                }
                if (!any) continue;
                double inv2 = 0, nearest = std::numeric_limits<double>::infinity();
                bool zero = false;
                for (int d = 0; d < 3; ++d) {
                    if (!std::isfinite(theta[d])) continue;
                    nearest = std::min(nearest, theta[d]);
                    if (theta[d] <= 0) zero = true;
                    else inv2 += 1.0 / (theta[d] * theta[d]);
                }
                double dist = zero ? 0.0 : 1.0 / std::sqrt(inv2);
                if (phi && !zero) {
                    // Central (one-sided at the border) differences of phi.
                    double g2 = 0;
                    for (int d = 0; d < 3; ++d) {
                        int lo = std::max(c[d] - 1, 0), hi = std::min(c[d] + 1, dims[d] - 1);
                        if (lo == hi) continue;
                        std::size_t ul = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + (lo - c[d]) * stride[d]);
                        std::size_t uh = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + (hi - c[d]) * stride[d]);
                        double gd = ((*phi)[uh] - (*phi)[ul]) / ((hi - lo) * g.h);
                        g2 += gd * gd;
                    }
                    double gl = std::sqrt(g2);
                    if (gl > 1e-12) dist = std::min(std::fabs((*phi)[u]) / gl, nearest);
                }
                values[u] = static_cast<float>(in_u ? -dist : dist);
                known[u] = 1;
            }
    });
}

void band_from_samples(const Grid& g, const std::vector<float>& phi, std::vector<float>& values,
                       std::vector<std::uint8_t>& known) {
    std::vector<std::uint8_t> inside(g.size());
    for (std::size_t i = 0; i < g.size(); ++i) inside[i] = phi[i] <= 0 ? 1 : 0;
    auto fraction = [&](std::size_t u, std::size_t w) {
        double a = phi[u], b = phi[w];
        return a == b ? 0.5 : a / (a - b);
    };
    band_from_crossings(g, inside, fraction, &phi, values, known);
}

}  // namespace strata
