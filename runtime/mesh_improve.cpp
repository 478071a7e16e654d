// improve_mesh: the paper's §4.4 loop over quality thresholds (see
// mesh_improve.h); the actions live in tet_flips.cpp, edge_collapse.cpp and
// vertex_smooth.cpp, the editable mesh in mesh_work.cpp; and the repair
// tolerance ladder for coarsened adaptive models.
#include "runtime/mesh_improve.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include "runtime/dihedral_score.h"
#include "runtime/mesh_work.h"
#include "runtime/progress.h"
#include "runtime/sliver_repair.h"
#include "runtime/tet_quality.h"

namespace strata {

namespace {

using improve::MeshWork;

double min_quality(const MeshWork& w) {
    double q = INFINITY;
    for (std::size_t t = 0; t < w.tets.size(); ++t)
        if (w.alive[t]) q = std::min(q, w.quality[t]);
    return std::isfinite(q) ? q : 0.0;
}

// Tries the actions on one tet; true if the mesh changed.
bool improve_tet(MeshWork& w, int32_t t, bool collapse, ImproveStats& st) {
    for (int f = 0; f < 4; ++f)
        if (w.try_face_flip(t, f, st)) return true;
    for (int e = 0; e < 6; ++e)
        if (w.try_edge_flip(t, e, st)) return true;
    if (collapse) {
        // every vertex of t onto each of its neighbours, best result first
        struct Candidate {
            double value;
            int32_t v, w;
        };
        std::vector<Candidate> cands;
        const Tet k = w.tets[t];
        for (int32_t v : k)
            for (const auto& [x, value] : w.collapse_candidates(v)) cands.push_back({value, v, x});
        std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
            return a.value != b.value ? a.value > b.value : (a.v != b.v ? a.v < b.v : a.w < b.w);
        });
        int tries = 0;
        for (const Candidate& c : cands) {
            if (++tries > 8) break;
            if (w.try_collapse(c.v, c.w, st)) return true;
        }
    }
    bool changed = false;
    const Tet k = w.tets[t];
    for (int32_t v : k)
        if (w.alive[t] && w.try_smooth(v, st)) changed = true;
    return changed;
}

}  // namespace

ImproveOptions default_repair_options(double h) {
    ImproveOptions o;
    o.progress = false;
    o.repair_below_dihedral_deg = kGoodMinDihedralDeg;
    o.repair_above_dihedral_deg = kGoodMaxDihedralDeg;
    o.length_scale = h;
    return o;
}

double coarsened_repair_tolerance(double min_accuracy, double h) {
    const double fallback = ImproveOptions{}.interface_tolerance;
    if (!(min_accuracy > 0) || !(h > 0)) return fallback;
    return std::clamp(1.5 * min_accuracy / h, fallback, 0.3);
}

