// Sliver repair (see sliver_repair.h).
#include "runtime/sliver_repair.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <queue>

#include "runtime/mesh_work.h"
#include "runtime/progress.h"

namespace strata::improve {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Tries the actions on one bad tet; true if the mesh changed.
bool try_actions(MeshWork& w, int32_t t, ImproveStats& st) {
    for (int f = 0; f < 4; ++f)
        if (w.try_face_flip(t, f, st)) return true;
    for (int e = 0; e < 6; ++e)
        if (w.try_edge_flip(t, e, st)) return true;
    // half-edge collapses of the short edges, best result first
    {
        struct Candidate {
            double value;
            int32_t v, x;
        };
        std::vector<Candidate> cands;
        const Tet k = w.tets[t];
        const double max_len = w.opt.repair_collapse_length * w.h;
        for (const auto& e : kTetEdges) {
            const int32_t a = k[e[0]], b = k[e[1]];
            if (!(length(w.pos[a] - w.pos[b]) < max_len)) continue;
            for (auto [v, x] : {std::pair{a, b}, std::pair{b, a}}) {
                double before = INFINITY;
                for (int32_t s : w.star(v)) before = std::min(before, w.quality[s]);
                const double value = w.collapse_value(v, x, before);
                if (value > before) cands.push_back({value, v, x});
            }
        }
        std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
            return a.value != b.value ? a.value > b.value : (a.v != b.v ? a.v < b.v : a.x < b.x);
        });
        for (const Candidate& c : cands)
            if (w.try_collapse(c.v, c.x, st)) return true;
    }
    bool changed = false;
    const Tet k = w.tets[t];
    for (int32_t v : k)
        if (w.alive[t] && w.try_smooth(v, st)) changed = true;
    if (changed || !w.opt.repair_edge_split) return changed;
    // Last: split one of its edges, the longest first.
    int order[6] = {0, 1, 2, 3, 4, 5};
    double len[6];
    for (int e = 0; e < 6; ++e) len[e] = length(w.pos[k[kTetEdges[e][0]]] - w.pos[k[kTetEdges[e][1]]]);
    std::stable_sort(order, order + 6, [&](int x, int y) { return len[x] > len[y]; });
    for (int e : order)
        if (w.try_edge_split(t, e, st)) return true;
    return false;
}

// The actions; then, for a tet an interface folds through, each material
// across its faces in turn (runtime/tet_relabel.cpp), kept only if the
// actions then succeed.
bool repair_tet(MeshWork& w, int32_t t, ImproveStats& st) {
    if (try_actions(w, t, st)) return true;
    MaterialId tried[4];
    int ntried = 0;
    for (int f = 0; f < 4; ++f) {
        const int32_t o = w.face_neighbour(t, f);
        if (o < 0) continue;
        const MaterialId m = w.mat[o];
        if (std::find(tried, tried + ntried, m) != tried + ntried || !w.relabel_ok(t, m)) continue;
        tried[ntried++] = m;
        const MaterialId old = w.mat[t];
        const TetParams keep = w.has_params ? w.params[t] : TetParams{};
        w.set_material(t, m, w.has_params ? &w.params[o] : nullptr);
        if (try_actions(w, t, st)) {
            ++st.relabels;
            return true;
        }
        w.set_material(t, old, &keep);
    }
    return false;
}

}  // namespace

