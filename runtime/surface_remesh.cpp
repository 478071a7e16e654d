// remesh_surfaces: flips, short-edge collapses and tangential smoothing of
// labelled triangle surfaces, within a distance tolerance of the original
// (see surface_remesh.h).
#include "runtime/surface_remesh.h"

#include <algorithm>
#include <cmath>

#include "runtime/mesh_work.h"
#include "runtime/point_triangle.h"

namespace strata {

double triangle_min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 p[3] = {a, b, c};
    double m = 180;
    for (int i = 0; i < 3; ++i) {
        const Vec3 u = p[(i + 1) % 3] - p[i], v = p[(i + 2) % 3] - p[i];
        const double ang = std::atan2(length(cross(u, v)), dot(u, v)) * 180.0 / M_PI;
        m = std::min(m, ang);
    }
    return m;
}

namespace {

using Tri = std::array<int32_t, 3>;

class Remesher {
public:
    Remesher(LabeledSurface& s, const SurfaceRemeshOptions& o) : s_(s), o_(o) {
        alive_.assign(s.triangles.size(), 1);
        vt_.assign(s.positions.size(), {});
        for (int32_t t = 0; t < static_cast<int32_t>(s.triangles.size()); ++t)
            for (int32_t v : s.triangles[t]) vt_[v].push_back(t);
        // vertices on an edge that is not shared by exactly two triangles of one label stay put
        locked_.assign(s.positions.size(), 0);
        for (int32_t t = 0; t < static_cast<int32_t>(s.triangles.size()); ++t)
            for (int e = 0; e < 3; ++e) {
                int32_t a = s.triangles[t][e], b = s.triangles[t][(e + 1) % 3];
                std::vector<int32_t> et = edge_tris(a, b);
                bool free = et.size() == 2 && s.labels[et[0]] == s.labels[et[1]];
                if (!free) locked_[a] = locked_[b] = 1;
            }
        std::vector<improve::IFace> faces;
        for (std::size_t t = 0; t < s.triangles.size(); ++t) faces.push_back({s.triangles[t], s.labels[t]});
        ref_.build(s.positions, faces, o.h, o.tolerance * o.h * 1.01);
        cos_limit_ = std::cos(o.max_normal_change_deg * M_PI / 180.0);
        tol_ = o.tolerance * o.h;
    }

    SurfaceRemeshStats run() {
        SurfaceRemeshStats st;
        st.min_angle_before_deg = min_angle();
        for (int it = 0; it < o_.iterations; ++it) {
            std::size_t before = st.flips + st.collapses + st.smooths;
            flip_pass(st);
            collapse_pass(st);
            flip_pass(st);
            smooth_pass(st);
            if (st.flips + st.collapses + st.smooths == before) break;
        }
        compact();
        st.min_angle_after_deg = min_angle();
        return st;
    }

private:
    LabeledSurface& s_;
    SurfaceRemeshOptions o_;
    std::vector<char> alive_, locked_;
    std::vector<std::vector<int32_t>> vt_;
    improve::InterfaceReference ref_;
    double cos_limit_ = 0.9, tol_ = 0.1;

    const Vec3& P(int32_t v) const { return s_.positions[v]; }
    double angle(const Tri& t) const { return triangle_min_angle_deg(P(t[0]), P(t[1]), P(t[2])); }
    Vec3 normal(const Tri& t) const { return cross(P(t[1]) - P(t[0]), P(t[2]) - P(t[0])); }

    double min_angle() const {
        double m = 180;
        for (std::size_t t = 0; t < s_.triangles.size(); ++t)
            if (alive_.empty() || t >= alive_.size() || alive_[t]) m = std::min(m, angle(s_.triangles[t]));
        return m;
    }

