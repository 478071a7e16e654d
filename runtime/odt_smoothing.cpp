// ODT smoothing of the vertices on no interface (see odt_smoothing.h).
#include "runtime/odt_smoothing.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "runtime/dihedral_score.h"
#include "runtime/huge_pages.h"
#include "runtime/model_check.h"
#include "runtime/smoothing_tet_shape.h"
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

using detail::TetShape;
using detail::tet_shape;

// Vertex-to-tet incidence: the model's own index (tet ids ascending),
// built already by the mesher's adjacency where repair changed nothing;
// after a repair that wrote the model, built here on first use.
using Stars = TetModel::Topology;

// The shape of v's star from its tets' shapes (`shape_of(t)`, t pointing
// into the star); the outside count only with bounds. With `odt`, also the
// star's ODT point: the volume-weighted mean of its circumcentres (left
// unset if the star is not valid). With `was`, a try's star stops as not
// valid at its first tet worse than one of was's extremes (or with more
// tets outside): better_ratios and better_angles would refuse it anyway.
template <class ShapeOf>
StarShape star_shape(const Stars& stars, int32_t v, const Bounds* bounds, ShapeOf&& shape_of, Vec3* odt = nullptr,
                     double* volume = nullptr, const StarShape* was = nullptr) {
    StarShape s;
    Vec3 sum{0, 0, 0};
    double sum_vol6 = 0;
    for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t) {
        const TetShape& k = shape_of(t);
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
        if (was && (rr < was->min_rr || small > was->cos_smallest || large < was->cos_largest || s.outside > was->outside)) {
            s.valid = false;
            return s;
        }
    }
    if (odt && sum_vol6 > 0) *odt = sum / sum_vol6, *volume = sum_vol6 / 6;
    return s;
}

// Tet t's shape with v at `at` (v need not be one of its vertices).
TetShape shape_with(const TetModel& m, int32_t t, int32_t v, const Vec3& at) {
    Vec3 p[4];
    for (int i = 0; i < 4; ++i) {
        const int32_t x = m.tets[t][i];
        p[i] = x == v ? at : m.positions[x];
    }
    return tet_shape(p[0], p[1], p[2], p[3]);
}

