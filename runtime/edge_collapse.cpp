// Half-edge collapse v -> w for mesh simplification (paper §4.4).
//
// Topology: every material region must keep its topology, boundary
// included. Each region is checked on its own with the link condition for
// 3-manifolds with boundary (Dey, Edelsbrunner, Guha, Nekhayev, "Topology
// preserving edge contraction", 1999): cone the region's boundary to a dummy
// vertex omega, then lk(v) n lk(w) must equal lk(vw); and so is the whole
// mesh (all materials as one region), without which v's tets of one
// material can be coned onto a face of w inside another.
// Geometry: the tets around v, with v replaced by w, must be positive and
// not lower the minimum quality; a vertex on interfaces collapses only along
// all of them (the edge v-w lies on every interface through v), and the
// interface triangles that change must stay near the original interface.
#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata::improve {

namespace {

constexpr int32_t kOmega = 0x7fffffff;  // the dummy cone vertex
constexpr MaterialId kAllRegions = -1000;  // "every tet" (no material has this id)

uint64_t edge_key(int32_t x, int32_t y) {
    if (x > y) std::swap(x, y);
    return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
}

void sort_unique(std::vector<int32_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}
void sort_unique(std::vector<uint64_t>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}
void sort_unique(std::vector<std::array<int32_t, 3>>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
}

// The link of a vertex within one material region, the region's boundary
// coned to omega.
struct Link {
    std::vector<int32_t> verts;
    std::vector<uint64_t> edges;
    std::vector<std::array<int32_t, 3>> tris;
};

template <class T>
bool intersection_within(const std::vector<T>& x, const std::vector<T>& y, const std::vector<T>& allowed) {
    std::vector<T> both;
    std::set_intersection(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(both));
    for (const T& e : both)
        if (!std::binary_search(allowed.begin(), allowed.end(), e)) return false;
    return true;
}

}  // namespace

double MeshWork::collapse_value(int32_t v, int32_t w, double need) const {
    double after = INFINITY;
    for (int32_t t : star(v)) {
        if (tet_has(tets[t], w)) continue;
        Tet n = tets[t];
        *std::find(n.begin(), n.end(), v) = w;
        if (!(volume(n) > vol_eps)) return -INFINITY;
        after = std::min(after, score(n));
        if (after < need) return -INFINITY;
    }
    return after;
}

const std::vector<MeshWork::CollapseCandidate>& MeshWork::collapse_candidates(int32_t v) const {
    VertexCache& c = cache(v);
    if (opt.reuse_answers && c.collapse_stamp == vstamp[v] + 1 && c.collapse_floor_at == collapse_floor)
        return c.collapse;
    double before = INFINITY;
    for (int32_t s : c.star) before = std::min(before, quality[s]);
    const std::vector<int32_t>& nb = star_neighbours(v);
    const double need = std::min(before, collapse_floor);
    c.collapse.clear();
    for (int32_t x : nb)
        if (const double value = collapse_value(v, x, need); value >= need) c.collapse.push_back({x, value});
    c.collapse_stamp = vstamp[v] + 1;
    c.collapse_floor_at = collapse_floor;
    return c.collapse;
}