    std::vector<int32_t> edge_tris(int32_t a, int32_t b) const {
        std::vector<int32_t> r;
        for (int32_t t : vt_[a]) {
            const Tri& k = s_.triangles[t];
            if (k[0] == b || k[1] == b || k[2] == b) r.push_back(t);
        }
        return r;
    }
    bool has_edge(int32_t a, int32_t b) const {
        for (int32_t t : vt_[a]) {
            const Tri& k = s_.triangles[t];
            if (k[0] == b || k[1] == b || k[2] == b) return true;
        }
        return false;
    }
    // does triangle t run a -> b (as opposed to b -> a)?
    bool runs(const Tri& t, int32_t a, int32_t b) const {
        for (int e = 0; e < 3; ++e)
            if (t[e] == a && t[(e + 1) % 3] == b) return true;
        return false;
    }
    int32_t third(const Tri& t, int32_t a, int32_t b) const {
        for (int32_t v : t)
            if (v != a && v != b) return v;
        return -1;
    }
    // A new triangle (normal n, twice its area long) may turn at most the
    // limit from the old one (o) or from the area-weighted normal of the
    // neighbourhood (around); an old triangle far smaller than the new one
    // (a sliver of a cut) has no meaningful normal and only the latter counts.
    // (Either comparison may pass: the old normals of thin triangles are
    // noisy, and a fold still turns the new one against both.)
    bool normal_ok(const Vec3& o, const Vec3& n, const Vec3& around) const {
        const double lo = length(o), ln = length(n);
        if (!(ln > 1e-10 * o_.h * o_.h)) return false;
        if (lo >= 0.05 * ln && dot(o, n) >= cos_limit_ * lo * ln) return true;
        const double la = length(around);
        return la > 0 && dot(around, n) >= cos_limit_ * la * ln;
    }
    Vec3 star_normal(int32_t v) const {
        Vec3 s{0, 0, 0};
        for (int32_t t : vt_[v]) s += normal(s_.triangles[t]);
        return s;
    }
    bool near_reference(const Tri& t, int64_t label) const {
        const Vec3 &a = P(t[0]), &b = P(t[1]), &c = P(t[2]);
        for (const Vec3& p : {(a + b + c) / 3.0, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5})
            if (ref_.distance(p, label) > tol_) return false;
        return true;
    }
    double distance_to(const Vec3& p, const std::vector<Tri>& tris) const {
        double d = INFINITY;
        for (const Tri& t : tris) d = std::min(d, length(closest_on_triangle(p, P(t[0]), P(t[1]), P(t[2])).point - p));
        return d;
    }

    void set_tri(int32_t t, const Tri& k) {
        for (int32_t v : s_.triangles[t]) {
            auto& l = vt_[v];
            l.erase(std::find(l.begin(), l.end(), t));
        }
        s_.triangles[t] = k;
        for (int32_t v : k) vt_[v].push_back(t);
    }
    void kill(int32_t t) {
        for (int32_t v : s_.triangles[t]) {
            auto& l = vt_[v];
            l.erase(std::find(l.begin(), l.end(), t));
        }
        alive_[t] = 0;
    }

    // --- flips ----------------------------------------------------------
    bool try_flip(int32_t a, int32_t b, SurfaceRemeshStats& st) {
        std::vector<int32_t> et = edge_tris(a, b);
        if (et.size() != 2 || s_.labels[et[0]] != s_.labels[et[1]]) return false;
        int32_t t1 = et[0], t2 = et[1];
        if (!runs(s_.triangles[t1], a, b)) std::swap(t1, t2);
        if (!runs(s_.triangles[t1], a, b) || !runs(s_.triangles[t2], b, a)) return false;
        const int32_t c = third(s_.triangles[t1], a, b), d = third(s_.triangles[t2], a, b);
        if (c == d || has_edge(c, d)) return false;
        const Tri n1{a, d, c}, n2{d, b, c};
        const Tri& o1 = s_.triangles[t1];
        const Tri& o2 = s_.triangles[t2];
        const double old_min = std::min(angle(o1), angle(o2));
        const double new_min = std::min(angle(n1), angle(n2));
        if (!(new_min > old_min + 0.01)) return false;
        const Vec3 no1 = normal(o1), no2 = normal(o2);
        for (const Tri& n : {n1, n2}) {
            const Vec3 nn = normal(n);
            // against the quad's area-weighted normal (a sliver's own is noise)
            if (!normal_ok(no1 + no2, nn, no1 + no2)) return false;
            if (!near_reference(n, s_.labels[t1])) return false;
        }
        if (distance_to((P(a) + P(b)) * 0.5, {n1, n2}) > tol_) return false;
        set_tri(t1, n1);
        set_tri(t2, n2);
        ++st.flips;
        return true;
    }
    void flip_pass(SurfaceRemeshStats& st) {
        for (int32_t t = 0; t < static_cast<int32_t>(s_.triangles.size()); ++t) {
            if (!alive_[t]) continue;
            for (int e = 0; e < 3 && alive_[t]; ++e) {
                const Tri k = s_.triangles[t];
                if (try_flip(k[e], k[(e + 1) % 3], st)) break;
            }
        }
    }

