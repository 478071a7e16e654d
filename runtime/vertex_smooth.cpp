// Laplacian smoothing of one vertex (paper §4.4: "move each vertex to the
// average of its neighbors"). An interior vertex moves to the mean of its
// neighbours; a vertex on one interface (or the outer boundary) to the mean
// of its neighbours on that interface, projected back onto the original
// interface so it moves along it. Vertices where interfaces meet stay put.
// If the full step does not raise the minimum quality of the tets around,
// half of it is tried.
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata::improve {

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

    double before = INFINITY;
    for (int32_t t : vt[v]) before = std::min(before, quality[t]);
    const Vec3 old = pos[v];
    for (int attempt = 0; attempt < 2; ++attempt) {
        Vec3 p = attempt == 0 ? mean : (old + mean) * 0.5;
        if (surface && !reference.project(p, label, p)) continue;
        if (length(p - old) < 1e-9 * h) continue;
        pos[v] = p;
        double after = INFINITY;
        bool ok = true;
        std::vector<std::pair<MaterialId, double>> delta;
        for (int32_t t : vt[v]) {
            double vol = volume(tets[t]);
            if (!(vol > vol_eps)) { ok = false; break; }
            after = std::min(after, score(tets[t]));
            if (!(after > before + 1e-9)) { ok = false; break; }
            if (surface) {
                pos[v] = old;
                double vol0 = volume(tets[t]);
                pos[v] = p;
                delta.push_back({mat[t], vol - vol0});
            }
        }
        if (ok && surface) {
            ok = volume_ok(delta);
            double dv = INFINITY;
            for (std::size_t i = 0; ok && i < faces.size(); ++i) {
                const IFace& f = faces[i];
                std::array<Vec3, 3> n{pos[f.v[0]], pos[f.v[1]], pos[f.v[2]]}, o = n;
                for (int j = 0; j < 3; ++j)
                    if (f.v[j] == v) o[j] = old;
                if (!new_face_ok(o, n, label)) ok = false;
                dv = std::min(dv, length(closest_on_triangle(old, n[0], n[1], n[2]).point - old));
            }
            if (ok && dv > tol * h) ok = false;
        }
        if (!ok) {
            pos[v] = old;
            continue;
        }
        for (int32_t t : vt[v]) quality[t] = score(tets[t]);
        if (surface) apply_volume(delta);
        ++clock;
        touch_star(v);
        ++st.smooths;
        return true;
    }
    pos[v] = old;
    return false;
}

}  // namespace strata::improve
