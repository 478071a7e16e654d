// ODT smoothing of the vertices on no interface (see odt_smoothing.h).
#include "runtime/odt_smoothing.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <vector>

#include "runtime/model_check.h"
#include "runtime/tet_index.h"

namespace strata {
namespace {

// What a move is judged by, over one vertex's tets. Dihedral angles as
// cosines (the same order reversed; no acos in the inner loop).
struct StarShape {
    bool valid = true;  // every tet positively oriented
    double cos_smallest = -INFINITY, cos_largest = INFINITY;  // of the smallest and the largest dihedral angle
    double min_rr = INFINITY, sum_rr = 0;
    int outside = 0;  // tets with a dihedral angle outside the bounds
    // the tets (their tets in the star) that hold the three extremes
    const int32_t* worst[3] = {nullptr, nullptr, nullptr};
};

struct Bounds {
    double cos_below, cos_above;  // cosines of the bounds: outside if cos > cos_below or cos < cos_above
};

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

TetShape tet_shape(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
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

// Vertex-to-tet incidence: the model's own index (tet ids ascending),
// built already by the mesher's adjacency where repair changed nothing;
// after a repair that wrote the model, built here on first use.
using Stars = TetModel::Topology;

// The shape of v's star with v at `at`; the outside count only with bounds.
// With `odt`, also the star's ODT point: the volume-weighted mean of its
// circumcentres (left unset if the star is not valid).
StarShape star_shape(const TetModel& m, const Stars& stars, int32_t v, const Vec3& at, const Bounds* bounds,
                     Vec3* odt = nullptr, double* volume = nullptr) {
    StarShape s;
    Vec3 sum{0, 0, 0};
    double sum_vol6 = 0;
    for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t) {
        Vec3 p[4];
        for (int i = 0; i < 4; ++i) {
            const int32_t x = m.tets[*t][i];
            p[i] = x == v ? at : m.positions[x];
        }
        const TetShape k = tet_shape(p[0], p[1], p[2], p[3]);
        if (!k.ok) {
            s.valid = false;
            return s;
        }
        const double rr = k.rr, small = k.cos_small, large = k.cos_large;
        sum_vol6 += k.vol6;
        sum = sum + k.odt;
        if (rr < s.min_rr) s.min_rr = rr, s.worst[0] = t;
        if (small > s.cos_smallest) s.cos_smallest = small, s.worst[1] = t;
        if (large < s.cos_largest) s.cos_largest = large, s.worst[2] = t;
        s.sum_rr += rr;
        if (bounds) s.outside += small > bounds->cos_below || large < bounds->cos_above;
    }
    if (odt && sum_vol6 > 0) *odt = sum / sum_vol6, *volume = sum_vol6 / 6;
    return s;
}

// True if v at `at` makes one of the tets holding `was`'s extremes worse
// than that extreme (then the whole star is worse: the move fails exactly
// as star_shape would fail it, at a fraction of the cost).
bool worsens_an_extreme(const TetModel& m, int32_t v, const Vec3& at, const StarShape& was) {
    for (int e = 0; e < 3; ++e) {
        if (!was.worst[e] || (e > 0 && was.worst[e] == was.worst[0]) || (e == 2 && was.worst[2] == was.worst[1]))
            continue;
        Vec3 p[4];
        for (int i = 0; i < 4; ++i) {
            const int32_t x = m.tets[*was.worst[e]][i];
            p[i] = x == v ? at : m.positions[x];
        }
        const TetShape k = tet_shape(p[0], p[1], p[2], p[3]);
        if (!k.ok || k.rr < was.min_rr || k.cos_small > was.cos_smallest || k.cos_large < was.cos_largest) return true;
    }
    return false;
}

bool better_ratios(const StarShape& now, const StarShape& was) {
    return now.valid && now.min_rr >= was.min_rr && now.sum_rr > was.sum_rr + 1e-12 * (1 + was.sum_rr);
}
bool better_angles(const StarShape& now, const StarShape& was) {
    return now.cos_smallest <= was.cos_smallest && now.cos_largest >= was.cos_largest && now.outside <= was.outside;
}

// Tries the ODT position of v (full, half and quarter step); true if moved.
// A star with a tet that is not positive stays as it is.
bool smooth_vertex(TetModel& m, const Stars& stars, int32_t v, const Bounds& bounds) {
    const Vec3 from = m.positions[v];
    Vec3 target;
    double volume = 0;
    const StarShape was = star_shape(m, stars, v, from, &bounds, &target, &volume);
    if (!was.valid || !(volume > 0)) return false;
    // In a regular stretch of lattice (no cut next to it) the vertex is its
    // star's ODT point already, up to rounding: nothing to try.
    if (!(length(target - from) > 1e-6 * std::cbrt(volume))) return false;
    for (double step : {1.0, 0.5, 0.25}) {
        const Vec3 p = from + (target - from) * step;
        if (worsens_an_extreme(m, v, p, was)) continue;
        const StarShape now = star_shape(m, stars, v, p, &bounds);
        if (!better_ratios(now, was) || !better_angles(now, was)) continue;
        m.positions[v] = p;
        return true;
    }
    return false;
}

double mean_radius_ratio(const TetModel& m) {
    if (m.tets.empty()) return 0;
    // deterministic: the same sum for any thread count
    const double sum = tbb::parallel_deterministic_reduce(
        tbb::blocked_range<int32_t>(0, m.num_tets(), 4096), 0.0,
        [&](const tbb::blocked_range<int32_t>& r, double acc) {
            for (int32_t t = r.begin(); t != r.end(); ++t) {
                const Tet& T = m.tets[t];
                acc += tet_radius_ratio(m.positions[T[0]], m.positions[T[1]], m.positions[T[2]], m.positions[T[3]]);
            }
            return acc;
        },
        std::plus<double>());
    return sum / m.num_tets();
}

}  // namespace

OdtSmoothingStats smooth_interior_vertices(TetModel& m, const OdtSmoothingOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    OdtSmoothingStats st;
    if (m.neighbors.size() != m.tets.size()) m.rebuild_adjacency();
    if (options.measure_radius_ratio) st.mean_radius_ratio_before = mean_radius_ratio(m);
    const int32_t nv = m.num_vertices();
    // Vertices on a face between two materials or on the boundary stay.
    std::vector<char> movable(static_cast<std::size_t>(nv), 0);
    for (const Tet& t : m.tets)
        for (int32_t x : t) movable[x] = 1;
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) {
            const int32_t n = m.neighbors[t][f];
            if (n != kNoNeighbor && m.tet_material[n] == m.tet_material[t]) continue;
            for (int i = 0; i < 4; ++i)
                if (i != f) movable[m.tets[t][i]] = 0;
        }
    const Stars& stars = m.topology();
    // Greedy colouring: a vertex takes the smallest class none of the
    // movable vertices sharing a tet with it has taken yet.
    std::vector<int32_t> colour(static_cast<std::size_t>(nv), -1);
    std::vector<std::vector<int32_t>> classes;
    std::vector<uint32_t> used;  // used[c] == v + 1: class c is taken next to v
    for (int32_t v = 0; v < nv; ++v) {
        if (!movable[v]) continue;
        ++st.candidates;
        for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t)
            for (int32_t x : m.tets[*t])
                if (x != v && colour[x] >= 0) used[colour[x]] = static_cast<uint32_t>(v) + 1;
        int32_t c = 0;
        while (c < static_cast<int32_t>(classes.size()) && used[c] == static_cast<uint32_t>(v) + 1) ++c;
        if (c == static_cast<int32_t>(classes.size())) classes.emplace_back(), used.push_back(0);
        colour[v] = c;
        classes[c].push_back(v);
    }
    // A vertex is tried again only if some vertex of its star (itself
    // included) moved since its last try: moved_at / tried_at hold the step
    // (sweep * classes + class, from 1) of the last move / try. Classes run
    // one after another, so the stamps read are final: deterministic.
    std::vector<uint32_t> moved_at(static_cast<std::size_t>(nv), 0), tried_at(static_cast<std::size_t>(nv), 0);
    auto worth_trying = [&](int32_t v) {
        if (tried_at[v] == 0) return true;
        for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t)
            for (int32_t x : m.tets[*t])
                if (moved_at[x] > tried_at[v]) return true;
        return false;
    };
    const Bounds bounds{std::cos(options.below_deg * M_PI / 180), std::cos(options.above_deg * M_PI / 180)};
    uint32_t step = 0;
    for (int s = 0; s < options.sweeps; ++s)
        for (const auto& cls : classes) {
            ++step;
            st.moves += tbb::parallel_reduce(
                tbb::blocked_range<std::size_t>(0, cls.size(), 256), std::size_t(0),
                [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
                    for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const int32_t v = cls[i];
                        if (!worth_trying(v)) continue;
                        tried_at[v] = step;
                        if (smooth_vertex(m, stars, v, bounds)) moved_at[v] = step, ++n;
                    }
                    return n;
                },
                std::plus<std::size_t>());
        }
    if (st.moves) m.invalidate_geometry();  // the spatial grids; the vertex-to-tet index stays valid
    if (options.measure_radius_ratio) st.mean_radius_ratio_after = mean_radius_ratio(m);
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace strata
