// Vertex smoothing (paper §4.4: "move each vertex to the average of its
// neighbors"). An interior vertex moves to the mean of its neighbours; a
// vertex on one interface (or the outer boundary) to the mean of its
// neighbours on that interface, projected back onto the original interface,
// so it moves along it. A vertex on a junction curve (two interfaces
// meeting, e.g. a stripe plane across the outer boundary) moves along the
// curve: onto points of its two curve edges, which lie in both interfaces;
// where the second interface meets the first at a small angle the tets
// between them keep slivers unless the junction vertices move too (the
// demo candy's stripe planes grazing its outer surface at about 20
// degrees). Corners (three or more interfaces) stay put.
// If neither the full nor the half Laplacian step raises the minimum
// quality of the tets around, a few steps of optimisation-based smoothing
// follow (Freitag & Ollivier-Gooch 1997): move along the gradient of the
// worst tet's quality (tangential on an interface), with a backtracking
// line search on the minimum over the star; repairing, where the star still
// holds a bad tet, a compass search on that minimum (session 11).
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata::improve {

bool MeshWork::try_smooth(int32_t v, ImproveStats& st) {
    if (star(v).empty()) return false;
    if (smooth_failed_[v] != 0 && vstamp[v] <= smooth_failed_[v] && smooth_failed_tol_[v] == tol) return false;
    // A move must raise the minimum quality around by smooth_gain (0.01 of
    // 10 improving, 0.001 degrees repairing): tinier gains cost whole
    // cascades of re-tries for nothing visible.
    const double kGain = smooth_gain;
    remember_position(v);
    std::vector<IFace> faces;
    interface_faces(v, faces);
    Label label = 0;
    bool surface = false, curve = false;
    for (const IFace& f : faces) {
        if (surface && f.label != label) curve = true;  // interfaces meet here
        label = f.label;
        surface = true;
    }
    // on a curve: its two neighbours along it, the ends of the two edges
    // whose interface faces carry more than one label (the outer boundary
    // has one label per material inside it: a stripe plane meeting it makes
    // three labels along one curve); more such edges: a corner
    std::vector<int32_t> along;
    if (curve) {
        std::vector<std::pair<int32_t, Label>> ends;
        for (const IFace& f : faces)
            for (int32_t x : f.v)
                if (x != v) ends.push_back({x, f.label});
        std::sort(ends.begin(), ends.end());
        for (std::size_t i = 0; i < ends.size();) {
            std::size_t j = i + 1;
            bool mixed = false;
            for (; j < ends.size() && ends[j].first == ends[i].first; ++j) mixed = mixed || ends[j].second != ends[i].second;
            if (mixed) along.push_back(ends[i].first);
            i = j;
        }
        if (along.size() != 2) return false;
    }
    // the Laplacian target (off a curve, whose candidates are its edges'
    // points): the mean of the neighbours along the interface, or of all
    Vec3 mean{0, 0, 0};
    if (!curve) {
        std::vector<int32_t> on_surface;
        if (surface) {
            for (const IFace& f : faces)
                for (int32_t x : f.v)
                    if (x != v) on_surface.push_back(x);
            std::sort(on_surface.begin(), on_surface.end());
            on_surface.erase(std::unique(on_surface.begin(), on_surface.end()), on_surface.end());
        }
        const std::vector<int32_t>& nb = surface ? on_surface : star_neighbours(v);
        if (nb.empty()) return false;
        for (int32_t x : nb) mean += pos[x];
        mean = mean / static_cast<double>(nb.size());
    }

    const Vec3 old = pos[v];
    double before = INFINITY;
    for (int32_t t : star(v)) before = std::min(before, quality[t]);
    // the star, worst first: a refused position is usually refused by one
    // of the tets that were worst already, so it is found after a few
    std::vector<int32_t> order = star(v);
    std::sort(order.begin(), order.end(),
              [&](int32_t a, int32_t b) { return quality[a] != quality[b] ? quality[a] < quality[b] : a < b; });

    // Evaluates v at p: the star's minimum quality, or -1 if p is refused.
    std::vector<std::pair<MaterialId, double>> delta;
    bool budget_refused = false;
    // scores[i]: order[i]'s score at the last point evaluate() accepted
    // (the ascent below starts its next step from there)
    std::vector<double> scores(order.size()), trial(order.size());
    Vec3 accepted = old;  // the point `scores` (and, on an interface, `delta`) were last accepted at
    auto evaluate = [&](const Vec3& p, double need) {
        pos[v] = p;
        double after = INFINITY;
        delta.clear();
        for (std::size_t i = 0; i < order.size(); ++i) {
            const int32_t t = order[i];
            const double vol = volume(tets[t]);
            if (!(vol > vol_eps)) return -1.0;
            trial[i] = score(tets[t]);
            after = std::min(after, trial[i]);
            if (!(after > need)) return -1.0;
        }
        if (surface) {
            for (int32_t t : star(v)) {
                const double vol = volume(tets[t]);
                pos[v] = old;
                const double vol0 = volume(tets[t]);
                pos[v] = p;
                delta.push_back({mat[t], vol - vol0});
            }
            if (!volume_ok(delta)) {
                budget_refused = true;
                return -1.0;
            }
            double dv = INFINITY;
            for (const IFace& f : faces) {
                std::array<Vec3, 3> n{pos[f.v[0]], pos[f.v[1]], pos[f.v[2]]}, o = n;
                for (int j = 0; j < 3; ++j)
                    if (f.v[j] == v) o[j] = old;
                if (!new_face_ok(o, n, f.label)) return -1.0;
                dv = std::min(dv, length(closest_on_triangle(old, n[0], n[1], n[2]).point - old));
            }
            if (dv > tol * h) return -1.0;
        }
        scores.swap(trial);
        accepted = p;
        return after;
    };
    // Volume-preserving placement: each tet's volume is affine in v's
    // position, so the volume of v's first material in its star is
    // V(p) = V(old) + G . (p - old) with G the sum of the gradients
    // -(1/6) (opposite face's outward cross product). Removing the
    // displacement's component along G keeps that volume exactly (and the
    // other side's: the star's total is fixed unless v is on the outer
    // boundary, where there is only one material).
    Vec3 grad{0, 0, 0};
    if (surface && !curve && preserve_volume()) {
        const MaterialId m0 = mat[star(v)[0]];
        for (int32_t t : star(v)) {
            if (mat[t] != m0) continue;
            const Tet& k = tets[t];
            const int i = static_cast<int>(std::find(k.begin(), k.end(), v) - k.begin());
            const Vec3 &a = pos[k[kTetFaces[i][0]]], &b = pos[k[kTetFaces[i][1]]], &c = pos[k[kTetFaces[i][2]]];
            grad -= cross(b - a, c - a) / 6.0;
        }
    }
    const double grad2 = dot(grad, grad);
    auto place = [&](Vec3 p, Vec3& out) {
        if (surface && !reference.project(p, label, p)) return false;
        if (grad2 > 0) p -= grad * (dot(grad, p - old) / grad2);
        if (length(p - old) < 1e-9 * h) return false;
        out = p;
        return true;
    };

    Vec3 best = old;
    double best_q = before;
    // 0. on a curve: points of its two edges (on both interfaces as they are)
    if (curve) {
        // (fractions chosen on the demo and the almond candies: a finer set
        // did no better; the greedy repair is sensitive to the first moves)
        for (int32_t w : along)
            for (double s : {0.4, 0.2, 0.1, 0.05}) {
                const Vec3 p = old + (pos[w] - old) * s;
                const double q = evaluate(p, best_q + kGain);
                if (q > 0) best = p, best_q = q;
            }
    }
    // 1. Laplacian: full step, then half
    for (int attempt = 0; attempt < 2 && best_q == before && !curve; ++attempt) {
        Vec3 p;
        if (!place(attempt == 0 ? mean : (old + mean) * 0.5, p)) continue;
        double q = evaluate(p, before + kGain);
        if (q > 0) best = p, best_q = q;
    }
    // 2. optimisation-based: ascend the worst tet's quality
    if (best_q == before && !curve) {
        Vec3 cur = old;
        double cur_q = before;
        Vec3 normal{0, 0, 0};
        if (surface)
            for (const IFace& f : faces) normal += cross(pos[f.v[1]] - pos[f.v[0]], pos[f.v[2]] - pos[f.v[0]]);
        normal = normalize(normal);
        for (int iter = 0; iter < 3; ++iter) {
            pos[v] = cur;
            // the worst tet at cur: at the start the cached quality, which
            // improving keeps equal to score() (checked: 15.5 M of them on
            // the spheres at 20 cells simplified to half, none different),
            // but repairing scored afresh (its cached one, from the
            // dihedral extremes, may differ in the last bits); then the
            // scores of the step that moved there (the same values)
            int32_t worst = -1;
            double worst_q = INFINITY;
            for (std::size_t i = 0; i < order.size(); ++i)
                if (const double q = iter > 0                            ? scores[i]
                                     : repair || !opt.reuse_answers ? score(tets[order[i]])
                                                                    : quality[order[i]];
                    worst < 0 || q < worst_q || (q == worst_q && order[i] < worst))
                    worst = order[i], worst_q = q;
            const double eps = 1e-3 * h;
            Vec3 grad;
            for (int i = 0; i < 3; ++i) {
                Vec3 d{0, 0, 0};
                d[i] = eps;
                pos[v] = cur + d;
                double qp = score(tets[worst]);
                pos[v] = cur - d;
                double qm = score(tets[worst]);
                grad[i] = (qp - qm) / (2 * eps);
            }
            if (surface) grad -= normal * dot(grad, normal);
            if (!(length(grad) > 1e-12)) break;
            const Vec3 dir = normalize(grad);
            bool moved = false;
            for (double step : {0.3, 0.15, 0.07, 0.03, 0.01}) {
                Vec3 p;
                if (!place(cur + dir * (step * h), p)) continue;
                double q = evaluate(p, cur_q + kGain);
                if (q > 0) {
                    cur = p, cur_q = q, moved = true;
                    break;
                }
            }
            if (!moved) break;
        }
        if (cur_q > before) best = cur, best_q = cur_q;
    }
    // 3. repairing, while the star keeps a bad tet: a compass search on
    // the star's minimum itself (26 directions, steps 0.2 h down to
    // 0.0125 h). The ascent above follows one worst tet at a time, and
    // where two bad tets of the star pull apart it stops after a step or
    // two; the minimum over the star is what must rise.
    if (repair && opt.repair_compass_search && !curve && best_q < dihedral.below_deg) {
        Vec3 cur = best;
        double cur_q = best_q;
        compass_search(
            cur, cur_q, 0.2, 0.01, h, kGain,
            [&](const Vec3& c, double need, Vec3& p) { return place(c, p) ? evaluate(p, need) : -1.0; },
            [&](double q) { return !(q < dihedral.below_deg); });
        if (cur_q > best_q) best = cur, best_q = cur_q;
    }
    if (!(best_q > before)) {
        pos[v] = old;
        if (!budget_refused) smooth_failed_[v] = clock, smooth_failed_tol_[v] = tol;
        return false;
    }
    // commit: the scores at the chosen point are the star's new qualities.
    // The chosen point is the last one accepted (each phase keeps its last
    // accepted point), but evaluations refused after it clear `delta`: on
    // an interface, or if it ever is not, evaluate it again (the same
    // scores). (Scoring the star again here was 8 % of the scores of a
    // simplification, re-evaluating interior points 9 %.)
    if (surface || !(accepted == best)) evaluate(best, -INFINITY);
    pos[v] = best;
    mark_vertex_changed(v);
    for (std::size_t i = 0; i < order.size(); ++i) quality[order[i]] = scores[i];
    if (log_touched)
        for (int32_t t : star(v)) changed.push_back(t);
    if (surface) apply_volume(delta);
    ++clock;
    touch_star(v);
    ++st.smooths;
    return true;
}

}  // namespace strata::improve
