// Least-squares fit of interface vertices to their level sets (see
// interface_fit.h).
#include "runtime/interface_fit.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "runtime/tet_index.h"

namespace strata {
namespace {

using Stars = TetModel::Topology;

// A triangle of v's interface fan: its other two vertices.
struct FanFace {
    int32_t x, y;
};

// v's fan if v lies on one interface only (one pair of materials, or one
// material and the outside), its triangles a closed disk around v: each
// face between two materials through v, taken once (from its lower
// material's side). False otherwise: a junction curve, a corner, a pinch.
bool sheet_fan(const TetModel& m, const Stars& stars, int32_t v, std::vector<FanFace>& fan) {
    fan.clear();
    int64_t label = 0;
    for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t) {
        const Tet& T = m.tets[*t];
        const MaterialId mt = m.tet_material[*t];
        for (int f = 0; f < 4; ++f) {
            if (T[f] == v) continue;  // the face opposite v
            const int32_t n = m.neighbors[*t][f];
            const MaterialId mn = n == kNoNeighbor ? kNoMaterial : m.tet_material[n];
            if (mn == mt || (n != kNoNeighbor && mn < mt)) continue;
            const int64_t l = (static_cast<int64_t>(mt) + 1) << 32 | static_cast<uint32_t>(mn + 1);
            if (label != 0 && l != label) return false;
            label = l;
            const int* F = kTetFaces[f];
            int r = 0;
            while (T[F[r]] != v) ++r;
            fan.push_back({T[F[(r + 1) % 3]], T[F[(r + 2) % 3]]});
        }
    }
    if (fan.size() < 3) return false;
    // a closed disk: each ring vertex begins exactly one face and ends exactly one
    for (const FanFace& a : fan) {
        int begins = 0, ends = 0;
        for (const FanFace& b : fan) begins += b.x == a.x, ends += b.y == a.x;
        if (begins != 1 || ends != 1) return false;
    }
    return true;
}

// Cosines of the smallest and largest dihedral angle over v's tets, with v
// at p; false if one is not positive.
bool star_extremes(const TetModel& m, const Stars& stars, int32_t v, const Vec3& p, double& cos_small,
                   double& cos_large) {
    cos_small = -INFINITY, cos_large = INFINITY;
    for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t) {
        Vec3 q[4];
        for (int i = 0; i < 4; ++i) {
            const int32_t x = m.tets[*t][i];
            q[i] = x == v ? p : m.positions[x];
        }
        // outward face normals (unnormalised), as runtime/smoothing_tet_shape.h
        const Vec3 B = q[1] - q[0], C = q[2] - q[0], D = q[3] - q[0];
        const Vec3 n1 = cross(D, C), n2 = cross(B, D), n3 = cross(C, B), n0 = cross(q[2] - q[1], q[3] - q[1]);
        if (!(-dot(B, n1) > 0)) return false;
        const Vec3* n[4] = {&n0, &n1, &n2, &n3};
        const double inv[4] = {1 / length(n0), 1 / length(n1), 1 / length(n2), 1 / length(n3)};
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j) {
                const double c = -dot(*n[i], *n[j]) * (inv[i] * inv[j]);  // the cosine at the edge the faces share
                cos_small = std::max(cos_small, c), cos_large = std::min(cos_large, c);
            }
    }
    return true;
}

struct Bounds {
    double cos_floor, cos_ceiling;
};

constexpr double kMinAlignment = 0.8;  // cosine: 37 degrees

bool fit_vertex(TetModel& m, const Stars& stars, int32_t v, int32_t level, const LevelResidual& residual,
                const FanFace* fan, std::size_t nfan, const InterfaceFitOptions& o, const Bounds& b) {
    const Vec3 from = m.positions[v];
    Vec3 grad, normal{0, 0, 0};
    double sum = residual(level, from, &grad);
    const double g = length(grad);
    if (!(g > 0) || !std::isfinite(sum)) return false;
    double shortest = INFINITY;
    for (const FanFace* f = fan; f != fan + nfan; ++f) {
        const Vec3 &x = m.positions[f->x], &y = m.positions[f->y];
        sum += residual(level, (from + x + y) / 3.0, nullptr);
        shortest = std::min(shortest, length(x - from));
        normal += cross(x - from, y - from);
    }
    if (!std::isfinite(sum)) return false;
    // The field's gradient must be about the fan's normal (either way): not
    // where the field has a kink or a ridge (a medial axis, a min / max of
    // two fields), where its level set and the gradient part ways.
    if (!(std::abs(dot(grad, normal)) >= kMinAlignment * g * length(normal))) return false;
    const double limit = o.max_step * shortest;
    const double t = std::clamp(-sum / (static_cast<double>(nfan + 1) * g), -limit, limit);
    if (!(std::abs(t) > 1e-9 * shortest)) return false;
    const Vec3 dir = grad / g;
    double was_small = 0, was_large = 0;
    bool have_was = false;
    for (double step : {1.0, 0.5, 0.25}) {
        const Vec3 p = from + dir * (t * step);
        double cs, cl;
        if (!star_extremes(m, stars, v, p, cs, cl)) continue;
        if (!(cs <= b.cos_floor && cl >= b.cos_ceiling)) {
            // outside the bounds: only if no worse than the star was
            if (!have_was) {
                if (!star_extremes(m, stars, v, from, was_small, was_large)) return false;
                have_was = true;
            }
            if (cs > std::max(was_small, b.cos_floor) || cl < std::min(was_large, b.cos_ceiling)) continue;
        }
        m.positions[v] = p;
        return true;
    }
    return false;
}

}  // namespace

