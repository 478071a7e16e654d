// Least-squares fit of interface vertices to their level sets (see
// interface_fit.h).
#include "runtime/interface_fit.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "runtime/dihedral_score.h"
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

// Cosines of the smallest and largest dihedral angle over v's tets, their
// vertices at position(x); false if one is not positive.
template <class Position>
bool star_extremes(const TetModel& m, const Stars& stars, int32_t v, Position&& position, double& cos_small,
                   double& cos_large) {
    cos_small = -INFINITY, cos_large = INFINITY;
    for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t) {
        Vec3 q[4];
        for (int i = 0; i < 4; ++i) q[i] = position(m.tets[*t][i]);
        double cmin, cmax;
        if (!(signed_volume(q[0], q[1], q[2], q[3]) > 0) || !dihedral_cosines(q[0], q[1], q[2], q[3], cmin, cmax))
            return false;
        cos_small = std::max(cos_small, cmax), cos_large = std::min(cos_large, cmin);
    }
    return true;
}

struct Bounds {
    double cos_floor, cos_ceiling;
};

constexpr double kMinAlignment = 0.8;  // cosine: 37 degrees

// Where v would go (false: nowhere), from the model as cut.
bool fit_target(const TetModel& m, int32_t v, int32_t level, const LevelResidual& residual, const FanFace* fan,
                std::size_t nfan, const InterfaceFitOptions& o, Vec3& target) {
    const Vec3 from = m.positions[v];
    Vec3 grad, normal{0, 0, 0};
    double H[6];
    const double r = residual(level, from, grad, H);
    const double g = length(grad);
    if (!(g > 0) || !std::isfinite(r)) return false;
    // the residual at each centroid c = v + d: r + grad.d + d.H.d / 2
    double sum = r;
    double shortest = INFINITY;
    for (const FanFace* f = fan; f != fan + nfan; ++f) {
        const Vec3 &x = m.positions[f->x], &y = m.positions[f->y];
        const Vec3 d = (x + y - from * 2.0) / 3.0;
        const double dHd = H[0] * d.x * d.x + H[1] * d.y * d.y + H[2] * d.z * d.z +
                           2 * (H[3] * d.x * d.y + H[4] * d.x * d.z + H[5] * d.y * d.z);
        sum += r + dot(grad, d) + 0.5 * dHd;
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
    target = from + grad * (t / g);
    return true;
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
    // The candidates and their targets, from the model as cut, in parallel
    // over blocks of vertices, listed in vertex order.
    constexpr int32_t kBlock = 1024;
    const int32_t nblocks = (nv + kBlock - 1) / kBlock;
    struct Move {
        int32_t v;
        Vec3 from, to;
    };
    std::vector<std::vector<Move>> block_moves(static_cast<std::size_t>(nblocks));
    std::vector<std::size_t> block_candidates(static_cast<std::size_t>(nblocks), 0);
    tbb::parallel_for(int32_t(0), nblocks, [&](int32_t b) {
        std::vector<FanFace> fan;
        for (int32_t v = b * kBlock, e = std::min(nv, v + kBlock); v < e; ++v) {
            if (level_of[v] < 0 || stars.begin(v) == stars.end(v) || !sheet_fan(m, stars, v, fan)) continue;
            ++block_candidates[b];
            Vec3 to;
            if (fit_target(m, v, level_of[v], residual, fan.data(), fan.size(), o, to))
                block_moves[b].push_back({v, m.positions[v], to});
        }
    });
    std::vector<Move> moves;
    for (int32_t b = 0; b < nblocks; ++b) {
        st.candidates += block_candidates[b];
        moves.insert(moves.end(), block_moves[b].begin(), block_moves[b].end());
        std::vector<Move>().swap(block_moves[b]);
    }
    // All moves at once; then each moved vertex's star is checked as the
    // model stands, and where it fails the vertex takes half its step, then
    // a quarter, then none, and its neighbours that moved are checked again,
    // until every star passes. Each round decides from the positions at its
    // start: the same model for any thread count.
    // moves[index(x)] is x's move, or index(x) < 0 (moves are in vertex
    // order; a search, not an array over every vertex: the lookups are few)
    auto index = [&](int32_t x) -> std::ptrdiff_t {
        const auto it = std::lower_bound(moves.begin(), moves.end(), x, [](const Move& a, int32_t y) { return a.v < y; });
        return it != moves.end() && it->v == x ? it - moves.begin() : -1;
    };
    std::vector<uint8_t> cut(moves.size(), 0);  // 0 full step, 1 half, 2 quarter, 3 none
    auto place = [&](std::size_t i) {
        const Move& mv = moves[i];
        const double f = cut[i] == 0 ? 1.0 : cut[i] == 1 ? 0.5 : cut[i] == 2 ? 0.25 : 0.0;
        m.positions[mv.v] = mv.from + (mv.to - mv.from) * f;
    };
    for (std::size_t i = 0; i < moves.size(); ++i) place(i);
    const Bounds b{std::cos(o.floor_deg * M_PI / 180), std::cos(o.ceiling_deg * M_PI / 180)};
    auto as_cut = [&](int32_t x) {
        const std::ptrdiff_t i = index(x);
        return i >= 0 ? moves[i].from : m.positions[x];
    };
    auto now = [&](int32_t x) -> const Vec3& { return m.positions[x]; };
    std::vector<std::size_t> check(moves.size());
    for (std::size_t i = 0; i < moves.size(); ++i) check[i] = i;
    // Each round measures every tet of the stars it checks once (a tet is
    // in two of them on average): kWithin if it is positive with every
    // dihedral angle within the bounds, kOutside if positive but outside,
    // kBad if not positive; kPending marks the tets to measure. A star of
    // kWithin tets only passes; one with a kBad tet fails; the others are
    // measured as a whole, now and as cut (rare: none on the spheres).
    enum : uint8_t { kUnused = 0, kPending, kWithin, kOutside, kBad };
    std::vector<uint8_t> status(m.tets.size(), kUnused);
    std::vector<char> fails, again(moves.size(), 0);
    while (!check.empty()) {
        fails.assign(check.size(), 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, check.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                const int32_t v = moves[check[k]].v;
                for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t)
                    std::atomic_ref<uint8_t>(status[*t]).store(kPending, std::memory_order_relaxed);
            }
        });
        tbb::parallel_for(tbb::blocked_range<int32_t>(0, m.num_tets(), 4096), [&](const tbb::blocked_range<int32_t>& r) {
            for (int32_t t = r.begin(); t != r.end(); ++t) {
                if (status[t] != kPending) continue;
                const Tet& T = m.tets[t];
                const Vec3 &p0 = m.positions[T[0]], &p1 = m.positions[T[1]], &p2 = m.positions[T[2]],
                           &p3 = m.positions[T[3]];
                double cmin, cmax;
                if (!(signed_volume(p0, p1, p2, p3) > 0) || !dihedral_cosines(p0, p1, p2, p3, cmin, cmax))
                    status[t] = kBad;
                else
                    status[t] = cmax <= b.cos_floor && cmin >= b.cos_ceiling ? kWithin : kOutside;
            }
        });
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, check.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                const int32_t v = moves[check[k]].v;
                uint8_t worst = kWithin;
                for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t) worst = std::max(worst, status[*t]);
                if (worst == kWithin) continue;
                if (worst == kBad) {
                    fails[k] = 1;
                    continue;
                }
                // outside the bounds: only if no worse than the star as cut
                double cs, cl, ws, wl;
                star_extremes(m, stars, v, now, cs, cl);
                fails[k] = !star_extremes(m, stars, v, as_cut, ws, wl) || cs > std::max(ws, b.cos_floor) ||
                           cl < std::min(wl, b.cos_ceiling);
            }
        });
        std::vector<std::size_t> next;
        for (std::size_t k = 0; k < check.size(); ++k) {
            if (!fails[k]) continue;
            const std::size_t i = check[k];
            ++cut[i];
            place(i);
            if (cut[i] < 3) again[i] = 1;
            // the neighbours that moved see a changed star
            const int32_t v = moves[i].v;
            for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t)
                for (int32_t x : m.tets[*t])
                    if (const std::ptrdiff_t j = x != v ? index(x) : -1; j >= 0 && cut[j] < 3) again[j] = 1;
        }
        for (std::size_t i = 0; i < moves.size(); ++i)
            if (again[i]) next.push_back(i), again[i] = 0;
        check.swap(next);
    }
    for (uint8_t c : cut) st.moved += c < 3;
    if (st.moved) m.invalidate_geometry();  // the spatial grids; the vertex-to-tet index stays valid
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
}

}  // namespace strata
