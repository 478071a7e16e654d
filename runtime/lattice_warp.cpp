// Warping lattice vertices onto a level (see lattice_warp.h).
#include "runtime/lattice_warp.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "runtime/tet_model.h"

namespace strata::detail {
namespace {

struct Candidate {
    int32_t v;
    float t;  // fraction of the edge from v to its nearest crossing
    int32_t u;
};

struct StarRef {
    int32_t cand;
    uint32_t chunk;
    uint32_t index;
};

// Small union-find over the link's local vertex indices.
struct Components {
    std::vector<int> parent;
    explicit Components(int n) : parent(static_cast<std::size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void join(int a, int b) { parent[find(a)] = find(b); }
};

class Warper {
public:
    Warper(std::vector<TetChunk>& chunks, std::vector<int8_t>& cls, double alpha, const WarpAccess& acc)
        : chunks_(chunks), cls_(cls), alpha_(alpha), acc_(acc) {}

    WarpStats run() {
        find_candidates();
        if (cands_.empty()) return st_;
        build_stars();
        std::vector<int32_t> order(cands_.size());
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
            if (cands_[a].t != cands_[b].t) return cands_[a].t < cands_[b].t;
            return cands_[a].v < cands_[b].v;
        });
        cur_.resize(cands_.size());
        for (std::size_t i = 0; i < cands_.size(); ++i) cur_[i] = cands_[i].v;
        for (int32_t c : order) try_warp(c);
        return st_;
    }

private:
    Tet& tet(const StarRef& r) { return chunks_[r.chunk].tets[r.index]; }
    bool slides(int32_t v) const { return acc_.slidable && acc_.keeps_other_levels && acc_.slidable(v); }