InterfaceFitStats fit_interface_vertices(TetModel& m, const std::vector<int32_t>& level_of,
                                         const LevelResidual& residual, const InterfaceFitOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    InterfaceFitStats st;
    const int32_t nv = m.num_vertices();
    if (m.tets.empty() || static_cast<int32_t>(level_of.size()) != nv) return st;
    if (m.neighbors.size() != m.tets.size()) m.rebuild_adjacency();
    const Stars& stars = m.topology();
    // the candidates, found in parallel, and their fans (the tets stay, so
    // the fans do), per block in vertex order
    std::vector<char> candidate(static_cast<std::size_t>(nv), 0);
    constexpr int32_t kBlock = 4096;
    const int32_t nblocks = (nv + kBlock - 1) / kBlock;
    std::vector<std::vector<FanFace>> block_fans(static_cast<std::size_t>(nblocks));
    std::vector<std::vector<uint32_t>> block_starts(static_cast<std::size_t>(nblocks));
    tbb::parallel_for(int32_t(0), nblocks, [&](int32_t b) {
        std::vector<FanFace> fan;
        auto& all = block_fans[b];
        auto& starts = block_starts[b];
        for (int32_t v = b * kBlock, e = std::min(nv, v + kBlock); v < e; ++v) {
            if (level_of[v] < 0 || stars.begin(v) == stars.end(v) || !sheet_fan(m, stars, v, fan)) continue;
            candidate[v] = 1;
            starts.push_back(static_cast<uint32_t>(all.size()));
            all.insert(all.end(), fan.begin(), fan.end());
        }
        starts.push_back(static_cast<uint32_t>(all.size()));
    });
    // candidate v's fan: its block's faces between starts[i] and starts[i + 1]
    std::vector<uint32_t> rank(static_cast<std::size_t>(nv), 0);  // i: v's place among its block's candidates
    tbb::parallel_for(int32_t(0), nblocks, [&](int32_t b) {
        uint32_t i = 0;
        for (int32_t v = b * kBlock, e = std::min(nv, v + kBlock); v < e; ++v)
            if (candidate[v]) rank[v] = i++;
    });
    // greedy colouring: a candidate takes the smallest class no candidate
    // sharing a tet with it has taken yet
    std::vector<int32_t> colour(static_cast<std::size_t>(nv), -1);
    std::vector<std::vector<int32_t>> classes;
    std::vector<uint32_t> used;  // used[c] == v + 1: class c is taken next to v
    for (int32_t v = 0; v < nv; ++v) {
        if (!candidate[v]) continue;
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
    const Bounds b{std::cos(o.floor_deg * M_PI / 180), std::cos(o.ceiling_deg * M_PI / 180)};
    for (const auto& cls : classes)
        st.moved += tbb::parallel_reduce(
            tbb::blocked_range<std::size_t>(0, cls.size(), 128), std::size_t(0),
            [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) {
                    const int32_t v = cls[i];
                    const std::size_t blk = static_cast<std::size_t>(v / kBlock);
                    const FanFace* f = block_fans[blk].data() + block_starts[blk][rank[v]];
                    const std::size_t nf = block_starts[blk][rank[v] + 1] - block_starts[blk][rank[v]];
                    if (fit_vertex(m, stars, v, level_of[v], residual, f, nf, o, b)) ++n;
                }
                return n;
            },
            [](std::size_t a, std::size_t c) { return a + c; });
    if (st.moved) m.invalidate_geometry();  // the spatial grids; the vertex-to-tet index stays valid
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace strata
