// Relabelling a tet for sliver repair (sliver_repair.cpp, the last action
// tried on a bad tet).
//
// Where an interface folds through a tet -- every vertex on it, the tet's
// faces split between the two materials -- cutting leaves a sliver that no
// flip can remove: flips keep the faces where materials meet, and every
// face of such a tet is one or lies next to one. Giving the tet the
// material across its interface faces moves the interface onto the tet's
// other faces, through the same vertices (so by at most the tet's
// thickness); the same-material flips and collapses the fold blocked then
// apply. Bounds: the faces the interface moves onto lie within
// max_interface_tolerance * h (the bound improvement relaxes to, 0.2 h) of
// the faces it leaves; a face against a third material (or the outside)
// that changes label must lie within the current tolerance of an original
// interface with its new label; material volumes stay within budget.
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata::improve {

int32_t MeshWork::face_neighbour(int32_t t, int f) const {
    const Tet& k = tets[t];
    const int32_t a = k[kTetFaces[f][0]], b = k[kTetFaces[f][1]], c = k[kTetFaces[f][2]];
    for (int32_t s : star(a))
        if (s != t && tet_has(tets[s], b) && tet_has(tets[s], c)) return s;
    return -1;
}

bool MeshWork::relabel_ok(int32_t t, MaterialId m) const {
    const MaterialId old = mat[t];
    if (m == old || m == kNoMaterial) return false;
    const Tet& k = tets[t];
    for (int32_t v : k)
        if (is_interior(v)) return false;  // a fold has every vertex on an interface
    MaterialId across[4];
    std::array<Vec3, 3> tri[4];
    int facing_m = 0;
    for (int f = 0; f < 4; ++f) {
        const int32_t o = face_neighbour(t, f);
        across[f] = o < 0 ? kNoMaterial : mat[o];
        tri[f] = {pos[k[kTetFaces[f][0]]], pos[k[kTetFaces[f][1]]], pos[k[kTetFaces[f][2]]]};
        facing_m += across[f] == m;
    }
    if (facing_m == 0) return false;  // m's region would gain an island
    const double reach = std::max(opt.interface_tolerance, opt.max_interface_tolerance) * h;
    for (int f = 0; f < 4; ++f) {
        if (across[f] == m) continue;  // no longer an interface
        if (across[f] == old) {
            // The m | old interface moves from t's faces against m onto this
            // one: every sample of it within reach of those faces.
            const Vec3 samples[4] = {(tri[f][0] + tri[f][1] + tri[f][2]) / 3.0, (tri[f][0] + tri[f][1]) * 0.5,
                                     (tri[f][1] + tri[f][2]) * 0.5, (tri[f][2] + tri[f][0]) * 0.5};
            for (const Vec3& p : samples) {
                double d = INFINITY;
                for (int g = 0; g < 4; ++g)
                    if (across[g] == m) d = std::min(d, length(closest_on_triangle(p, tri[g][0], tri[g][1], tri[g][2]).point - p));
                if (d > reach) return false;
            }
        } else if (!new_face_ok(tri[f], tri[f], make_label(m, across[f]), /*check_normal=*/false)) {
            return false;  // an interface with a third material (or the outside) changes label: it must have been there
        }
    }
    const double v = volume(k);
    return volume_ok({{old, -v}, {m, v}});
}

void MeshWork::set_material(int32_t t, MaterialId m, const TetParams* p) {
    const double v = volume(tets[t]);
    apply_volume({{mat[t], -v}, {m, v}});
    mat[t] = m;
    if (has_params && p) params[t] = *p;
    ++clock;
    touch_tet(tets[t]);
}

}  // namespace strata::improve