namespace {

// The Euler characteristic of every material's boundary and of every
// interface: what the ladder's rungs must keep.
std::map<std::pair<int, int>, long> topology_signature(const TetModel& m) {
    // V - E + F; the edges counted by sorting their keys (a std::set of
    // them was 8 % of a 2 M-tet `strata run`, measured)
    auto euler = [](const SurfaceMesh& s) {
        std::vector<uint64_t> edges;
        edges.reserve(3 * s.triangles.size());
        for (const auto& t : s.triangles)
            for (int e = 0; e < 3; ++e) {
                const auto [a, b] = std::minmax(t[e], t[(e + 1) % 3]);
                edges.push_back((static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b));
            }
        tbb::parallel_sort(edges.begin(), edges.end());
        const auto unique_edges = std::unique(edges.begin(), edges.end()) - edges.begin();
        return static_cast<long>(s.positions.size()) - static_cast<long>(unique_edges) +
               static_cast<long>(s.triangles.size());
    };
    std::map<std::pair<int, int>, long> r;
    for (int k = 0; k < m.materials.size(); ++k) r[{k, -100}] = euler(m.material_boundary(k));
    for (const InterfaceSurface& s : m.interface_surfaces()) r[{s.a, s.b}] = euler(s.mesh);
    return r;
}

// The second pass's counts added to the first's; what is left, the second's.
void add_second_pass(ImproveStats& first, const ImproveStats& second, double tolerance) {
    first.flips_23 += second.flips_23, first.flips_32 += second.flips_32;
    first.flips_22 += second.flips_22, first.flips_44 += second.flips_44;
    first.edge_removals += second.edge_removals;
    first.collapses += second.collapses, first.smooths += second.smooths, first.relabels += second.relabels;
    first.edge_splits += second.edge_splits;
    first.repair_tries += second.repair_tries;
    first.seconds += second.seconds, first.setup_seconds += second.setup_seconds;
    first.write_seconds += second.write_seconds;
    first.bad_after = second.bad_after;
    first.min_quality_after = second.min_quality_after;
    first.min_dihedral_after = second.min_dihedral_after;
    first.max_dihedral_after = second.max_dihedral_after;
    first.tets_after = second.tets_after, first.vertices_after = second.vertices_after;
    first.second_pass_tolerance = tolerance;
}

// The ladder on `model` in place; `original` (the model as it was, for the
// rungs to start from) is needed only where there are rungs.
ImproveStats run_ladder(const TetModel* original, TetModel& model, const ImproveOptions& options, double max_tolerance) {
    const auto start = std::chrono::steady_clock::now();
    const bool ladder = original && max_tolerance > options.interface_tolerance;
    // the compass search is for the rungs and the second pass, the edge
    // split for the second pass (see ImproveOptions)
    ImproveOptions first = options;
    first.repair_compass_search = false;
    first.repair_edge_split = false;
    ImproveStats best = improve_mesh(model, first);
    best.final_interface_tolerance = options.interface_tolerance;
    // seconds: the whole ladder's, rungs not kept included
    auto done = [&] {
        best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        return best;
    };
    if (best.bad_after == 0) return done();
    // A rung is kept only with the first repair's topology: a guard (with
    // more room, relabelling once pinched a foil 0.24 h thick to a point,
    // before tet_relabel.cpp kept boundaries manifold).
    const auto topology = topology_signature(model);
    if (ladder) {
        std::vector<double> rungs;
        for (double t : {0.1, 0.2, 0.3})
            if (t > options.interface_tolerance && t < max_tolerance) rungs.push_back(t);
        rungs.push_back(max_tolerance);
        for (double t : rungs) {
            TetModel trial = *original;
            ImproveOptions o = options;
            o.interface_tolerance = t;
            o.max_interface_tolerance = std::max(options.max_interface_tolerance, t);
            o.repair_edge_split = false;  // the second pass's (see ImproveOptions)
            ImproveStats st = improve_mesh(trial, o);
            st.final_interface_tolerance = t;
            const bool better = st.bad_after < best.bad_after ||
                                (st.bad_after == best.bad_after && st.min_dihedral_after > best.min_dihedral_after);
            if (!better || topology_signature(trial) != topology) continue;
            best = st;
            model = std::move(trial);
            if (best.bad_after == 0) return done();
        }
    }
    // The second pass, for the last few bad tets only: where many are left
    // (features thinner than the lattice, grazing cuts) it mends few of
    // them and costs a whole repair again, its compass search more.
    if (options.repair_second_pass_tolerance > 0 &&
        static_cast<double>(best.bad_after) <= options.repair_second_pass_max_fraction * static_cast<double>(best.tets_after)) {
        TetModel trial = model;
        ImproveOptions o = options;
        o.interface_tolerance = std::min(best.final_interface_tolerance, options.repair_second_pass_tolerance);
        o.max_interface_tolerance = std::max(options.max_interface_tolerance, o.interface_tolerance);
        const ImproveStats st = improve_mesh(trial, o);
        if (st.bad_after < best.bad_after && topology_signature(trial) == topology) {
            add_second_pass(best, st, o.interface_tolerance);
            model = std::move(trial);
        }
    }
    return done();
}

}  // namespace

ImproveStats repair_with_tolerance_ladder(TetModel& model, const ImproveOptions& options, double max_tolerance) {
    if (!(max_tolerance > options.interface_tolerance)) return run_ladder(nullptr, model, options, max_tolerance);
    const TetModel original = model;
    return run_ladder(&original, model, options, max_tolerance);
}

ImproveStats repair_with_tolerance_ladder(const TetModel& input, TetModel& out, const ImproveOptions& options,
                                          double max_tolerance) {
    out = input;
    return run_ladder(&input, out, options, max_tolerance);
}

