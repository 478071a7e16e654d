// The dihedral-angle score of sliver repair (see dihedral_score.h).
#include "runtime/dihedral_score.h"

#include <algorithm>
#include <cmath>

#include "runtime/tet_model.h"

namespace strata {

namespace {

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

bool dihedral_cosines(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& cmin, double& cmax) {
    // face normals opposite each vertex (any consistent orientation: the
    // pairwise products do not depend on the sign convention as long as it
    // is the same for all four; use outward for a positive tet)
    Vec3 n[4] = {cross(c - b, d - b), cross(d - a, c - a), cross(b - a, d - a), cross(c - a, b - a)};
    for (Vec3& x : n) {
        const double l = length(x);
        if (!(l > 0)) return false;
        x = x * (1.0 / l);
    }
    // locals, not the out-parameters: those may alias, and would be stored and reloaded at each step
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const double cs = -dot(n[i], n[j]);
            lo = std::min(lo, cs);
            hi = std::max(hi, cs);
        }
    cmin = lo, cmax = hi;
    return true;
}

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

// acos to within 6.8e-5 radians (Abramowitz & Stegun 4.4.45), to tell
// which of the score's two terms is the smaller one before paying for an
// exact acos of that one only.
double rough_acos(double x) {
    const double ax = std::min(1.0, std::abs(x));
    const double r = std::sqrt(1.0 - ax) * (1.5707288 + ax * (-0.2121144 + ax * (0.0742610 - 0.0187293 * ax)));
    return x >= 0 ? r : M_PI - r;
}

double DihedralScore::score(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const {
    if (!(signed_volume(a, b, c, d) > 0)) return 0.0;
    double cmin, cmax;
    if (!dihedral_cosines(a, b, c, d, cmin, cmax)) return 0.0;
    cmin = std::clamp(cmin, -1.0, 1.0);
    cmax = std::clamp(cmax, -1.0, 1.0);
    // the same value as from_extremes(acos(cmax), acos(cmin)), exactly:
    // the rough terms only pick which exact one is needed when they are far apart
    const double k = below_deg / std::max(1e-9, 180.0 - above_deg);
    const double small = rough_acos(cmax), large = k * (M_PI - rough_acos(cmin));
    const double margin = 1e-4 * (1 + k);
    if (small + margin < large) return std::max(0.0, std::acos(cmax) * kDeg);
    if (large + margin < small) return std::max(0.0, k * (180.0 - std::acos(cmin) * kDeg));
    return from_extremes(std::acos(cmax) * kDeg, std::acos(cmin) * kDeg);
}

BadTetTest::BadTetTest(double below_deg, double above_deg)
    : score{below_deg, above_deg},
      cos_below(std::cos(below_deg * M_PI / 180)),
      cos_above(std::cos(above_deg * M_PI / 180)) {}

bool BadTetTest::bad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& cmin, double& cmax) const {
    cmin = -1, cmax = 1;  // a degenerate face: 180 and 0 degrees
    if (dihedral_cosines(a, b, c, d, cmin, cmax)) cmin = std::clamp(cmin, -1.0, 1.0), cmax = std::clamp(cmax, -1.0, 1.0);
    if (!(signed_volume(a, b, c, d) > 0)) return true;
    if (cmax > cos_below + kSlack || cmin < cos_above - kSlack) return true;
    if (cmax >= cos_below - kSlack || cmin <= cos_above + kSlack)
        return score.from_extremes(std::acos(cmax) * kDeg, std::acos(cmin) * kDeg) < score.below_deg;
    return false;
}

double DihedralScore::from_extremes(double min_deg, double max_deg) const {
    const double k = below_deg / std::max(1e-9, 180.0 - above_deg);
    return std::max(0.0, std::min(min_deg, k * (180.0 - max_deg)));
}

}  // namespace strata
