// Topological flips for mesh improvement: 2->3 (a face becomes an edge),
// 3->2 (an edge with three tets around it becomes a face), 2->2 (an edge on
// the outer boundary with two tets is swapped for the other diagonal of its
// boundary quad) and 4->4 (an edge with four tets: the other diagonal of
// its ring; across an interface this is a 2->2 flip on each side).
// Shewchuk, "Two discrete optimization algorithms for the topological
// improvement of tetrahedral meshes" (2002); Freitag & Ollivier-Gooch (1997).
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata::improve {

namespace {

constexpr double kGain = 1e-9;  // a flip must raise the minimum quality by more than this

// Is (p0, p1, p2, p3) an even permutation of the tet's stored order?
bool even_order(const Tet& t, int32_t p0, int32_t p1, int32_t p2, int32_t p3) {
    const int32_t p[4] = {p0, p1, p2, p3};
    int idx[4];
    for (int i = 0; i < 4; ++i) idx[i] = static_cast<int>(std::find(t.begin(), t.end(), p[i]) - t.begin());
    int inv = 0;
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) inv += idx[i] > idx[j];
    return inv % 2 == 0;
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    return length(closest_on_triangle(p, a, b, c).point - p);
}

}  // namespace

bool MeshWork::try_face_flip(int32_t t, int f, ImproveStats& st) {
    const Tet k = tets[t];
    const int32_t a = k[kTetFaces[f][0]], b = k[kTetFaces[f][1]], c = k[kTetFaces[f][2]], d = k[f];
    int32_t t1 = -1;
    for (int32_t s : vt[a])
        if (s != t && tet_has(tets[s], b) && tet_has(tets[s], c)) t1 = s;
    if (t1 < 0 || mat[t1] != mat[t]) return false;
    int32_t e = -1;
    for (int32_t x : tets[t1])
        if (x != a && x != b && x != c) e = x;
    if (has_edge(d, e)) return false;
    // Replacing one face vertex by e keeps t's orientation: the three tets
    // around the new edge d-e.
    Tet n[3];
    double after = INFINITY;
    for (int i = 0; i < 3; ++i) {
        n[i] = k;
        const int32_t x = k[kTetFaces[f][i]];
        *std::find(n[i].begin(), n[i].end(), x) = e;
        if (!(volume(n[i]) > vol_eps)) return false;
        after = std::min(after, score(n[i]));
    }
    const double before = std::min(quality[t], quality[t1]);
    if (!(after > before + kGain)) return false;
    const MaterialId m = mat[t];
    const TetParams p = has_params ? params[t] : TetParams{};
    kill_tet(t);
    kill_tet(t1);
    ++clock;
    for (const Tet& q : n) {
        add_tet(q, m, &p);
        touch_tet(q);
    }
    ++st.flips_23;
    return true;
}