    // Nearest crossings of every lattice vertex within alpha (parallel,
    // then sorted: deterministic).
    void find_candidates() {
        std::vector<std::vector<Candidate>> local(chunks_.size());
        tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
            auto& out = local[c];
            for (const Tet& t : chunks_[c].tets) {
                if (!crosses(t, cls_.data())) continue;
                for (const auto& e : kTetEdges) {
                    int32_t a = t[e[0]], b = t[e[1]];
                    if (cls_[a] * cls_[b] >= 0) continue;
                    const bool la = a < acc_.warpable_below, lb = b < acc_.warpable_below;
                    const bool sa = !la && slides(a), sb = !lb && slides(b);
                    if (!la && !lb && !sa && !sb) continue;
                    double ta = acc_.crossing(a, b);
                    if ((la || (sa && acc_.keeps_other_levels(a, b, ta))) && ta < alpha_)
                        out.push_back({a, static_cast<float>(ta), b});
                    if ((lb || (sb && acc_.keeps_other_levels(b, a, 1 - ta))) && 1 - ta < alpha_)
                        out.push_back({b, static_cast<float>(1 - ta), a});
                }
            }
        });
        for (auto& l : local) cands_.insert(cands_.end(), l.begin(), l.end());
        std::sort(cands_.begin(), cands_.end(), [](const Candidate& x, const Candidate& y) {
            if (x.v != y.v) return x.v < y.v;
            if (x.t != y.t) return x.t < y.t;
            return x.u < y.u;
        });
        cands_.erase(std::unique(cands_.begin(), cands_.end(), [](const Candidate& x, const Candidate& y) { return x.v == y.v; }),
                     cands_.end());
        st_.candidates = cands_.size();
    }

    int32_t cand_index(int32_t v) const {
        auto it = std::lower_bound(cands_.begin(), cands_.end(), v, [](const Candidate& c, int32_t x) { return c.v < x; });
        return (it != cands_.end() && it->v == v) ? static_cast<int32_t>(it - cands_.begin()) : -1;
    }

    // The tets around every candidate, as (chunk, index) lists (CSR).
    void build_stars() {
        std::vector<uint8_t> is_cand(cls_.size(), 0);
        for (const auto& c : cands_) is_cand[c.v] = 1;
        std::vector<std::vector<StarRef>> local(chunks_.size());
        tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
            const auto& tets = chunks_[c].tets;
            for (std::size_t i = 0; i < tets.size(); ++i)
                for (int32_t v : tets[i])
                    if (is_cand[v])
                        local[c].push_back({cand_index(v), static_cast<uint32_t>(c), static_cast<uint32_t>(i)});
        });
        std::vector<StarRef> all;
        for (auto& l : local) all.insert(all.end(), l.begin(), l.end());
        std::sort(all.begin(), all.end(), [](const StarRef& a, const StarRef& b) {
            if (a.cand != b.cand) return a.cand < b.cand;
            if (a.chunk != b.chunk) return a.chunk < b.chunk;
            return a.index < b.index;
        });
        star_ = std::move(all);
        star_begin_.assign(cands_.size() + 1, 0);
        for (const auto& r : star_) ++star_begin_[static_cast<std::size_t>(r.cand) + 1];
        for (std::size_t i = 0; i < cands_.size(); ++i) star_begin_[i + 1] += star_begin_[i];
    }

    // The link of candidate c (its star's tets without the centre): local
    // vertices and triangles.
    struct Link {
        std::vector<int32_t> verts;
        std::vector<std::array<int, 3>> tris;
        int local(int32_t id) {
            for (std::size_t i = 0; i < verts.size(); ++i)
                if (verts[i] == id) return static_cast<int>(i);
            verts.push_back(id);
            return static_cast<int>(verts.size()) - 1;
        }
    };
    Link link_of(int32_t c) {
        Link L;
        int32_t centre = cur_[c];
        for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s) {
            const Tet& t = tet(star_[s]);
            std::array<int, 3> tri;
            int k = 0;
            for (int32_t v : t)
                if (v != centre) tri[k++] = L.local(v);
            L.tris.push_back(tri);
        }
        return L;
    }

    // A closed link (every edge in two triangles): the star is complete.
    static bool closed(const Link& L) {
        std::vector<std::pair<int, int>> edges;
        for (const auto& t : L.tris)
            for (int i = 0; i < 3; ++i) {
                int a = t[i], b = t[(i + 1) % 3];
                edges.emplace_back(std::min(a, b), std::max(a, b));
            }
        std::sort(edges.begin(), edges.end());
        for (std::size_t i = 0; i < edges.size();) {
            std::size_t j = i;
            while (j < edges.size() && edges[j] == edges[i]) ++j;
            if (j - i != 2) return false;
            i = j;
        }
        return true;
    }

    // With the centre on the level (and `also_zero` too), are the link's
    // vertices below the level one connected set and those above another,
    // with its vertices on the level counted below, and again counted above?
    bool one_level_curve(const Link& L, int32_t also_zero) const {
        const int n = static_cast<int>(L.verts.size());
        for (int side : {-1, 1}) {
            std::vector<int8_t> c(static_cast<std::size_t>(n));
            for (int i = 0; i < n; ++i) {
                int8_t k = (L.verts[i] == also_zero) ? 0 : cls_[L.verts[i]];
                c[i] = k ? k : static_cast<int8_t>(side);
            }
            Components comp(n);
            for (const auto& t : L.tris)
                for (int i = 0; i < 3; ++i) {
                    int a = t[i], b = t[(i + 1) % 3];
                    if (c[a] == c[b]) comp.join(a, b);
                }
            int roots[2] = {-1, -1};
            for (int i = 0; i < n; ++i) {
                int r = comp.find(i), s = c[i] > 0;
                if (roots[s] < 0) roots[s] = r;
                else if (roots[s] != r) return false;
            }
        }
        return true;
    }

    void try_warp(int32_t c) {
        const int32_t v = cur_[c];
        if (cls_[v] == 0) return;
        // the nearest crossing now (neighbours may have been warped); a
        // sliding vertex only along the edges that keep its interfaces
        const bool sliding = v >= acc_.warpable_below;
        double best = alpha_;
        int32_t target = -1;
        for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s)
            for (int32_t u : tet(star_[s])) {
                if (cls_[u] != -cls_[v]) continue;
                double t = acc_.crossing(v, u);
                if (!(t < best || (t == best && target >= 0 && u < target))) continue;
                if (sliding && !acc_.keeps_other_levels(v, u, t)) continue;
                best = t, target = u;
            }
        if (target < 0) return;
        if (acc_.keeps_other_levels && !acc_.keeps_other_levels(v, target, best)) {
            ++st_.refused_other_level;
            return;
        }
        Link L = link_of(c);
        if (!closed(L)) {
            ++st_.refused_incomplete;
            return;
        }
        // a tet with all four vertices on the level would have no side
        for (const auto& t : L.tris)
            if (cls_[L.verts[t[0]]] == 0 && cls_[L.verts[t[1]]] == 0 && cls_[L.verts[t[2]]] == 0) {
                ++st_.refused_pinch;
                return;
            }
        if (!one_level_curve(L, -1)) {
            ++st_.refused_pinch;
            return;
        }
        // warped neighbours must still see one level curve with v on the level
        for (int32_t z : L.verts) {
            if (cls_[z] != 0) continue;
            auto it = warped_.find(z);
            if (it == warped_.end()) continue;
            if (!one_level_curve(link_of(it->second), v)) {
                ++st_.refused_pinch;
                return;
            }
        }
        const Vec3 pv = acc_.position(v), pu = acc_.position(target);
        const Vec3 p = pv + (pu - pv) * best;
        for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s) {
            Vec3 q[4];
            const Tet& t = tet(star_[s]);
            for (int i = 0; i < 4; ++i) q[i] = (t[i] == v) ? p : acc_.position(t[i]);
            if (!(signed_volume(q[0], q[1], q[2], q[3]) > 0)) {
                ++st_.refused_inversion;
                return;
            }
        }
        const int32_t id = acc_.add_vertex(v, target, best);
        if (cls_.size() <= static_cast<std::size_t>(id)) cls_.resize(static_cast<std::size_t>(id) + 1, 0);
        cls_[id] = 0;
        for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s)
            for (int32_t& x : tet(star_[s]))
                if (x == v) x = id;
        cur_[c] = id;
        warped_.emplace(id, c);
        ++st_.warped;
    }

    std::vector<TetChunk>& chunks_;
    std::vector<int8_t>& cls_;
    double alpha_;
    const WarpAccess& acc_;
    std::vector<Candidate> cands_;  // sorted by vertex
    std::vector<StarRef> star_;
    std::vector<int32_t> star_begin_;
    std::vector<int32_t> cur_;                     // current id of each candidate
    std::unordered_map<int32_t, int32_t> warped_;  // new vertex -> candidate
    WarpStats st_;
};

}  // namespace

WarpStats warp_to_cut(std::vector<TetChunk>& chunks, std::vector<int8_t>& cls, double alpha, const WarpAccess& access) {
    if (!(alpha > 0)) return {};
    Warper w(chunks, cls, std::min(alpha, 0.49), access);
    return w.run();
}

}  // namespace strata::detail
