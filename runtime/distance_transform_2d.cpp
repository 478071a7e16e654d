#include "runtime/distance_transform_2d.h"

#include <cmath>
#include <limits>

namespace strata {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// One-dimensional transform of f (n samples, stride apart) in place:
// d(q) = min_p (q - p)^2 + f(p).
void transform_1d(double* f, int n, int stride, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
    d.resize(n);
    v.resize(n);
    z.resize(n + 1);
    int k = -1;
    for (int q = 0; q < n; ++q) {
        const double fq = f[static_cast<std::ptrdiff_t>(q) * stride];
        if (fq == kInf) continue;
        double s = -kInf;
        while (k >= 0) {
            const int p = v[k];
            const double fp = f[static_cast<std::ptrdiff_t>(p) * stride];
            s = ((fq + double(q) * q) - (fp + double(p) * p)) / (2.0 * (q - p));
            if (s > z[k]) break;
            --k;
        }
        ++k;
        v[k] = q;
        z[k] = k == 0 ? -kInf : s;
        z[k + 1] = kInf;
    }
    if (k < 0) return;  // no finite sample: stays +inf
    int j = 0;
    for (int q = 0; q < n; ++q) {
        while (z[j + 1] < q) ++j;
        const int p = v[j];
        d[q] = double(q - p) * (q - p) + f[static_cast<std::ptrdiff_t>(p) * stride];
    }
    for (int q = 0; q < n; ++q) f[static_cast<std::ptrdiff_t>(q) * stride] = d[q];
}

}  // namespace

std::vector<double> squared_distance_transform(const std::vector<std::uint8_t>& feature, int width, int height) {
    std::vector<double> f(feature.size());
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = feature[i] ? 0.0 : kInf;
    std::vector<double> d, z;
    std::vector<int> v;
    for (int x = 0; x < width; ++x) transform_1d(f.data() + x, height, width, d, v, z);
    for (int y = 0; y < height; ++y) transform_1d(f.data() + static_cast<std::size_t>(y) * width, width, 1, d, v, z);
    return f;
}

std::vector<double> signed_distance_2d(const std::vector<std::uint8_t>& inside, int width, int height) {
    std::vector<std::uint8_t> outside(inside.size());
    for (std::size_t i = 0; i < inside.size(); ++i) outside[i] = !inside[i];
    std::vector<double> to_inside = squared_distance_transform(inside, width, height);
    std::vector<double> to_outside = squared_distance_transform(outside, width, height);
    std::vector<double> sd(inside.size());
    for (std::size_t i = 0; i < sd.size(); ++i)
        sd[i] = inside[i] ? -(std::sqrt(to_outside[i]) - 0.5) : std::sqrt(to_inside[i]) - 0.5;
    return sd;
}

}  // namespace strata
