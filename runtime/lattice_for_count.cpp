// The adaptive lattice's accuracy chosen for a tet count (lattice_for_count.h).
#include "runtime/lattice_for_count.h"

#include <cmath>
#include <memory>
#include <utility>

#include "runtime/progress.h"

namespace strata {

namespace {

// Does some layer or material hold an interface to an accuracy of its own?
// (Then the user chose where to coarsen, and the lattice is theirs.)
bool accuracy_set(const SampledScene& scene, const MaterialTable& materials, const LatticeOptions& options) {
    if (options.adaptive_accuracy > 0) return true;
    for (const SampledVolume& v : scene.volumes)
        for (const LayerRange& r : v.ranges)
            if (r.accuracy >= 0) return true;
    for (int m = 0; m < materials.size(); ++m)
        if (materials[m].accuracy >= 0) return true;
    return false;
}

}  // namespace

TetModel mesh_lattice_for_count(const SampledScene& scene, const MaterialTable& materials, const LatticeOptions& options,
                                std::size_t target, LatticeStats* stats, CountSearch* search) {
    CountSearch local;
    CountSearch& cs = search ? *search : local;
    cs = CountSearch{};
    LatticeStats best_stats;
    TetModel best = mesh_lattice(scene, materials, options, &best_stats);
    cs.lattices = 1;
    cs.first_tets = best.tets.size();
    auto done = [&]() {
        if (stats) *stats = best_stats;
        return std::move(best);
    };
    if (!options.adaptive || target == 0 || accuracy_set(scene, materials, options) ||
        static_cast<double>(best.tets.size()) <= kCountSlack * static_cast<double>(target))
        return done();

    const double h = scene.grid.h;
    std::unique_ptr<Progress> bar;  // up to 11 more lattices: a few seconds on large models
    if (options.progress) bar = std::make_unique<Progress>("choosing the accuracy for the tet count", 11);
    // Every lattice tried with at least `target` tets and fewer than the best
    // so far becomes the best: the coarsest that still leaves the loop
    // something to simplify (below the target it could only improve).
    auto close_enough = [&] { return static_cast<double>(best.tets.size()) <= kCountSlack * static_cast<double>(target); };
    auto trial = [&](double a) {
        LatticeOptions o = options;
        o.adaptive_accuracy = a * h;
        o.progress = false;
        LatticeStats st;
        TetModel m = mesh_lattice(scene, materials, o, &st);
        ++cs.lattices;
        if (bar) bar->advance();
        const std::size_t n = m.tets.size();
        if (n >= target && n < best.tets.size()) best = std::move(m), best_stats = st, cs.accuracy = o.adaptive_accuracy;
        return n;
    };
    // bracket: fine (>= target tets) .. coarse (< target), by factors of 4
    double fine = 0, coarse = 0;
    for (double a = 0.1; a <= 6.4 + 1e-9 && !close_enough(); a *= 4) {
        if (trial(a) >= target) {
            fine = a;
        } else {
            coarse = a;
            break;
        }
    }
    // bisection in log a (from a quarter of the first trial below it)
    for (int i = 0; coarse > 0 && i < 8 && cs.lattices < 12 && !close_enough(); ++i) {
        const double mid = fine > 0 ? std::sqrt(fine * coarse) : coarse / 4;
        if (trial(mid) >= target) fine = mid;
        else coarse = mid;
    }
    return done();
}

}  // namespace strata
