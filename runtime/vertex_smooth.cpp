// Vertex smoothing (paper §4.4: "move each vertex to the average of its
// neighbors"). An interior vertex moves to the mean of its neighbours; a
// vertex on one interface (or the outer boundary) to the mean of its
// neighbours on that interface, projected back onto the original interface,
// so it moves along it. Vertices where interfaces meet stay put.
// If neither the full nor the half Laplacian step raises the minimum
// quality of the tets around, a few steps of optimisation-based smoothing
// follow (Freitag & Ollivier-Gooch 1997): move along the gradient of the
// worst tet's quality (tangential on an interface), with a backtracking
// line search on the minimum over the star.
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata::improve {

namespace {
// A move must raise the minimum quality around by this much (of 10): tinier
// gains cost whole cascades of re-tries for nothing visible.
constexpr double kGain = 0.01;
}

bool MeshWork::try_smooth(int32_t v, ImproveStats& st) {
    if (vt[v].empty()) return false;
    std::vector<IFace> faces;
    interface_faces(v, faces);
    Label label = 0;
    bool surface = false;
    for (const IFace& f : faces) {
        if (surface && f.label != label) return false;  // interfaces meet here
        label = f.label;
        surface = true;
    }
    // neighbours: along the interface, or all
    std::vector<int32_t> nb;
    if (surface) {
        for (const IFace& f : faces)
            for (int32_t x : f.v)
                if (x != v) nb.push_back(x);
    } else {
        for (int32_t t : vt[v])
            for (int32_t x : tets[t])
                if (x != v) nb.push_back(x);
    }
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    if (nb.empty()) return false;
    Vec3 mean{0, 0, 0};
    for (int32_t x : nb) mean += pos[x];
    mean = mean / static_cast<double>(nb.size());

    const Vec3 old = pos[v];
    double before = INFINITY;
    for (int32_t t : vt[v]) before = std::min(before, quality[t]);

    // Evaluates v at p: the star's minimum quality, or -1 if p is refused.
    std::vector<std::pair<MaterialId, double>> delta;
    auto evaluate = [&](const Vec3& p, double need) {
        pos[v] = p;
        double after = INFINITY;
        delta.clear();
        for (int32_t t : vt[v]) {
            const double vol = volume(tets[t]);
            if (!(vol > vol_eps)) return -1.0;
            after = std::min(after, score(tets[t]));
            if (!(after > need)) return -1.0;
        }
        if (surface) {
            for (int32_t t : vt[v]) {
                const double vol = volume(tets[t]);
                pos[v] = old;
                const double vol0 = volume(tets[t]);
                pos[v] = p;
                delta.push_back({mat[t], vol - vol0});
            }
            if (!volume_ok(delta)) return -1.0;
            double dv = INFINITY;
            for (const IFace& f : faces) {
                std::array<Vec3, 3> n{pos[f.v[0]], pos[f.v[1]], pos[f.v[2]]}, o = n;
                for (int j = 0; j < 3; ++j)
                    if (f.v[j] == v) o[j] = old;
                if (!new_face_ok(o, n, label)) return -1.0;
                dv = std::min(dv, length(closest_on_triangle(old, n[0], n[1], n[2]).point - old));
            }
            if (dv > tol * h) return -1.0;
        }
        return after;
    };
    auto place = [&](Vec3 p, Vec3& out) {
        if (surface && !reference.project(p, label, p)) return false;
        if (length(p - old) < 1e-9 * h) return false;
        out = p;
        return true;
    };

    // 1. Laplacian: full step, then half
    Vec3 best = old;
    double best_q = before;
    for (int attempt = 0; attempt < 2 && best_q == before; ++attempt) {
        Vec3 p;
        if (!place(attempt == 0 ? mean : (old + mean) * 0.5, p)) continue;
        double q = evaluate(p, before + kGain);
        if (q > 0) best = p, best_q = q;
    }
    // 2. optimisation-based: ascend the worst tet's quality
    if (best_q == before) {
        Vec3 cur = old;
        double cur_q = before;
        Vec3 normal{0, 0, 0};
        if (surface)
            for (const IFace& f : faces) normal += cross(pos[f.v[1]] - pos[f.v[0]], pos[f.v[2]] - pos[f.v[0]]);
        normal = normalize(normal);
        for (int iter = 0; iter < 3; ++iter) {
            pos[v] = cur;
            int32_t worst = vt[v][0];
            for (int32_t t : vt[v])
                if (quality_at(t) < quality_at(worst)) worst = t;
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
    if (!(best_q > before)) {
        pos[v] = old;
        return false;
    }
    // re-evaluate at the chosen point for its volume deltas, then commit
    evaluate(best, -INFINITY);
    pos[v] = best;
    for (int32_t t : vt[v]) quality[t] = score(tets[t]);
    if (surface) apply_volume(delta);
    ++clock;
    touch_star(v);
    ++st.smooths;
    return true;
}

}  // namespace strata::improve