    // --- collapses ------------------------------------------------------
    // a merges into b; with `midpoint`, b moves to the middle of the edge
    // (projected onto the original surface), which halves how far the
    // surface moves at a needle on a curved surface.
    bool try_collapse(int32_t a, int32_t b, bool midpoint, SurfaceRemeshStats& st) {
        if (locked_[a] || (midpoint && locked_[b])) return false;
        std::vector<int32_t> et = edge_tris(a, b);
        if (et.size() != 2) return false;
        // link condition: a and b share exactly the two opposite vertices
        std::vector<int32_t> na, nb;
        for (int32_t t : vt_[a])
            for (int32_t v : s_.triangles[t])
                if (v != a) na.push_back(v);
        for (int32_t t : vt_[b])
            for (int32_t v : s_.triangles[t])
                if (v != b) nb.push_back(v);
        std::sort(na.begin(), na.end());
        na.erase(std::unique(na.begin(), na.end()), na.end());
        std::sort(nb.begin(), nb.end());
        nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
        std::vector<int32_t> common;
        std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
        if (common.size() != 2) return false;
        const int64_t label = s_.labels[et[0]];
        const Vec3 old_a = P(a), old_b = P(b);
        Vec3 target = old_b;
        if (midpoint && !ref_.project((old_a + old_b) * 0.5, label, target)) return false;
        // An edge far below h (a cut through a lattice vertex makes clusters
        // of nearly coincident vertices) goes whatever the angles and the
        // noise-level normals of the triangles there say; only topology and
        // the distance to the original surface count.
        const bool tiny = length(old_a - old_b) < 0.01 * o_.h;
        double old_min = 180, new_min = 180;
        std::vector<std::pair<int32_t, Tri>> changed;
        std::vector<Vec3> old_normals;
        std::vector<Tri> fresh;
        const Vec3 around = star_normal(a) + (midpoint ? star_normal(b) : Vec3{0, 0, 0});
        for (int32_t t : vt_[a]) {
            const Tri& k = s_.triangles[t];
            old_min = std::min(old_min, angle(k));
            if (k[0] == b || k[1] == b || k[2] == b) continue;
            Tri n = k;
            for (int32_t& v : n)
                if (v == a) v = b;
            changed.push_back({t, n});
            old_normals.push_back(normal(k));
        }
        if (midpoint)
            for (int32_t t : vt_[b]) {
                const Tri& k = s_.triangles[t];
                old_min = std::min(old_min, angle(k));
                if (k[0] == a || k[1] == a || k[2] == a) continue;
                changed.push_back({t, k});
                old_normals.push_back(normal(k));
            }
        s_.positions[b] = target;
        bool ok = !changed.empty();
        for (std::size_t i = 0; ok && i < changed.size(); ++i) {
            const Tri& n = changed[i].second;
            const Vec3 nn = normal(n);
            if (tiny ? !(length(nn) > 1e-14 * o_.h * o_.h) : !normal_ok(old_normals[i], nn, around)) ok = false;
            else if (!near_reference(n, label)) ok = false;
            new_min = std::min(new_min, angle(n));
            fresh.push_back(n);
        }
        if (ok && !tiny && new_min < old_min) ok = false;
        if (ok && (distance_to(old_a, fresh) > tol_ || distance_to(old_b, fresh) > tol_)) ok = false;
        if (!ok) {
            s_.positions[b] = old_b;
            return false;
        }
        for (int32_t t : et) kill(t);
        for (auto& [t, n] : changed) set_tri(t, n);
        ++st.collapses;
        return true;
    }
    void collapse_pass(SurfaceRemeshStats& st) {
        for (int32_t t = 0; t < static_cast<int32_t>(s_.triangles.size()); ++t) {
            if (!alive_[t]) continue;
            const Tri k = s_.triangles[t];
            int best = 0;
            double bl = INFINITY;
            for (int e = 0; e < 3; ++e) {
                double l = length(P(k[e]) - P(k[(e + 1) % 3]));
                if (l < bl) bl = l, best = e;
            }
            if (bl >= o_.collapse_below * o_.h) continue;  // slivers without a short edge are for flipping
            const int32_t a = k[best], b = k[(best + 1) % 3];
            if (!try_collapse(a, b, false, st) && !try_collapse(b, a, false, st)) try_collapse(a, b, true, st);
        }
    }