bool MeshWork::try_edge_flip(int32_t t, int e, ImproveStats& st) {
    const int32_t a = tets[t][kTetEdges[e][0]], b = tets[t][kTetEdges[e][1]];
    // The tets around a-b and the ring of their other vertices, oriented so
    // that every (a, b, x, next[x]) is positive.
    int32_t around[4], from[4], to[4];
    int k = 0;
    for (int32_t s : vt[a]) {
        if (!tet_has(tets[s], b)) continue;
        if (k == 4) return false;
        int32_t o[2], n = 0;
        for (int32_t x : tets[s])
            if (x != a && x != b) o[n++] = x;
        if (!even_order(tets[s], a, b, o[0], o[1])) std::swap(o[0], o[1]);
        around[k] = s, from[k] = o[0], to[k] = o[1];
        ++k;
    }
    if (k < 2) return false;
    // walk the ring: start at a vertex nobody points to (open ring) or at from[0]
    int start = 0;
    bool open = false;
    for (int i = 0; i < k; ++i) {
        bool pointed = false;
        for (int j = 0; j < k; ++j) pointed |= to[j] == from[i];
        if (!pointed) start = i, open = true;
    }
    int32_t ring[5];
    MaterialId rm[4];   // material of the tet (a, b, ring[i], ring[i+1])
    int32_t rt[4];
    int n = 0, cur = start;
    for (int step = 0; step < k; ++step) {
        ring[n] = from[cur];
        rm[n] = mat[around[cur]];
        rt[n] = around[cur];
        ++n;
        int next = -1;
        for (int j = 0; j < k; ++j)
            if (from[j] == to[cur]) next = j;
        if (step + 1 < k && next < 0) return false;  // not a single fan (invalid around this edge)
        if (step + 1 == k) ring[n] = to[cur];
        cur = next;
    }
    if (!open && ring[n] != ring[0]) return false;
    const int nr = open ? k + 1 : k;  // ring vertices
    double before = INFINITY;
    for (int i = 0; i < k; ++i) before = std::min(before, quality[around[i]]);

    // Candidate triangulations of the ring: each triangle (x, y, z) in ring
    // order gives tets (x, y, z, b) and (x, z, y, a), of the material of the
    // ring tets it covers.
    struct Candidate {
        int ntri = 0;
        std::array<std::array<int32_t, 3>, 2> tri;
        std::array<MaterialId, 2> m;
        int32_t diag0 = -1, diag1 = -1;  // new edge (4->4 and 2->2), or -1
    };
    std::vector<Candidate> cands;
    if (!open && k == 3) {
        if (rm[0] != rm[1] || rm[1] != rm[2]) return false;
        if (has_face(ring[0], ring[1], ring[2])) return false;
        Candidate c;
        c.ntri = 1;
        c.tri[0] = {ring[0], ring[1], ring[2]};
        c.m[0] = rm[0];
        cands.push_back(c);
    } else if (!open && k == 4) {
        for (int d = 0; d < 2; ++d) {
            if (rm[d] != rm[d + 1] || rm[(d + 2) % 4] != rm[(d + 3) % 4]) continue;
            Candidate c;
            c.ntri = 2;
            c.tri[0] = {ring[d], ring[d + 1], ring[d + 2]};
            c.tri[1] = {ring[d + 2], ring[(d + 3) % 4], ring[d]};
            c.m = {rm[d], rm[(d + 2) % 4]};
            c.diag0 = ring[d], c.diag1 = ring[d + 2];
            cands.push_back(c);
        }
    } else if (open && k == 2) {
        if (rm[0] != rm[1]) return false;
        Candidate c;
        c.ntri = 1;
        c.tri[0] = {ring[0], ring[1], ring[2]};
        c.m[0] = rm[0];
        c.diag0 = ring[0], c.diag1 = ring[2];
        cands.push_back(c);
    } else {
        return false;
    }
    (void)nr;

    int best = -1;
    double best_after = before + kGain;
    std::array<Tet, 4> best_tets{};
    std::array<MaterialId, 4> best_mats{};
    std::vector<std::pair<MaterialId, double>> best_delta;
    for (int ci = 0; ci < static_cast<int>(cands.size()); ++ci) {
        const Candidate& c = cands[ci];
        if (c.diag0 >= 0 && has_edge(c.diag0, c.diag1)) continue;
        std::array<Tet, 4> nt;
        std::array<MaterialId, 4> nm;
        double after = INFINITY;
        bool ok = true;
        std::vector<std::pair<MaterialId, double>> delta;
        for (int i = 0; i < c.ntri && ok; ++i) {
            const auto& x = c.tri[i];
            nt[2 * i] = {x[0], x[1], x[2], b};
            nt[2 * i + 1] = {x[0], x[2], x[1], a};
            nm[2 * i] = nm[2 * i + 1] = c.m[i];
            for (int j = 0; j < 2; ++j) {
                double v = volume(nt[2 * i + j]);
                if (!(v > vol_eps)) ok = false;
                delta.push_back({c.m[i], v});
                after = std::min(after, score(nt[2 * i + j]));
            }
        }
        if (!ok || !(after > best_after)) continue;
        // Interface moved? (2->2 on the outer boundary, 4->4 across materials)
        const bool boundary_flip = open;
        const bool interface_flip = !open && k == 4 && c.m[0] != c.m[1];
        if (boundary_flip || interface_flip) {
            for (int i = 0; i < k; ++i) delta.push_back({rm[i], -volume(tets[rt[i]])});
            if (!volume_ok(delta)) continue;
            const Label label = make_label(c.m[0], boundary_flip ? kNoMaterial : c.m[1]);
            // A point on the first material's side orients every triangle
            // away from it: the ring vertex between the two old faces.
            const int32_t p = c.tri[0][1];
            auto oriented = [&](int32_t x, int32_t y, int32_t z) {
                std::array<Vec3, 3> tr{pos[x], pos[y], pos[z]};
                if (dot(cross(tr[1] - tr[0], tr[2] - tr[0]), pos[p] - tr[0]) > 0) std::swap(tr[1], tr[2]);
                return tr;
            };
            const std::array<Vec3, 3> old_tris[2] = {oriented(a, b, c.diag0), oriented(a, b, c.diag1)};
            const std::array<Vec3, 3> new_tris[2] = {oriented(c.diag0, c.diag1, a), oriented(c.diag0, c.diag1, b)};
            for (const auto& nt_ : new_tris) {
                // compare with the nearer-facing old triangle
                const auto& o = dot(cross(old_tris[0][1] - old_tris[0][0], old_tris[0][2] - old_tris[0][0]),
                                    cross(nt_[1] - nt_[0], nt_[2] - nt_[0])) >=
                                        dot(cross(old_tris[1][1] - old_tris[1][0], old_tris[1][2] - old_tris[1][0]),
                                            cross(nt_[1] - nt_[0], nt_[2] - nt_[0]))
                                    ? old_tris[0]
                                    : old_tris[1];
                if (!new_face_ok(o, nt_, label)) ok = false;
            }
            // the old edge's midpoint stays near the new surface
            const Vec3 mid = (pos[a] + pos[b]) * 0.5;
            double dist = std::min(point_triangle_distance(mid, new_tris[0][0], new_tris[0][1], new_tris[0][2]),
                                   point_triangle_distance(mid, new_tris[1][0], new_tris[1][1], new_tris[1][2]));
            if (dist > tol * h) ok = false;
            if (!ok) continue;
        } else {
            delta.clear();
        }
        best = ci;
        best_after = after;
        best_tets = nt;
        best_mats = nm;
        best_delta = delta;
    }
    if (best < 0) return false;
    const Candidate& c = cands[best];
    const TetParams p = has_params ? params[t] : TetParams{};
    std::array<TetParams, 4> ps;
    for (int i = 0; i < k; ++i) ps[i] = has_params ? params[rt[i]] : TetParams{};
    for (int i = 0; i < k; ++i) kill_tet(around[i]);
    ++clock;
    for (int i = 0; i < 2 * c.ntri; ++i) {
        // parameters from an old tet of the same material
        const TetParams* q = &p;
        for (int j = 0; j < k; ++j)
            if (rm[j] == best_mats[i]) q = &ps[j];
        add_tet(best_tets[i], best_mats[i], q);
        touch_tet(best_tets[i]);
    }
    apply_volume(best_delta);
    if (open) ++st.flips_22;
    else if (k == 3) ++st.flips_32;
    else ++st.flips_44;
    return true;
}

}  // namespace strata::improve
