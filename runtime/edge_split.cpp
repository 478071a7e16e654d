// Edge split with the new vertex placed by a compass search: repair's last
// action on a bad tet (see MeshWork::try_edge_split).
//
// Where a tet's bad angles come from an edge much longer than the ones
// around it, with a vertex of its ring lying almost on it, no flip of the
// ring (edge removal) and no move of a single existing vertex helps: every
// triangulation of the ring keeps a flat tet, and every vertex sits at a
// local optimum of its star (the layered armadillo at 288 cells, octree,
// 0.3 h: four tets at 11.38 degrees round one such edge, session 12).
// Splitting the edge at a new vertex and moving that vertex within the
// cavity is the simplest of the vertex insertions of Klingner and
// Shewchuk ("Aggressive tetrahedral mesh improvement", IMR 2007): the
// cavity is the ring of tets round the edge, its boundary faces stay as
// they are, and each ring tet (a, b, x, y) becomes (p, b, x, y) and
// (a, p, x, y). There, in the tolerance ladder's second pass, it takes the
// cluster from six tets at 11.38 degrees to one at 11.95.
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"

namespace strata::improve {

int32_t MeshWork::add_vertex(const Vec3& p, MaterialId m) {
    const int32_t v = static_cast<int32_t>(pos.size());
    pos.push_back(p);
    slot_.push_back(-1);
    vstamp.push_back(0);
    vertex_changed_.push_back(clock + 1);
    smooth_failed_.push_back(0);
    smooth_failed_tol_.push_back(0.0);
    new_vertex_material.push_back(m);
    return v;
}

bool MeshWork::try_edge_split(int32_t t, int e, ImproveStats& st) {
    const int32_t a = tets[t][kTetEdges[e][0]], b = tets[t][kTetEdges[e][1]];
    const MaterialId m = mat[t];
    // The ring: every tet round a-b, all of t's material, and closed (each
    // of its other vertices in exactly two of them): then the edge lies
    // inside one material and so does the new vertex; the interfaces, the
    // boundary and the volumes do not change.
    std::vector<int32_t> ring;
    std::vector<int32_t> others;
    for (int32_t s : star(a)) {
        if (!tet_has(tets[s], b)) continue;
        if (mat[s] != m) return false;
        ring.push_back(s);
        for (int32_t x : tets[s])
            if (x != a && x != b) others.push_back(x);
    }
    if (ring.size() < 3) return false;
    std::sort(others.begin(), others.end());
    for (std::size_t i = 0; i < others.size(); i += 2)
        if (i + 1 >= others.size() || others[i] != others[i + 1] || (i + 2 < others.size() && others[i + 2] == others[i]))
            return false;
    double before = INFINITY;
    for (int32_t s : ring) before = std::min(before, quality[s]);

    // The new tets for the new vertex at p: -1 if one is not positive or
    // their minimum is not above `need`, else that minimum.
    const int32_t kNew = -2;  // stands for the new vertex in the trial tets
    std::vector<Tet> made;
    for (int32_t s : ring) {
        Tet x = tets[s], y = tets[s];
        for (int i = 0; i < 4; ++i) {
            if (x[i] == b) x[i] = kNew;
            if (y[i] == a) y[i] = kNew;
        }
        made.push_back(x);
        made.push_back(y);
    }
    auto evaluate = [&](const Vec3& p, double need) {
        double q = INFINITY;
        for (const Tet& k : made) {
            Vec3 c[4];
            for (int i = 0; i < 4; ++i) c[i] = k[i] == kNew ? p : pos[k[i]];
            if (!(signed_volume(c[0], c[1], c[2], c[3]) > vol_eps)) return -1.0;
            q = std::min(q, dihedral.score(c[0], c[1], c[2], c[3]));
            if (!(q > need)) return -1.0;
        }
        return q;
    };
    // From the edge's midpoint, a compass search on the minimum (26
    // directions, steps from a quarter of the edge halving to 1/64 of it).
    const double len = length(pos[b] - pos[a]);
    Vec3 best = (pos[a] + pos[b]) * 0.5;
    double best_q = evaluate(best, -INFINITY);
    if (best_q < 0) return false;
    compass_search(
        best, best_q, 0.25, 0.01, len, smooth_gain,
        [&](const Vec3& c, double need, Vec3& p) {
            p = c;
            return evaluate(c, need);
        },
        [](double) { return false; });
    // Kept only where it mends the ring: a split that merely lifts a bad
    // tet a little adds a vertex the later actions then work around, and
    // on the armadillo at 288 cells such partial splits in the ladder's
    // rungs left 1-2 tets at 11.95 degrees elsewhere, where without splits
    // there were none.
    if (!(best_q > before + smooth_gain) || !(best_q >= dihedral.below_deg)) return false;

    const int32_t p = add_vertex(best, m);
    std::vector<TetParams> keep;
    if (has_params)
        for (int32_t s : ring) keep.push_back(params[s]);
    for (int32_t s : ring) kill_tet(s);
    for (std::size_t i = 0; i < made.size(); ++i) {
        Tet k = made[i];
        for (int32_t& x : k)
            if (x == kNew) x = p;
        add_tet(k, m, has_params ? &keep[i / 2] : nullptr);
    }
    ++clock;
    touch_star(a);
    touch_star(b);
    touch_star(p);
    ++st.edge_splits;
    return true;
}

}  // namespace strata::improve