ImproveStats repair_mesh(TetModel& model, const ImproveOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    ImproveStats st;
    st.tets_before = st.tets_after = model.tets.size();
    st.vertices_before = st.vertices_after = model.positions.size();
    if (model.tets.empty()) return st;
    // Nothing to repair: a parallel scan instead of the setup (scores,
    // interface reference, volumes), which cost 30 ms on 193 k tets for
    // nothing (the nested spheres at 30 cells have no bad tet as cut).
    if (const DihedralScan scan = scan_dihedrals(model, options, /*stop_at_bad=*/true); scan.bad == 0) {
        st.min_dihedral_before = st.min_dihedral_after = scan.min_deg;
        st.max_dihedral_before = st.max_dihedral_after = scan.max_deg;
        st.seconds = seconds_since(start);
        return st;
    }
    MeshWork w(model, options, /*take=*/true);  // the model's arrays move in (and back out below)
    const int32_t n0 = static_cast<int32_t>(w.tets.size());
    const double below = options.repair_below_dihedral_deg;
    st.length_scale = w.h;
    st.final_interface_tolerance = w.tol;
    st.min_dihedral_before = w.input_min_dihedral;
    st.max_dihedral_before = w.input_max_dihedral;

    // the queue: worst first, ties by id
    using Entry = std::pair<double, int32_t>;
    std::vector<Entry> initial;
    double qmin = INFINITY;
    for (int32_t t = 0; t < n0; ++t) {
        qmin = std::min(qmin, w.quality[t]);
        if (w.quality[t] < below) initial.push_back({w.quality[t], t});
    }
    st.min_quality_before = qmin;
    st.bad_before = initial.size();
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue(std::greater<Entry>(), std::move(initial));
    std::vector<char> queued(n0, 0);
    for (int32_t t = 0; t < n0; ++t) queued[t] = w.quality[t] < below;
    st.setup_seconds = seconds_since(start);

    w.collapse_gain = 1e-9;  // collapses must raise the minimum too
    w.log_touched = true;
    const std::size_t max_actions = options.repair_max_actions_per_tet > 0
                                        ? static_cast<std::size_t>(options.repair_max_actions_per_tet) * st.bad_before
                                        : SIZE_MAX;
    std::size_t actions = 0;
    std::unique_ptr<Progress> bar;  // counts the input's bad tets as they come up (or go)
    std::vector<char> counted;
    if (options.progress) {
        bar = std::make_unique<Progress>("repairing slivers", st.bad_before);
        counted.assign(n0, 0);
    }
    std::vector<uint8_t> fails(n0, 0);
    int max_fails = options.repair_max_tries_per_tet > 0 ? std::min(options.repair_max_tries_per_tet, 255) : 256;
    if (options.repair_crowded_tries > 0 && crowded(st.bad_before, st.tets_before, options)) {
        max_fails = std::min(max_fails, std::min(options.repair_crowded_tries, 255));
        // and no compass search: chasing the minimum of stars that cannot
        // be mended distorts the tets around them (the raw 16-cell sphere
        // lattice, 8 % bad: mean radius ratio 0.543 -> 0.535 with it)
        w.opt.repair_compass_search = false;
        w.opt.repair_edge_split = false;
    }
    auto consider = [&](int32_t x) {
        if (static_cast<std::size_t>(x) >= queued.size()) queued.resize(w.tets.size(), 0);
        if (!w.alive[x] || queued[x] || !(w.quality[x] < below)) return;
        queue.push({w.quality[x], x});
        queued[x] = 1;
    };
    while (!queue.empty() && actions < max_actions) {
        const auto [q, t] = queue.top();
        queue.pop();
        queued[t] = 0;
        if (bar && t < n0 && !counted[t]) {
            counted[t] = 1;
            bar->advance();
        }
        if (!w.alive[t] || !(w.quality[t] < below)) continue;
        if (q != w.quality[t]) {  // reshaped since it was queued
            consider(t);
            continue;
        }
        if (w.clean(t)) continue;  // failed before, and nothing around it changed
        if (static_cast<std::size_t>(t) >= fails.size()) fails.resize(w.tets.size(), 0);
        if (fails[t] >= max_fails) continue;  // (256: never)
        ++st.repair_tries;
        w.touched.clear();
        w.changed.clear();
        if (repair_tet(w, t, st)) {
            ++actions;
            for (int32_t x : w.changed) consider(x);
            for (int32_t v : w.touched)
                for (int32_t x : w.star(v)) consider(x);
        } else {
            w.tried[t] = w.clock;
            if (fails[t] < 255) ++fails[t];
        }
    }

    bar.reset();
    if (actions == 0) {  // nothing could be done: the model gets its arrays back as they were
        w.give_back(model);
        st.bad_after = st.bad_before;
        st.min_quality_after = st.min_quality_before;
        st.min_dihedral_after = st.min_dihedral_before;
        st.max_dihedral_after = st.max_dihedral_before;
        st.seconds = seconds_since(start);
        return st;
    }
    const auto t0 = std::chrono::steady_clock::now();
    w.write_in_place(model);
    st.write_seconds = seconds_since(t0);
    // what is left, measured on the written model
    const DihedralScan left = scan_dihedrals(model, options);
    st.bad_after = left.bad;
    st.min_quality_after = left.min_score;
    st.min_dihedral_after = left.min_deg;
    st.max_dihedral_after = left.max_deg;
    st.tets_after = model.tets.size();
    st.vertices_after = model.positions.size();
    st.seconds = seconds_since(start);
    return st;
}

}  // namespace strata::improve