    // --- smoothing --------------------------------------------------------
    bool try_smooth(int32_t v, SurfaceRemeshStats& st) {
        if (locked_[v] || vt_[v].empty()) return false;
        const int64_t label = s_.labels[vt_[v][0]];
        Vec3 mean{0, 0, 0};
        int n = 0;
        double old_min = 180;
        std::vector<Vec3> old_normals;
        for (int32_t t : vt_[v]) {
            const Tri& k = s_.triangles[t];
            old_min = std::min(old_min, angle(k));
            old_normals.push_back(normal(k));
            for (int32_t x : k)
                if (x != v) mean += P(x), ++n;
        }
        mean = mean / static_cast<double>(n);
        const Vec3 old = P(v);
        const Vec3 around = star_normal(v);
        for (double step : {1.0, 0.5}) {
            Vec3 p;
            if (!ref_.project(old + (mean - old) * step, label, p)) continue;
            s_.positions[v] = p;
            bool ok = true;
            double new_min = 180;
            std::vector<Tri> star;
            for (std::size_t i = 0; i < vt_[v].size() && ok; ++i) {
                const Tri& k = s_.triangles[vt_[v][i]];
                new_min = std::min(new_min, angle(k));
                if (!normal_ok(old_normals[i], normal(k), around) || !near_reference(k, label)) ok = false;
                star.push_back(k);
            }
            if (ok && new_min > old_min + 0.01 && distance_to(old, star) <= tol_) {
                ++st.smooths;
                return true;
            }
            s_.positions[v] = old;
        }
        return false;
    }
    void smooth_pass(SurfaceRemeshStats& st) {
        for (int32_t v = 0; v < static_cast<int32_t>(s_.positions.size()); ++v) try_smooth(v, st);
    }

    void compact() {
        std::vector<int32_t> remap(s_.positions.size(), -1);
        LabeledSurface out;
        for (std::size_t t = 0; t < s_.triangles.size(); ++t) {
            if (!alive_[t]) continue;
            Tri k = s_.triangles[t];
            for (int32_t& v : k) {
                if (remap[v] < 0) {
                    remap[v] = static_cast<int32_t>(out.positions.size());
                    out.positions.push_back(s_.positions[v]);
                }
                v = remap[v];
            }
            out.triangles.push_back(k);
            out.labels.push_back(s_.labels[t]);
        }
        s_ = std::move(out);
        alive_.assign(s_.triangles.size(), 1);
    }
};

}  // namespace

SurfaceRemeshStats remesh_surfaces(LabeledSurface& s, const SurfaceRemeshOptions& options) {
    if (s.triangles.empty()) return {};
    Remesher r(s, options);
    return r.run();
}

}  // namespace strata