bool MeshWork::try_collapse(int32_t v, int32_t w, ImproveStats& st) {
    // --- interfaces through v: the edge must lie on each of them ----------
    // (v's interface faces are cached across moves; its star's faces, a
    // sort, are gathered only for the link condition below)
    std::vector<StarFace> sv, sw;
    std::vector<IFace> vfaces;
    interface_faces(v, vfaces);
    std::vector<Label> vlabels;
    for (const IFace& f : vfaces) vlabels.push_back(f.label);
    std::sort(vlabels.begin(), vlabels.end());
    vlabels.erase(std::unique(vlabels.begin(), vlabels.end()), vlabels.end());
    for (Label L : vlabels) {
        bool on = false;
        for (const IFace& f : vfaces)
            if (f.label == L && (f.v[0] == w || f.v[1] == w || f.v[2] == w)) on = true;
        if (!on) return false;
    }

    // --- geometry and quality of the tets around v ------------------------
    double before = INFINITY, after = INFINITY;
    std::vector<Tet> moved;
    std::vector<MaterialId> moved_mat;
    std::vector<int32_t> moved_from;
    std::vector<std::pair<MaterialId, double>> delta;
    for (int32_t t : star(v)) {
        before = std::min(before, quality[t]);
        if (tet_has(tets[t], w)) {
            if (!vlabels.empty()) delta.push_back({mat[t], -volume(tets[t])});
            continue;
        }
        Tet n = tets[t];
        *std::find(n.begin(), n.end(), v) = w;
        double vol = volume(n);
        if (!(vol > vol_eps)) return false;
        after = std::min(after, score(n));
        if (!vlabels.empty()) {
            delta.push_back({mat[t], vol - volume(tets[t])});
        }
        moved.push_back(n);
        moved_mat.push_back(mat[t]);
        moved_from.push_back(t);
    }
    // not below the minimum before (or, simplifying, below the floor)
    if (moved.empty() || after < std::min(before, collapse_floor) || !(after > before + collapse_gain)) return false;
    // The volume budget, before the costlier link condition (simplifying a
    // 16-cell sphere, 495 k of the 499 k interface collapses that got this
    // far failed it once the drift neared its tolerance). Over budget, a
    // collapse on one interface may still pass with w placed to give the
    // volume back (below): then only that placement is allowed. (The plain
    // delta used to be checked first, so such collapses were never placed.)
    const bool can_place = vlabels.size() == 1 && opt.collapse_preserve_volume;
    const bool plain_within_budget = vlabels.empty() || volume_ok(delta);
    if (!plain_within_budget && !can_place) return false;

    // --- topology: the link condition in every region around v ------------
    star_faces(v, sv);
    star_faces(w, sw);
    std::vector<MaterialId> regions;
    for (int32_t t : star(v)) regions.push_back(mat[t]);
    std::sort(regions.begin(), regions.end());
    regions.erase(std::unique(regions.begin(), regions.end()), regions.end());
    // ... and in the whole mesh (all materials as one region, its boundary
    // the outer one): each region's topology can be kept while their union
    // is not, when v's tets of one material are coned onto a face of w that
    // lies inside another material (that face would end up in three tets)
    regions.push_back(kAllRegions);
    auto in_region = [&](int32_t t, MaterialId m) { return m == kAllRegions || mat[t] == m; };
    auto on_region_boundary = [&](const StarFace& s, MaterialId m) {
        const bool in0 = in_region(s.t0, m), in1 = s.t1 >= 0 && in_region(s.t1, m);
        return in0 != in1;
    };
    auto link_of = [&](int32_t x, const std::vector<StarFace>& faces, MaterialId m, Link& L) {
        L = Link();
        for (int32_t t : star(x)) {
            if (!in_region(t, m)) continue;
            int32_t o[3], n = 0;
            for (int32_t y : tets[t])
                if (y != x) o[n++] = y;
            for (int i = 0; i < 3; ++i) L.verts.push_back(o[i]);
            L.edges.push_back(edge_key(o[0], o[1]));
            L.edges.push_back(edge_key(o[0], o[2]));
            L.edges.push_back(edge_key(o[1], o[2]));
            L.tris.push_back(sorted3(o[0], o[1], o[2]));
        }
        for (const StarFace& s : faces) {
            if (!on_region_boundary(s, m)) continue;
            int32_t o[2], n = 0;
            for (int32_t y : s.key)
                if (y != x) o[n++] = y;
            L.verts.push_back(kOmega);
            L.edges.push_back(edge_key(o[0], kOmega));
            L.edges.push_back(edge_key(o[1], kOmega));
            L.tris.push_back(sorted3(o[0], o[1], kOmega));
        }
        sort_unique(L.verts);
        sort_unique(L.edges);
        sort_unique(L.tris);
    };
    for (MaterialId m : regions) {
        Link lv, lw;
        link_of(v, sv, m, lv);
        link_of(w, sw, m, lw);
        // lk(vw): from the region's tets holding both, and its boundary faces holding both
        std::vector<int32_t> ev;
        std::vector<uint64_t> ee;
        for (int32_t t : star(v)) {
            if (!in_region(t, m) || !tet_has(tets[t], w)) continue;
            int32_t o[2], n = 0;
            for (int32_t y : tets[t])
                if (y != v && y != w) o[n++] = y;
            ev.push_back(o[0]);
            ev.push_back(o[1]);
            ee.push_back(edge_key(o[0], o[1]));
        }
        for (const StarFace& s : sv) {
            if (!on_region_boundary(s, m)) continue;
            if (s.key[0] != w && s.key[1] != w && s.key[2] != w) continue;
            int32_t x = -1;
            for (int32_t y : s.key)
                if (y != v && y != w) x = y;
            ev.push_back(kOmega);
            ee.push_back(edge_key(x, kOmega));
        }
        sort_unique(ev);
        sort_unique(ee);
        // w itself is in lk(v) and v in lk(w); neither can be in both
        if (!intersection_within(lv.verts, lw.verts, ev)) return false;
        if (!intersection_within(lv.edges, lw.edges, ee)) return false;
        if (!intersection_within(lv.tris, lw.tris, std::vector<std::array<int32_t, 3>>{})) return false;
    }

    // --- interfaces: the changed triangles stay near the original ---------
    if (!vlabels.empty()) {
        // An edge far below h (a cut through a lattice vertex leaves clusters
        // of nearly coincident vertices) has triangles whose normals are
        // rounding noise: only the distances are checked there.
        const bool tiny = length(pos[v] - pos[w]) < 0.01 * h;
        for (Label L : vlabels) {
            double dv = INFINITY;  // v's old position vs the new triangles of this interface
            for (const IFace& f : vfaces) {
                if (f.label != L) continue;
                if (f.v[0] == w || f.v[1] == w || f.v[2] == w) continue;  // vanishes
                std::array<Vec3, 3> o{pos[f.v[0]], pos[f.v[1]], pos[f.v[2]]}, n = o;
                for (int i = 0; i < 3; ++i)
                    if (f.v[i] == v) n[i] = pos[w];
                if (!new_face_ok(o, n, L, !tiny)) return false;
                dv = std::min(dv, length(closest_on_triangle(pos[v], n[0], n[1], n[2]).point - pos[v]));
            }
            if (dv > tol * h) return false;
        }
    }

    // --- volume-preserving placement of w (optional) -----------------------
    Vec3 w_to = pos[w];
    if (can_place && !place_for_volume(v, w, vlabels[0], moved, moved_mat, before, delta, w_to) && !plain_within_budget)
        return false;

    // --- apply ------------------------------------------------------------
    ++clock;
    touch_star(v);
    touch_star(w);
    const std::vector<int32_t> old_star = star(v);
    for (int32_t t : old_star) kill_tet(t);
    for (std::size_t i = 0; i < moved.size(); ++i) {
        const TetParams p = has_params ? params[moved_from[i]] : TetParams{};
        add_tet(moved[i], moved_mat[i], &p);
    }
    if (w_to != pos[w]) {
        remember_position(w);
        pos[w] = w_to;
        mark_vertex_changed(w);
        for (int32_t t : star(w)) {
            quality[t] = score(tets[t]);
            if (log_touched) changed.push_back(t);
        }
    }
    touch_star(w);
    apply_volume(delta);
    ++st.collapses;
    return true;
}