// True if v at `at` makes one of the tets holding `was`'s extremes worse
// than that extreme (then the whole star is worse: the move fails exactly
// as star_shape would fail it, at a fraction of the cost).
bool worsens_an_extreme(const TetModel& m, int32_t v, const Vec3& at, const StarShape& was) {
    for (int e = 0; e < 3; ++e) {
        if (!was.worst[e] || (e > 0 && was.worst[e] == was.worst[0]) || (e == 2 && was.worst[2] == was.worst[1]))
            continue;
        const TetShape k = shape_with(m, *was.worst[e], v, at);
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
// A star with a tet that is not positive stays as it is, and so does one
// whose worst radius ratio is `settled_rr` or more. `shapes` holds
// every star tet's shape as the model stands (tet_shape of its positions,
// so the same values a fresh evaluation gives) and is kept so on a move;
// `scratch` holds a try's shapes until it is accepted.
bool smooth_vertex(TetModel& m, const Stars& stars, int32_t v, const Bounds& bounds, double settled_rr,
                   TetShape* shapes, std::vector<TetShape>& scratch) {
    const Vec3 from = m.positions[v];
    Vec3 target;
    double volume = 0;
    const StarShape was =
        star_shape(stars, v, &bounds, [&](const int32_t* t) -> const TetShape& { return shapes[*t]; }, &target, &volume);
    if (!was.valid || !(volume > 0) || was.min_rr >= settled_rr) return false;
    // In a regular stretch of lattice (no cut next to it) the vertex is its
    // star's ODT point already, up to rounding: nothing to try.
    if (!(length(target - from) > 1e-6 * std::cbrt(volume))) return false;
    const int32_t* first = stars.begin(v);
    scratch.resize(static_cast<std::size_t>(stars.end(v) - first));
    for (double step : {1.0, 0.5, 0.25}) {
        const Vec3 p = from + (target - from) * step;
        if (worsens_an_extreme(m, v, p, was)) continue;
        const StarShape now = star_shape(stars, v, &bounds, [&](const int32_t* t) -> const TetShape& {
            return scratch[t - first] = shape_with(m, *t, v, p);
        }, nullptr, nullptr, &was);
        if (!better_ratios(now, was) || !better_angles(now, was)) continue;
        m.positions[v] = p;
        for (const int32_t* t = first; t != stars.end(v); ++t) shapes[*t] = scratch[t - first];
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

// Raw storage for every tet's shape, advised and prefaulted (fresh pages
// fault slowly on the benchmark machines: huge_pages.h) and written once by
// the pass that fills it: clearing a vector first cost a tenth of the
// smoothing, a constructor loop over fresh pages doubled it (measured).
// TetShape is an aggregate, so operator new's storage holds its objects
// implicitly.
struct ShapeStore {
    TetShape* data = nullptr;
    std::size_t size = 0;
    explicit ShapeStore(std::size_t n) : data(static_cast<TetShape*>(::operator new(n * sizeof(TetShape)))), size(n) {
        advise_huge_pages(data, n * sizeof(TetShape));
        prefault_pages(data, n * sizeof(TetShape));
    }
    ~ShapeStore() { ::operator delete(data); }
    ShapeStore(const ShapeStore&) = delete;
    ShapeStore& operator=(const ShapeStore&) = delete;
};

}  // namespace

struct TetShapeScan::Store : ShapeStore {
    using ShapeStore::ShapeStore;
};

TetShapeScan::TetShapeScan() = default;
TetShapeScan::~TetShapeScan() { delete store_; }
TetShapeScan::TetShapeScan(TetShapeScan&& o) noexcept : store_(o.store_), bad_(o.bad_) { o.store_ = nullptr; }
TetShapeScan& TetShapeScan::operator=(TetShapeScan&& o) noexcept {
    if (this != &o) {
        delete store_;
        store_ = o.store_, bad_ = o.bad_;
        o.store_ = nullptr;
    }
    return *this;
}

TetShapeScan scan_tet_shapes(const TetModel& m, double below_deg, double above_deg) {
    TetShapeScan scan;
    const std::size_t ntets = m.tets.size();
    if (ntets == 0) return scan;
    auto store = std::make_unique<TetShapeScan::Store>(ntets);
    TetShape* const shapes = store->data;
    const BadTetTest test(below_deg, above_deg);
    // A tet clearly inside the bounds by its shape's cosines (computed in
    // another order than dihedral_cosines', so 1e-15 apart at most) and
    // clearly positive (a radius ratio over 1e-6) is not bad by the test;
    // the rest are tested as scan_dihedrals tests them: the same count.
    const double margin = 2 * BadTetTest::kSlack;
    std::atomic<bool> found{false};
    const std::size_t bad = tbb::parallel_reduce(
        tbb::blocked_range<int32_t>(0, m.num_tets(), 4096), std::size_t(0),
        [&](const tbb::blocked_range<int32_t>& r, std::size_t n) {
            if (found.load(std::memory_order_relaxed)) return n;
            for (int32_t t = r.begin(); t != r.end(); ++t) {
                const Tet& T = m.tets[t];
                const Vec3 &a = m.positions[T[0]], &b = m.positions[T[1]], &c = m.positions[T[2]], &d = m.positions[T[3]];
                const TetShape k = shapes[t] = tet_shape(a, b, c, d);
                if (k.ok && k.rr > 1e-6 && k.cos_small < test.cos_below - margin && k.cos_large > test.cos_above + margin)
                    continue;
                double cmin, cmax;
                n += test.bad(a, b, c, d, cmin, cmax);
            }
            if (n) found.store(true, std::memory_order_relaxed);
            return n;
        },
        std::plus<std::size_t>());
    scan.bad_ = bad;
    if (bad == 0) scan.store_ = store.release();
    return scan;
}

namespace {

OdtSmoothingStats smooth(TetModel& m, const OdtSmoothingOptions& options, ShapeStore* scanned);

}  // namespace

OdtSmoothingStats smooth_interior_vertices(TetModel& m, const OdtSmoothingOptions& options) {
    return smooth(m, options, nullptr);
}

OdtSmoothingStats smooth_interior_vertices(TetModel& m, const OdtSmoothingOptions& options, TetShapeScan&& scan) {
    std::unique_ptr<TetShapeScan::Store> store(std::exchange(scan.store_, nullptr));
    if (store && store->size != m.tets.size()) store.reset();  // not this model's
    return smooth(m, options, store.get());
}

namespace {

OdtSmoothingStats smooth(TetModel& m, const OdtSmoothingOptions& options, ShapeStore* scanned) {
    const auto t0 = std::chrono::steady_clock::now();
    OdtSmoothingStats st;
    if (m.neighbors.size() != m.tets.size()) m.rebuild_adjacency();
    if (options.measure_radius_ratio) st.mean_radius_ratio_before = mean_radius_ratio(m);
    const int32_t nv = m.num_vertices();
    // Vertices on a face between two materials or on the boundary stay.
    // Two passes over the tets in parallel, each storing one value only
    // (relaxed atomic stores: the same flags in any order).
    std::vector<char> movable(static_cast<std::size_t>(nv), 0);
    const tbb::blocked_range<int32_t> all_tets(0, m.num_tets(), 8192);
    tbb::parallel_for(all_tets, [&](const tbb::blocked_range<int32_t>& r) {
        for (int32_t t = r.begin(); t != r.end(); ++t)
            for (int32_t x : m.tets[t]) std::atomic_ref<char>(movable[x]).store(1, std::memory_order_relaxed);
    });
    tbb::parallel_for(all_tets, [&](const tbb::blocked_range<int32_t>& r) {
        for (int32_t t = r.begin(); t != r.end(); ++t)
            for (int f = 0; f < 4; ++f) {
                const int32_t n = m.neighbors[t][f];
                if (n != kNoNeighbor && m.tet_material[n] == m.tet_material[t]) continue;
                for (int i = 0; i < 4; ++i)
                    if (i != f) std::atomic_ref<char>(movable[m.tets[t][i]]).store(0, std::memory_order_relaxed);
            }
    });
    const Stars& stars = m.topology();
    for (int32_t v = 0; v < nv; ++v) st.candidates += movable[v] != 0;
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
    // Each tet of a movable vertex's star measured once here (or by the
    // scan), not once for every movable vertex of it at its first try (a
    // third of the work, measured); a move writes its star's new shapes
    // back. The vertices of a class share no tet, so no tet is written while
    // another thread reads it.
    std::unique_ptr<ShapeStore> own;
    if (!scanned) own = std::make_unique<ShapeStore>(m.tets.size());
    TetShape* const shapes = scanned ? scanned->data : own->data;
    if (!scanned)
        tbb::parallel_for(tbb::blocked_range<int32_t>(0, m.num_tets(), 4096), [&](const tbb::blocked_range<int32_t>& r) {
            for (int32_t t = r.begin(); t != r.end(); ++t) {
                const Tet& T = m.tets[t];
                if (movable[T[0]] || movable[T[1]] || movable[T[2]] || movable[T[3]])
                    shapes[t] = tet_shape(m.positions[T[0]], m.positions[T[1]], m.positions[T[2]], m.positions[T[3]]);
                else
                    shapes[t] = TetShape{};  // in no movable vertex's star: never read
            }
        });
    // A vertex whose star is settled already (its worst radius ratio at
    // least options.settled_radius_ratio) or holds a tet that is not
    // positive is left out from the start (no neighbour's move can mend the
    // latter, whose star is not valid either).
    std::vector<char> tryable(static_cast<std::size_t>(nv), 0);
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, nv, 2048), [&](const tbb::blocked_range<int32_t>& r) {
        for (int32_t v = r.begin(); v != r.end(); ++v) {
            if (!movable[v]) continue;
            double worst = INFINITY;
            for (const int32_t* t = stars.begin(v); t != stars.end(v) && worst >= 0; ++t)
                worst = shapes[*t].ok ? std::min(worst, shapes[*t].rr) : -1.0;
            tryable[v] = worst >= 0 && worst < options.settled_radius_ratio;
        }
    });
    // Greedy colouring: a vertex takes the smallest class none of the
    // vertices to try sharing a tet with it has taken yet.
    std::vector<int32_t> colour(static_cast<std::size_t>(nv), -1);
    std::vector<std::vector<int32_t>> classes;
    std::vector<uint32_t> used;  // used[c] == v + 1: class c is taken next to v
    for (int32_t v = 0; v < nv; ++v) {
        if (!tryable[v]) continue;
        for (const int32_t* t = stars.begin(v); t != stars.end(v); ++t)
            for (int32_t x : m.tets[*t])
                if (x != v && colour[x] >= 0) used[colour[x]] = static_cast<uint32_t>(v) + 1;
        int32_t c = 0;
        while (c < static_cast<int32_t>(classes.size()) && used[c] == static_cast<uint32_t>(v) + 1) ++c;
        if (c == static_cast<int32_t>(classes.size())) classes.emplace_back(), used.push_back(0);
        colour[v] = c;
        classes[c].push_back(v);
    }
    tbb::enumerable_thread_specific<std::vector<TetShape>> scratch;
    uint32_t step = 0;
    for (int s = 0; s < options.sweeps; ++s)
        for (const auto& cls : classes) {
            ++step;
            st.moves += tbb::parallel_reduce(
                tbb::blocked_range<std::size_t>(0, cls.size(), 256), std::size_t(0),
                [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
                    std::vector<TetShape>& buf = scratch.local();
                    for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const int32_t v = cls[i];
                        if (!worth_trying(v)) continue;
                        tried_at[v] = step;
                        if (smooth_vertex(m, stars, v, bounds, options.settled_radius_ratio, shapes, buf))
                            moved_at[v] = step, ++n;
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

}  // namespace
}  // namespace strata
