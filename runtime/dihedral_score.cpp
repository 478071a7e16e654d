// The dihedral-angle score of sliver repair (see dihedral_score.h).
#include "runtime/dihedral_score.h"

#include <algorithm>
#include <cmath>

#include "runtime/tet_model.h"

namespace strata {

namespace {

constexpr double kDeg = 180.0 / M_PI;

// Extreme cosines of the six dihedral angles: the dihedral angle at the edge
// shared by faces i and j is pi minus the angle between their outward
// normals, so cos = -n_i . n_j. False if a face is degenerate.
bool dihedral_cosines(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& cmin, double& cmax) {
    // face normals opposite each vertex (any consistent orientation: the
    // pairwise products do not depend on the sign convention as long as it
    // is the same for all four; use outward for a positive tet)
    Vec3 n[4] = {cross(c - b, d - b), cross(d - a, c - a), cross(b - a, d - a), cross(c - a, b - a)};
    for (Vec3& x : n) {
        const double l = length(x);
        if (!(l > 0)) return false;
        x = x / l;
    }
    cmin = INFINITY, cmax = -INFINITY;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const double cs = -dot(n[i], n[j]);
            cmin = std::min(cmin, cs);
            cmax = std::max(cmax, cs);
        }
    return true;
}

}  // namespace

void tet_dihedral_extremes(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& min_deg,
                           double& max_deg) {
    double cmin, cmax;
    if (!dihedral_cosines(a, b, c, d, cmin, cmax)) {
        min_deg = 0, max_deg = 180;
        return;
    }
    min_deg = std::acos(std::clamp(cmax, -1.0, 1.0)) * kDeg;
    max_deg = std::acos(std::clamp(cmin, -1.0, 1.0)) * kDeg;
}

double DihedralScore::score(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    if (!(signed_volume(a, b, c, d) > 0)) return 0.0;
    double cmin, cmax;
    if (!dihedral_cosines(a, b, c, d, cmin, cmax)) return 0.0;
    return from_extremes(std::acos(std::clamp(cmax, -1.0, 1.0)) * kDeg, std::acos(std::clamp(cmin, -1.0, 1.0)) * kDeg);
}

double DihedralScore::from_extremes(double min_deg, double max_deg) const {
    const double k = below_deg / std::max(1e-9, 180.0 - above_deg);
    return std::max(0.0, std::min(min_deg, k * (180.0 - max_deg)));
}

}  // namespace strata