bool MeshWork::place_for_volume(int32_t v, int32_t w, Label label, const std::vector<Tet>& moved,
                                const std::vector<MaterialId>& moved_mat, double before,
                                std::vector<std::pair<MaterialId, double>>& delta, Vec3& w_to) {
    // w's star after the collapse: its tets without v, and v's moved ones
    std::vector<Tet> after_star;
    std::vector<MaterialId> after_mat;
    for (int32_t t : star(w)) {
        if (tet_has(tets[t], v)) continue;
        after_star.push_back(tets[t]);
        after_mat.push_back(mat[t]);
        before = std::min(before, quality[t]);  // they are touched too
    }
    after_star.insert(after_star.end(), moved.begin(), moved.end());
    after_mat.insert(after_mat.end(), moved_mat.begin(), moved_mat.end());
    // w must lie on this interface only, like v
    std::vector<Label> wl;
    labels_of(w, wl);
    if (wl.size() != 1 || wl[0] != label || after_star.empty()) return false;
    // The collapse changed the first material's volume by dm; each tet's
    // volume is affine in w, so moving w by -G dm / |G|^2 (G: that
    // material's volume gradient at w) gives it back exactly, and the other
    // side's (the star's total is fixed unless w is on the outer boundary,
    // where there is no other side).
    const MaterialId m0 = after_mat[0];
    double dm = 0;
    for (const auto& [m, x] : delta)
        if (m == m0) dm += x;
    Vec3 grad{0, 0, 0};
    for (std::size_t i = 0; i < after_star.size(); ++i) {
        if (after_mat[i] != m0) continue;
        const Tet& k = after_star[i];
        const int j = static_cast<int>(std::find(k.begin(), k.end(), w) - k.begin());
        const Vec3 &a = pos[k[kTetFaces[j][0]]], &b = pos[k[kTetFaces[j][1]]], &c = pos[k[kTetFaces[j][2]]];
        grad -= cross(b - a, c - a) / 6.0;
    }
    const double g2 = dot(grad, grad);
    if (!(g2 > 0) || dm == 0) return false;
    const Vec3 old_w = pos[w], to = old_w - grad * (dm / g2);
    if (length(to - old_w) > tol * h) return false;

    // the plain collapse's minimum over the same tets: the move must not lower it
    double plain = INFINITY;
    for (const Tet& k : after_star) plain = std::min(plain, score(k));
    // the tets around w at `to`: positive, and the minimum no lower
    std::vector<std::pair<MaterialId, double>> more;
    pos[w] = to;
    bool ok = true;
    double after = INFINITY;
    for (std::size_t i = 0; i < after_star.size() && ok; ++i) {
        const double vol = volume(after_star[i]);
        ok = vol > vol_eps;
        after = std::min(after, score(after_star[i]));
    }
    ok = ok && after >= plain && after >= std::min(before, collapse_floor) && after > before + collapse_gain;
    // volume: the collapse's change plus the move's
    if (ok) {
        for (std::size_t i = 0; i < after_star.size(); ++i) {
            const double v1 = volume(after_star[i]);
            pos[w] = old_w;
            more.push_back({after_mat[i], v1 - volume(after_star[i])});
            pos[w] = to;
        }
        std::vector<std::pair<MaterialId, double>> all = delta;
        all.insert(all.end(), more.begin(), more.end());
        ok = volume_ok(all);
    }
    // interfaces: w's triangles after the collapse, before and after the move
    if (ok) {
        // interface faces around w after the collapse (all of `label`),
        // each once: from its only tet, or from its lower material's side
        std::vector<std::array<int32_t, 3>> faces;
        for (std::size_t i = 0; i < after_star.size(); ++i) {
            const Tet& k = after_star[i];
            for (int f = 0; f < 4; ++f) {
                if (k[f] == w) continue;  // face f (opposite vertex f) does not hold w
                const std::array<int32_t, 3> fv{k[kTetFaces[f][0]], k[kTetFaces[f][1]], k[kTetFaces[f][2]]};
                int other = -1;
                for (std::size_t j = 0; j < after_star.size() && other < 0; ++j)
                    if (j != i && tet_has(after_star[j], fv[0]) && tet_has(after_star[j], fv[1]) &&
                        tet_has(after_star[j], fv[2]))
                        other = static_cast<int>(j);
                if (other < 0 || after_mat[other] > after_mat[i]) faces.push_back(fv);
            }
        }
        double dw = INFINITY, dv = INFINITY;
        for (const auto& fv : faces) {
            std::array<Vec3, 3> n{pos[fv[0]], pos[fv[1]], pos[fv[2]]}, o = n;
            for (int i = 0; i < 3; ++i)
                if (fv[i] == w) o[i] = old_w;
            if (!new_face_ok(o, n, label)) {
                ok = false;
                break;
            }
            dw = std::min(dw, length(closest_on_triangle(old_w, n[0], n[1], n[2]).point - old_w));
            dv = std::min(dv, length(closest_on_triangle(pos[v], n[0], n[1], n[2]).point - pos[v]));
        }
        ok = ok && !faces.empty() && dw <= tol * h && dv <= tol * h;
    }
    pos[w] = old_w;
    if (!ok) return false;
    delta.insert(delta.end(), more.begin(), more.end());
    w_to = to;
    return true;
}

}  // namespace strata::improve
