// The dihedral-angle score of sliver repair (improve_mesh's repair mode,
// runtime/sliver_repair.h), in degrees:
//
//   score(t) = min( min dihedral(t),  k * (180 - max dihedral(t)) ),
//   k = below / (180 - above)
//
// so score(t) >= below exactly when every dihedral angle of t lies in
// [below, above] (with the defaults 12 and 162: k = 12 / 18). It is one
// number for both goals of a simulation mesh (no small angle: stiffness
// matrix conditioning; no large angle: interpolation error, Shewchuk, "What
// is a good linear finite element?", 2002), which a max-min optimisation
// (flips, smoothing) can raise directly. Slivers, caps, needles and wedges
// all score near 0. A tet with non-positive volume scores 0.
#pragma once
#include "runtime/vec3.h"

namespace strata {

struct DihedralScore {
    double below_deg = 12, above_deg = 162;
    double score(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) const;
    // The same from a positive tet's extreme dihedral angles.
    double from_extremes(double min_deg, double max_deg) const;
};

// The repair's test of one tet (scan_dihedrals counts by it): bad if it is
// not positive, or if one of its dihedral angles lies outside
// [below_deg, above_deg]. Decided on the cosines of its extreme angles
// against the bounds' cosines; only within `kSlack` of a bound by the
// score's two acos (exactly as DihedralScore::from_extremes decides: the
// same count, a third of the time).
struct BadTetTest {
    static constexpr double kSlack = 1e-9;  // in cosine; rounding is 1e-16
    DihedralScore score;
    double cos_below, cos_above;
    BadTetTest(double below_deg, double above_deg);
    // cmin / cmax: the cosines of the largest and smallest angle, clamped
    // (-1 and 1 for a degenerate face).
    bool bad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& cmin, double& cmax) const;
};

// The extreme cosines -n_i . n_j of a tet's six dihedral angles, from its
// unit face normals: cmax is the smallest angle's, cmin the largest's (not
// clamped to [-1, 1]); false if a face is degenerate.
bool dihedral_cosines(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& cmin, double& cmax);

// Smallest and largest dihedral angle of a tet (degrees) from the cosines
// -n_i . n_j of its unit face normals; {0, 180} for a tet with a degenerate face.
void tet_dihedral_extremes(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double& min_deg,
                           double& max_deg);

}  // namespace strata
