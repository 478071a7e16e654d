// The smoothing's measure of one tet (odt_smoothing.cpp), in a header of
// its own so that a test can rebuild the smoothing's decisions from the
// same per-tet numbers.
#pragma once
#include <algorithm>
#include <cmath>

#include "runtime/vec3.h"

namespace strata::detail {

// One tet's shape as a move is judged: its radius ratio (as
// tet_radius_ratio in model_check.h, up to rounding), the cosines of its
// smallest and largest dihedral angle from its four face normals, and the
// terms of the ODT point: 6 * volume and 6 * volume * circumcentre (as
// a * 6V - N / 2, N below), with no division. `ok` is false (and the rest
// unset) if the tet is not positively oriented.
// Why this form: it is the smoothing's inner loop. One reciprocal a face
// instead of three divisions to normalise it; the radius ratio
// 3 r_in / r_circ = 36 V^2 / (|N| sum |n_i|) with one division; and a value
// returned, not out-parameters, which may alias and are then stored and
// reloaded at each step (a third of the loop's time, measured).
struct TetShape {
    bool ok = false;
    double rr, cos_small, cos_large, vol6;
    Vec3 odt;
};

inline TetShape tet_shape(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    TetShape s;
    const Vec3 B = b - a, C = c - a, D = d - a;
    const Vec3 n1 = cross(D, C), n2 = cross(B, D), n3 = cross(C, B);  // outward, faces opposite b, c, d
    const double vol6 = -dot(B, n1);                                   // = det(B, C, D)
    if (!(vol6 > 0)) return s;
    const Vec3 n0 = cross(c - b, d - b);  // outward, the face opposite a
    const double l0 = length(n0), l1 = length(n1), l2 = length(n2), l3 = length(n3);
    const Vec3 N = n1 * dot(B, B) + n2 * dot(C, C) + n3 * dot(D, D);  // the circumcentre is a - N / (2 * vol6)
    const double nN = length(N);
    const Vec3* n[4] = {&n0, &n1, &n2, &n3};
    const double inv[4] = {1 / l0, 1 / l1, 1 / l2, 1 / l3};
    double hi = -INFINITY, lo = INFINITY;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const double x = -dot(*n[i], *n[j]) * (inv[i] * inv[j]);  // the cosine at the edge the faces share
            hi = std::max(hi, x), lo = std::min(lo, x);
        }
    s.ok = true;
    s.rr = nN > 0 ? std::min(1.0, 6 * vol6 * vol6 / (nN * (l0 + l1 + l2 + l3))) : 0;
    s.cos_small = hi, s.cos_large = lo, s.vol6 = vol6;
    s.odt = a * vol6 - N * 0.5;
    return s;
}

}  // namespace strata::detail
