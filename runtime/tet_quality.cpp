// Solid angles and the paper's §4.4 quality score.
#include "runtime/tet_quality.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "runtime/model_check.h"

namespace strata {

namespace {

// Solid angle subtended at the origin by the triangle (A, B, C):
// tan(omega / 2) = |A.(B x C)| / (abc + (A.B)c + (A.C)b + (B.C)a).
double corner_solid_angle(const Vec3& A, const Vec3& B, const Vec3& C) {
    double la = length(A), lb = length(B), lc = length(C);
    double num = std::abs(dot(A, cross(B, C)));
    double den = la * lb * lc + dot(A, B) * lc + dot(A, C) * lb + dot(B, C) * la;
    return 2.0 * std::atan2(num, den);  // atan2 keeps the angle right when den < 0 (omega > pi)
}

}  // namespace

void tet_solid_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double out[4]) {
    out[0] = corner_solid_angle(b - a, c - a, d - a);
    out[1] = corner_solid_angle(a - b, c - b, d - b);
    out[2] = corner_solid_angle(a - c, b - c, d - c);
    out[3] = corner_solid_angle(a - d, b - d, c - d);
}

double tet_min_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    // The numerator |A.(B x C)| = 6 |volume| is the same at every corner, so
    // the smallest angle is at the corner with the largest denominator
    // abc + (A.B)c + (A.C)b + (B.C)a: one atan2 instead of four, and the six
    // edge lengths computed once.
    const Vec3 ab = b - a, ac = c - a, ad = d - a, bc = c - b, bd = d - b, cd = d - c;
    const double lab = length(ab), lac = length(ac), lad = length(ad), lbc = length(bc), lbd = length(bd),
                 lcd = length(cd);
    const double num = std::abs(dot(ab, cross(ac, ad)));
    // corner a: edges ab, ac, ad
    const double da = lab * lac * lad + dot(ab, ac) * lad + dot(ab, ad) * lac + dot(ac, ad) * lab;
    // corner b: edges ba, bc, bd
    const double db = lab * lbc * lbd - dot(ab, bc) * lbd - dot(ab, bd) * lbc + dot(bc, bd) * lab;
    // corner c: edges ca, cb, cd
    const double dc = lac * lbc * lcd + dot(ac, bc) * lcd - dot(ac, cd) * lbc - dot(bc, cd) * lac;
    // corner d: edges da, db, dc
    const double dd = lad * lbd * lcd + dot(ad, bd) * lcd + dot(ad, cd) * lbd + dot(bd, cd) * lad;
    return 2.0 * std::atan2(num, std::max(std::max(da, db), std::max(dc, dd)));
}

double quality_shape_term(double min_solid_angle) {
    return 10.0 * std::min(1.0, std::sqrt(std::max(0.0, 2.0 * min_solid_angle)));
}

double quality_volume_term(double volume, double ideal_volume) {
    if (!(ideal_volume > 0)) return 10.0;
    return 10.0 * std::min(1.0, std::sqrt(std::max(0.0, volume / ideal_volume)));
}

double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double ideal_volume, double alpha) {
    double v = signed_volume(a, b, c, d);
    if (!(v > 0)) return 0.0;
    return alpha * quality_shape_term(tet_min_solid_angle(a, b, c, d)) +
           (1.0 - alpha) * quality_volume_term(v, ideal_volume);
}

DihedralRange tet_dihedral_range(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    double ang[6];
    tet_dihedral_angles(a, b, c, d, ang);
    DihedralRange r{INFINITY, -INFINITY};
    for (double x : ang) r.min_deg = std::min(r.min_deg, x), r.max_deg = std::max(r.max_deg, x);
    r.min_deg *= 180.0 / M_PI;
    r.max_deg *= 180.0 / M_PI;
    return r;
}

std::vector<double> model_tet_qualities(const TetModel& m, double desired_count, double alpha) {
    const int32_t nt = m.num_tets();
    std::vector<double> q(nt);
    if (nt == 0) return q;
    // Total volume summed in tet order: the same for any thread count.
    double total = 0;
    for (int32_t t = 0; t < nt; ++t) total += m.tet_volume(t);
    double ideal = total / (desired_count > 0 ? desired_count : nt);
    tbb::parallel_for(int32_t(0), nt, [&](int32_t t) {
        const Tet& k = m.tets[t];
        q[t] = tet_quality(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]], ideal, alpha);
    });
    return q;
}

double lattice_spacing_estimate(const TetModel& m) {
    if (m.lattice_spacing > 0) return m.lattice_spacing;
    if (m.tets.empty()) return 0;
    std::vector<double> v(m.tets.size());
    for (int32_t t = 0; t < m.num_tets(); ++t) v[t] = std::abs(m.tet_volume(t));
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return std::cbrt(6.0 * v[v.size() / 2]);
}

std::size_t count_tets_below_dihedral(const TetModel& m, double deg) {
    std::size_t n = 0;
    for (const Tet& k : m.tets)
        if (tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]).min_deg < deg)
            ++n;
    return n;
}

BadTetSurvey survey_bad_tets(const TetModel& m, double below_deg, double above_deg) {
    BadTetSurvey s;
    // Worst: the smallest minimum angle below the bound, else the largest
    // maximum above it; the first of equals (deterministic).
    auto worse = [&](const DihedralRange& r) {
        if (s.worst < 0) return true;
        const bool low = r.min_deg < below_deg, worst_low = s.worst_min_deg < below_deg;
        if (low != worst_low) return low;
        return low ? r.min_deg < s.worst_min_deg : r.max_deg > s.worst_max_deg;
    };
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        const Tet& k = m.tets[t];
        const DihedralRange r = tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]);
        if (r.min_deg >= below_deg && r.max_deg <= above_deg) continue;
        ++s.count;
        if (worse(r)) {
            s.worst = t;
            s.worst_min_deg = r.min_deg;
            s.worst_max_deg = r.max_deg;
        }
    }
    if (s.worst < 0) return s;
    const Tet& k = m.tets[s.worst];
    s.worst_centroid = (m.positions[k[0]] + m.positions[k[1]] + m.positions[k[2]] + m.positions[k[3]]) / 4.0;
    auto add = [&](int32_t t) {
        const MaterialId id = m.tet_material[t];
        if (id != kNoMaterial) s.materials_at_worst.push_back(id);
    };
    add(s.worst);
    if (static_cast<std::size_t>(s.worst) < m.neighbors.size())
        for (int32_t n : m.neighbors[s.worst]) {
            if (n >= 0) add(n);
            else s.on_boundary = true;
        }
    std::sort(s.materials_at_worst.begin(), s.materials_at_worst.end());
    s.materials_at_worst.erase(std::unique(s.materials_at_worst.begin(), s.materials_at_worst.end()),
                               s.materials_at_worst.end());
    return s;
}

}  // namespace strata
