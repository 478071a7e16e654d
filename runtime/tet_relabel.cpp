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
// interface with its new label; material volumes stay within budget; and
// both materials' boundaries stay manifold (relabel_keeps_manifolds).
//
// Why the last: a tet of a thin layer with one face against m and its
// opposite vertex on the layer's other side spans the layer; given to m it
// dents the layer down to that vertex, where the layer's two sides then
// touch (a foil 0.24 h thick, repaired with 0.1-0.3 h of room, went from
// boundary Euler characteristic 4 to 0). The conditions, every vertex of t
// being on an interface already:
//  * every vertex of t lies on a face of t against m (else that vertex is
//    on old's boundary elsewhere too, and old is pinched there);
//  * with two faces against m, the edge on neither: m touches it nowhere
//    else (or m is pinched along it), and it is an inner edge of old (every
//    other tet around it old, the ring closed), or old is pinched along it;
//  * at least one face against old (old loses no island; with three faces
//    against m, t is a cone onto old's one face, which is simple).
// These make t a simple cell for both regions with manifold boundaries (the
// simple-point idea of digital topology: T. Y. Kong and A. Rosenfeld,
// "Digital topology: introduction and survey", CVGIP 48, 1989).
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

bool MeshWork::relabel_keeps_manifolds(int32_t t, MaterialId old, MaterialId m, const MaterialId* across) const {
    const Tet& k = tets[t];
    bool covered[4] = {false, false, false, false};
    int to_m = 0, to_old = 0, free_face[2] = {-1, -1}, nfree = 0;
    for (int f = 0; f < 4; ++f) {
        if (across[f] == m) {
            ++to_m;
            for (int i = 0; i < 3; ++i) covered[kTetFaces[f][i]] = true;
        } else {
            if (across[f] == old) ++to_old;
            if (nfree < 2) free_face[nfree] = f;
            ++nfree;
        }
    }
    if (to_m == 0 || to_old == 0) return false;
    for (bool c : covered)
        if (!c) return false;
    if (to_m != 2) return true;
    // the edge on neither face against m: the two faces not against m share it
    int32_t e[2], ne = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (kTetFaces[free_face[0]][i] == kTetFaces[free_face[1]][j] && ne < 2) e[ne++] = k[kTetFaces[free_face[0]][i]];
    if (ne != 2) return false;
    // around it: only old tets (besides t), in a closed ring
    for (int32_t s : star(e[0]))
        if (s != t && tet_has(tets[s], e[1]) && mat[s] != old) return false;
    int32_t prev = -1, cur = t;
    for (int step = 0; step < 256; ++step) {
        int32_t next = -1;
        const Tet& c = tets[cur];
        for (int f = 0; f < 4 && next < 0; ++f) {
            const int32_t opp = c[f];  // face f is opposite vertex f (kTetFaces)
            if (opp == e[0] || opp == e[1]) continue;  // a face holding the edge is opposite one of the others
            const int32_t n = face_neighbour(cur, f);
            if (n < 0) return false;  // the edge is on the outer boundary
            if (n != prev) next = n;
        }
        if (next < 0) return false;
        if (next == t) return true;
        prev = cur, cur = next;
    }
    return false;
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
    if (!relabel_keeps_manifolds(t, old, m, across)) return false;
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
    for (int32_t v : tets[t]) star_changed(cache(v), v);  // its vertices' interface faces change
    if (has_params && p) params[t] = *p;
    ++clock;
    touch_tet(tets[t]);
}

}  // namespace strata::improve