DihedralScan scan_dihedrals(const TetModel& model, const ImproveOptions& options, bool stop_at_bad) {
    // the model's extremes are the acos of the extreme cosines (acos decreases)
    const BadTetTest test(options.repair_below_dihedral_deg, options.repair_above_dihedral_deg);
    auto degrees = [](double c) { return std::acos(c) * (180 / M_PI); };
    struct Acc {
        std::size_t bad = 0;
        double cmin = INFINITY, cmax = -INFINITY;  // of the largest and of the smallest angle
    };
    // parallel, and order-free (a count, a min and a max): deterministic
    // (stopping early, only whether some tet is bad is)
    std::atomic<bool> found{false};
    const Acc acc = tbb::parallel_reduce(
        tbb::blocked_range<int32_t>(0, model.num_tets(), 4096), Acc{},
        [&](const tbb::blocked_range<int32_t>& r, Acc a) {
            if (stop_at_bad && found.load(std::memory_order_relaxed)) return a;
            for (int32_t t = r.begin(); t != r.end(); ++t) {
                const Tet& k = model.tets[t];
                double cmin, cmax;
                a.bad += test.bad(model.positions[k[0]], model.positions[k[1]], model.positions[k[2]],
                                  model.positions[k[3]], cmin, cmax);
                a.cmin = std::min(a.cmin, cmin);
                a.cmax = std::max(a.cmax, cmax);
            }
            if (stop_at_bad && a.bad) found.store(true, std::memory_order_relaxed);
            return a;
        },
        [](Acc a, const Acc& b) {
            a.bad += b.bad;
            a.cmin = std::min(a.cmin, b.cmin);
            a.cmax = std::max(a.cmax, b.cmax);
            return a;
        });
    DihedralScan s;
    s.bad = acc.bad;
    if (model.tets.empty() || (stop_at_bad && s.bad)) return s;
    s.min_deg = degrees(acc.cmax), s.max_deg = degrees(acc.cmin);
    s.min_score = test.score.from_extremes(s.min_deg, s.max_deg);
    return s;
}

ImproveStats improve_mesh(TetModel& model, const ImproveOptions& options) {
    if (options.repair_below_dihedral_deg > 0) return improve::repair_mesh(model, options);
    const auto start = std::chrono::steady_clock::now();
    ImproveStats st;
    st.tets_before = model.tets.size();
    st.vertices_before = model.positions.size();
    if (model.tets.empty()) {
        st.tets_after = 0;
        return st;
    }
    MeshWork w(model, options);
    st.length_scale = w.h;
    st.min_quality_before = min_quality(w);
    const std::size_t target = options.target_tets;
    if (target > 0) w.collapse_floor = options.simplify_floor;
    auto want_collapse = [&] {
        // quality only: collapses that do not lower the minimum quality are fine
        return target == 0 || static_cast<std::size_t>(w.live_tets) > target;
    };
    std::unique_ptr<Progress> bar;
    if (options.progress) bar = std::make_unique<Progress>("improving mesh", std::size_t(options.max_passes) * 11);
    for (int pass = 0; pass < std::max(1, options.max_passes); ++pass) {
        st.passes = pass + 1;
        std::size_t changes = 0;
        for (int q = 0; q <= 10; ++q) {
            std::vector<std::pair<double, int32_t>> list;
            for (int32_t t = 0; t < static_cast<int32_t>(w.tets.size()); ++t)
                if (w.alive[t] && w.quality[t] <= q) list.push_back({w.quality[t], t});
            std::sort(list.begin(), list.end());
            for (const auto& [qt, t] : list) {
                if (!w.alive[t] || w.quality[t] > q || w.clean(t)) continue;
                if (improve_tet(w, t, want_collapse(), st)) {
                    ++changes;
                } else {
                    w.tried[t] = w.clock;
                }
            }
            if (bar) bar->advance();
        }
        const bool met = target == 0 || static_cast<std::size_t>(w.live_tets) <= target;
        if (target == 0 && changes == 0) break;
        if (target > 0 && met) {
            // one more pass polishes quality without collapsing further
            if (pass + 1 < options.max_passes && changes > 0) continue;
            break;
        }
        if (!met) {
            // Relaxed requirements: every tet is worth trying again. (With
            // the same ones, a tet whose tets around have not changed since
            // every action failed on it fails again, the volume budget's
            // share of refusals aside: later passes skip it. The improvement
            // of the spheres at 30 cells 26 -> 20 s with the same counts;
            // a simplification to half at 20 cells 10 % faster.)
            std::fill(w.tried.begin(), w.tried.end(), 0u);
            w.tol = std::min(w.tol * options.relax_factor, options.max_interface_tolerance);
            w.volume_tol = std::min(w.volume_tol * options.relax_factor, options.max_volume_tolerance);
            if (target > 0)
                w.collapse_floor = std::max(options.min_simplify_floor, w.collapse_floor - options.simplify_floor_step);
        }
    }
    st.target_met = target == 0 || static_cast<std::size_t>(w.live_tets) <= target;
    st.final_interface_tolerance = w.tol;
    st.min_quality_after = min_quality(w);
    const TetModel original = model;
    w.write(model, original);
    st.tets_after = model.tets.size();
    st.vertices_after = model.positions.size();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return st;
}

}  // namespace strata
