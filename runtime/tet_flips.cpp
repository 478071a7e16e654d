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
#include "runtime/polygon_triangulation.h"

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
    const int32_t t1 = face_neighbour(t, f);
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
    // Edge removal (Shewchuk 2002): the tets around a-b are replaced by a
    // triangulation of the ring of their other vertices, each ring triangle
    // (x, y, z) coned to a and to b. Around an interface edge each
    // material's side of the ring is triangulated on its own, both closed by
    // the new edge between the two interface faces' far vertices; a side
    // holding a single tet gives it up to the other side (the interface
    // moves across it). On the outer boundary the ring is open and the new
    // edge joins its ends.
    const int32_t a = tets[t][kTetEdges[e][0]], b = tets[t][kTetEdges[e][1]];
    constexpr int kMax = 8;
    int32_t around[kMax], from[kMax], to[kMax];
    int k = 0;
    for (int32_t s : star(a)) {
        if (!tet_has(tets[s], b)) continue;
        if (k == kMax) return false;
        int32_t o[2], n = 0;
        for (int32_t x : tets[s])
            if (x != a && x != b) o[n++] = x;
        if (!even_order(tets[s], a, b, o[0], o[1])) std::swap(o[0], o[1]);
        around[k] = s, from[k] = o[0], to[k] = o[1];
        ++k;
    }
    // Failed before with none of the ring's vertices changed since (see
    // edge_failed_): it fails again.
    if (k == 0) return false;
    int edge_of[kMax];  // a-b's local edge in around[i]
    uint32_t newest = std::max(vertex_changed_[a], vertex_changed_[b]);
    for (int i = 0; i < k; ++i) {
        const Tet& q = tets[around[i]];
        int x = 0, y = 0;
        while (q[x] != a) ++x;
        while (q[y] != b) ++y;
        edge_of[i] = kEdgeOf[x][y];
        newest = std::max({newest, vertex_changed_[from[i]], vertex_changed_[to[i]]});
    }
    for (int i = 0; i < k && opt.reuse_answers; ++i) {
        const uint32_t when = edge_failed_[around[i]][edge_of[i]];
        if (when != 0 && newest <= when) return false;
    }
    // a failure of the ring alone, remembered on each of its tets
    auto fail = [&] {
        for (int i = 0; i < k; ++i) edge_failed_[around[i]][edge_of[i]] = clock;
        return false;
    };
    // walk the ring: from a vertex nobody points to (open ring), or from[0]
    int start = 0;
    bool open = false;
    for (int i = 0; i < k; ++i) {
        bool pointed = false;
        for (int j = 0; j < k; ++j) pointed |= to[j] == from[i];
        if (!pointed) start = i, open = true;
    }
    int32_t ring[kMax + 1] = {}, rt[kMax] = {};
    MaterialId rm[kMax];  // material of the tet (a, b, ring[i], ring[i+1])
    for (int step = 0, cur = start; step < k; ++step) {
        if (cur < 0) return fail();  // not a single fan around the edge
        ring[step] = from[cur];
        rm[step] = mat[around[cur]];
        rt[step] = around[cur];
        if (step + 1 == k) ring[k] = to[cur];
        int next = -1;
        for (int j = 0; j < k; ++j)
            if (from[j] == to[cur]) next = j;
        cur = next;
    }
    if (!open && ring[k] != ring[0]) return fail();

    // The sides: runs of one material along the ring.
    struct Side {
        int first = 0, count = 0;  // tets ring[first .. first+count-1] (mod k)
        MaterialId m = kNoMaterial;
    };
    std::vector<Side> sides;
    if (open) {
        for (int i = 1; i < k; ++i)
            if (rm[i] != rm[0]) return fail();  // an edge where interfaces meet the boundary
        sides.push_back({0, k, rm[0]});
    } else {
        int changes = 0, c0 = -1;
        for (int i = 0; i < k; ++i)
            if (rm[i] != rm[(i + k - 1) % k]) ++changes, c0 = c0 < 0 ? i : c0;
        if (changes == 0) {
            sides.push_back({0, k, rm[0]});
        } else if (changes == 2) {
            int c1 = -1;
            for (int i = c0 + 1; i < k; ++i)
                if (rm[i] != rm[i - 1]) c1 = i;
            sides.push_back({c0, c1 - c0, rm[c0]});
            sides.push_back({c1, k - (c1 - c0), rm[c1 % k]});
        } else {
            return fail();  // interfaces meet at this edge
        }
    }
    const bool interior = !open && sides.size() == 1;
    const bool moves_interface = !interior;
    if (interior && k < 3) return fail();
    double before = INFINITY;
    for (int i = 0; i < k; ++i) before = std::min(before, quality[around[i]]);

    // the new edge of an interface or boundary flip, and whether it is allowed
    int32_t c = -1, d = -1;
    if (moves_interface) {
        c = ring[sides[0].first];
        d = open ? ring[k] : ring[(sides[0].first + sides[0].count) % k];
        bool single = false;
        for (const Side& sd : sides) single |= sd.count == 1;
        if (!single) {
            if (has_edge(c, d)) return fail();
        } else {
            // a side gives up its only tet, whose edge c-d then lies on the
            // interface: it must not lie on one already
            std::vector<StarFace> fc;
            star_faces(c, fc);
            for (const StarFace& f : fc)
                if ((f.key[0] == d || f.key[1] == d || f.key[2] == d) && f.interface(mat)) return fail();
            if (open && k == 1 && sides.size() == 1) {
                // removing the only tet must leave its region's other tets
                // at a and b (else a or b would be left dangling)
                if (star(a).size() < 2 || star(b).size() < 2) return fail();
            }
        }
    }

    // triangulate each side
    struct Built {
        std::vector<Tet> tets;
        std::vector<MaterialId> mats;
        double value = INFINITY;
    } built;
    for (const Side& sd : sides) {
        std::vector<int32_t> P;
        const int nv = interior ? k : sd.count + 1;
        for (int i = 0; i < nv; ++i) P.push_back(ring[(sd.first + i) % (open ? k + 1 : k)]);
        if (interior) P.resize(k);
        // a side of one tet has nothing to fill: its tet goes to the other side
        if (nv == 2) continue;
        const int s = static_cast<int>(P.size());
        std::vector<signed char> diag(s * s, -1);  // cached "new edge allowed"
        auto diagonal_ok = [&](int i, int j) {
            signed char& x = diag[i * s + j];
            if (x < 0) x = has_edge(P[i], P[j]) ? 0 : 1;
            return x == 1;
        };
        auto tri = [&](int i, int kk, int j, double bound) -> double {
            Tet t1{P[i], P[kk], P[j], b}, t2{P[i], P[j], P[kk], a};
            if (!(volume(t1) > vol_eps) || !(volume(t2) > vol_eps)) return -INFINITY;
            const double q1 = score(t1);
            if (!(q1 > bound)) return q1;
            return std::min(q1, score(t2));
        };
        PolygonTriangulation pt = triangulate_polygon(s, before + kGain, tri, diagonal_ok);
        if (!(pt.value > before + kGain)) return fail();
        built.value = std::min(built.value, pt.value);
        for (const auto& x : pt.tris) {
            built.tets.push_back({P[x[0]], P[x[1]], P[x[2]], b});
            built.tets.push_back({P[x[0]], P[x[2]], P[x[1]], a});
            built.mats.push_back(sd.m);
            built.mats.push_back(sd.m);
        }
        // a one-tet side's tet joins the other side
    }
    if (!(built.value > before + kGain)) return fail();

    std::vector<std::pair<MaterialId, double>> delta;
    if (moves_interface) {
        for (std::size_t i = 0; i < built.tets.size(); ++i) delta.push_back({built.mats[i], volume(built.tets[i])});
        for (int i = 0; i < k; ++i) delta.push_back({rm[i], -volume(tets[rt[i]])});
        if (!volume_ok(delta)) return false;
        const Label label = make_label(sides[0].m, open ? kNoMaterial : sides[1].m);
        // orient every triangle away from the first side: a point inside it
        const Tet& t0 = tets[rt[sides[0].first]];
        const Vec3 inside = (pos[t0[0]] + pos[t0[1]] + pos[t0[2]] + pos[t0[3]]) / 4.0;
        auto oriented = [&](int32_t x, int32_t y, int32_t z) {
            std::array<Vec3, 3> tr{pos[x], pos[y], pos[z]};
            if (dot(cross(tr[1] - tr[0], tr[2] - tr[0]), inside - tr[0]) > 0) std::swap(tr[1], tr[2]);
            return tr;
        };
        const std::array<Vec3, 3> old_tris[2] = {oriented(a, b, c), oriented(a, b, d)};
        const std::array<Vec3, 3> new_tris[2] = {oriented(c, d, a), oriented(c, d, b)};
        for (const auto& nt : new_tris) {
            const Vec3 nn = cross(nt[1] - nt[0], nt[2] - nt[0]);
            auto facing = [&](const std::array<Vec3, 3>& o) { return dot(cross(o[1] - o[0], o[2] - o[0]), nn); };
            const auto& o = facing(old_tris[0]) >= facing(old_tris[1]) ? old_tris[0] : old_tris[1];
            if (!new_face_ok(o, nt, label)) return false;
        }
        const Vec3 mid = (pos[a] + pos[b]) * 0.5;
        double dist = std::min(point_triangle_distance(mid, new_tris[0][0], new_tris[0][1], new_tris[0][2]),
                               point_triangle_distance(mid, new_tris[1][0], new_tris[1][1], new_tris[1][2]));
        if (dist > tol * h) return false;
    }

    std::vector<TetParams> ps(k);
    for (int i = 0; i < k; ++i) ps[i] = has_params ? params[rt[i]] : TetParams{};
    ++clock;
    for (int i = 0; i < k; ++i) {
        touch_tet(tets[rt[i]]);
        kill_tet(rt[i]);
    }
    for (std::size_t i = 0; i < built.tets.size(); ++i) {
        const TetParams* q = &ps[0];  // parameters from an old tet of the same material
        for (int j = 0; j < k; ++j)
            if (rm[j] == built.mats[i]) q = &ps[j];
        add_tet(built.tets[i], built.mats[i], q);
        touch_tet(built.tets[i]);
    }
    apply_volume(delta);
    if (interior && k == 3) ++st.flips_32;
    else if (interior && k == 4) ++st.flips_44;
    else if (open && k == 2) ++st.flips_22;
    else ++st.edge_removals;
    return true;
}

}  // namespace strata::improve
