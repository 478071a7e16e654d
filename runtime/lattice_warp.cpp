// Warping lattice vertices onto a level (see lattice_warp.h).
#include "runtime/lattice_warp.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>
#include <span>
#include <tuple>
#include <type_traits>

#include "runtime/huge_pages.h"
#include "runtime/tet_model.h"

namespace strata::detail {
namespace {

struct Candidate {
    int32_t v;
    float t;  // fraction of the edge from v to its nearest crossing
    int32_t u;
};

struct StarRef {
    uint32_t chunk;
    uint32_t index;
};

// Small union-find over the link's local vertex indices (storage reused).
struct Components {
    std::vector<int> parent;
    void reset(int n) {
        parent.resize(static_cast<std::size_t>(n));
        std::iota(parent.begin(), parent.end(), 0);
    }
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
        int max_star = 0;
        for (std::size_t c = 0; c < cands_.size(); ++c) max_star = std::max(max_star, star_begin_[c + 1] - star_begin_[c]);
        const bool small = max_star <= 85;
        if (small) build_links<uint8_t>();
        else build_links<int>();
        std::vector<int32_t> order(cands_.size());
        std::iota(order.begin(), order.end(), 0);
        // (a total order, as the vertices differ: the same for any sort)
        tbb::parallel_sort(order.begin(), order.end(), [&](int32_t a, int32_t b) {
            if (cands_[a].t != cands_[b].t) return cands_[a].t < cands_[b].t;
            return cands_[a].v < cands_[b].v;
        });
        cur_.resize(cands_.size());
        for (std::size_t i = 0; i < cands_.size(); ++i) cur_[i] = cands_[i].v;
        // The order jumps around the lattice: fetch the stars and links a
        // few candidates ahead.
        for (std::size_t i = 0; i < order.size(); ++i) {
            if (i + 6 < order.size()) {
                const int32_t f = order[i + 6];
                const char* p = reinterpret_cast<const char*>(star_tet_.data() + star_begin_[f]);
                const char* e = reinterpret_cast<const char*>(star_tet_.data() + star_begin_[f + 1]);
                for (; p < e; p += 64) __builtin_prefetch(p);
                const std::size_t at = link_at_[static_cast<std::size_t>(f)];
                __builtin_prefetch(link_verts_.data() + at);
                __builtin_prefetch(link_t_.data() + at);
                __builtin_prefetch(link_t_.data() + at + 8);
                if (small) __builtin_prefetch(tris8_.data() + star_begin_[f]);
                else __builtin_prefetch(tris32_.data() + star_begin_[f]);
            }
            if (small) try_warp<uint8_t>(order[i]);
            else try_warp<int>(order[i]);
        }
        // The chunks' tets are read through the copies only, so the warped
        // vertices are replaced there afterwards, in parallel: each slot
        // holds one vertex, so no two candidates write the same one.
        tbb::parallel_for(std::size_t(0), cands_.size(), [&](std::size_t c) {
            const int32_t v = cands_[c].v, id = cur_[c];
            if (id == v) return;
            for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s)
                for (int32_t& x : tet(star_[s]))
                    if (x == v) x = id;
        });
        return st_;
    }

private:
    Tet& tet(const StarRef& r) { return chunks_[r.chunk].tets[r.index]; }
    bool slides(int32_t v) const {
        return acc_.slidable && acc_.keeps_other_levels && acc_.edge_in_interfaces && acc_.slidable(v);
    }
    // Edge (v, u) of candidate c's star lies in v's interfaces (the star's
    // tets as they are now: the copies, translated).
    bool slide_edge(int32_t c, int32_t v, int32_t u) {
        others_.clear();
        for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s) {
            Tet t = star_tet_[s];
            for (int32_t& x : t) x = now(x);
            if (std::find(t.begin(), t.end(), u) == t.end()) continue;
            std::array<int32_t, 2> o{};
            int k = 0;
            for (int32_t x : t)
                if (x != v && x != u) o[k++] = x;
            others_.push_back(o);
        }
        return acc_.edge_in_interfaces(v, u, others_);
    }

    // The link the pinch tests look at: candidate c's whole link, or with
    // a region (WarpAccess::in_region) the link of its star's tets in the
    // region only (a disk where c is on the region's boundary), compacted
    // into `own`.
    template <class I>
    struct PinchLink {
        std::vector<int32_t> verts;
        std::vector<std::array<I, 3>> tris;
        std::vector<int> map;
    };
    template <class I>
    std::tuple<const int32_t*, int, const std::array<I, 3>*, int> pinch_link(int32_t c, PinchLink<I>& own) {
        const int32_t* lverts = link_verts_.data() + link_at_[static_cast<std::size_t>(c)];
        const int nl = link_n_[static_cast<std::size_t>(c)];
        const std::array<I, 3>* ltris = tris<I>().data() + star_begin_[c];
        const int nt = star_begin_[c + 1] - star_begin_[c];
        if (!acc_.in_region) return {lverts, nl, ltris, nt};
        own.verts.clear();
        own.tris.clear();
        own.map.assign(static_cast<std::size_t>(nl), -1);
        for (int m = 0; m < nt; ++m) {
            const StarRef r = star_[star_begin_[c] + m];
            if (!acc_.in_region(chunks_[r.chunk], r.index)) continue;
            std::array<I, 3> t;
            for (int k = 0; k < 3; ++k) {
                int& at = own.map[ltris[m][k]];
                if (at < 0) {
                    at = static_cast<int>(own.verts.size());
                    own.verts.push_back(lverts[ltris[m][k]]);
                }
                t[k] = static_cast<I>(at);
            }
            own.tris.push_back(t);
        }
        return {own.verts.data(), static_cast<int>(own.verts.size()), own.tris.data(), static_cast<int>(own.tris.size())};
    }
    // pinch_link's scratch for a candidate, and for a warped neighbour
    template <class I>
    PinchLink<I>& own_link() {
        if constexpr (std::is_same_v<I, uint8_t>) return own8_;
        else return own32_;
    }
    template <class I>
    PinchLink<I>& other_link() {
        if constexpr (std::is_same_v<I, uint8_t>) return other8_;
        else return other32_;
    }

    // The current id of a vertex of a star's copy, where candidates are
    // stored as -2 - (candidate index): a warped candidate's vertex is
    // replaced by its new one in every tet.
    int32_t now(int32_t x) const { return x >= 0 ? x : cur_[-2 - x]; }

    // Nearest crossings of every lattice vertex within alpha: the least
    // (fraction, far end) per vertex, in vertex order. A least per vertex,
    // so each vertex's is kept in a slot of its own, updated atomically in
    // any order (the same candidates for any thread count), then read out
    // in vertex order: linear, where sorting the crossings was a tenth of
    // the warp (measured). A slot holds the complement of the key
    // (fraction's bits, far end), 0 for none: fractions are not negative,
    // so their bits order as they do.
    void find_candidates() {
        const std::size_t nv = cls_.size();
        std::vector<uint64_t> best;
        reserve_huge(best, nv);
        best.assign(nv, 0);
        auto offer = [&](int32_t v, double t, int32_t u) {
            const float f = static_cast<float>(t) + 0.0f;  // no -0
            const uint64_t key = ~((static_cast<uint64_t>(std::bit_cast<uint32_t>(f)) << 32) | static_cast<uint32_t>(u));
            std::atomic_ref<uint64_t> slot(best[static_cast<std::size_t>(v)]);
            uint64_t cur = slot.load(std::memory_order_relaxed);
            while (key > cur && !slot.compare_exchange_weak(cur, key, std::memory_order_relaxed)) {
            }
        };
        tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
            for (const Tet& t : chunks_[c].tets) {
                if (!crosses(t, cls_.data())) continue;
                for (const auto& e : kTetEdges) {
                    int32_t a = t[e[0]], b = t[e[1]];
                    if (cls_[a] * cls_[b] >= 0) continue;
                    const bool la = a < acc_.warpable_below, lb = b < acc_.warpable_below;
                    const bool sa = !la && slides(a), sb = !lb && slides(b);
                    if (!la && !lb && !sa && !sb) continue;
                    double ta = acc_.crossing(a, b);
                    if ((la || (sa && acc_.keeps_other_levels(a, b, ta))) && ta < alpha_) offer(a, ta, b);
                    if ((lb || (sb && acc_.keeps_other_levels(b, a, 1 - ta))) && 1 - ta < alpha_) offer(b, 1 - ta, a);
                }
            }
        });
        std::size_t total = 0;
        for (uint64_t x : best) total += x != 0;
        cands_.reserve(total);
        for (std::size_t v = 0; v < nv; ++v) {
            if (!best[v]) continue;
            const uint64_t key = ~best[v];
            cands_.push_back({static_cast<int32_t>(v), std::bit_cast<float>(static_cast<uint32_t>(key >> 32)),
                              static_cast<int32_t>(static_cast<uint32_t>(key))});
        }
        st_.candidates = cands_.size();
    }

    // The tets around every candidate, as (chunk, index) lists in that
    // order (CSR), with copies of the tets, gathered per chunk in parallel.
    void build_stars() {
        std::vector<int32_t> cand_of;
        reserve_huge(cand_of, cls_.size());
        cand_of.assign(cls_.size(), -1);
        auto& cand_of_ = cand_of;
        for (std::size_t i = 0; i < cands_.size(); ++i) cand_of_[static_cast<std::size_t>(cands_[i].v)] = static_cast<int32_t>(i);
        // counted, placed (atomic cursors: any order), then each star sorted
        // by (chunk, index): the same lists for any thread count
        std::vector<std::atomic<int32_t>> count(cands_.size() + 1);
        tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
            for (const Tet& t : chunks_[c].tets)
                for (int32_t v : t) {
                    const int32_t k = cand_of_[static_cast<std::size_t>(v)];
                    if (k >= 0) count[static_cast<std::size_t>(k) + 1].fetch_add(1, std::memory_order_relaxed);
                }
        });
        star_begin_.assign(cands_.size() + 1, 0);
        for (std::size_t i = 0; i < cands_.size(); ++i)
            star_begin_[i + 1] = star_begin_[i] + count[i + 1].load(std::memory_order_relaxed);
        for (std::size_t i = 0; i < cands_.size(); ++i) count[i].store(star_begin_[i], std::memory_order_relaxed);
        reserve_huge(star_, static_cast<std::size_t>(star_begin_.back()));
        star_.resize(static_cast<std::size_t>(star_begin_.back()));
        reserve_huge(star_tet_, star_.size());
        star_tet_.resize(star_.size());
        tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
            const auto& tets = chunks_[c].tets;
            for (std::size_t i = 0; i < tets.size(); ++i)
                for (int32_t v : tets[i]) {
                    const int32_t k = cand_of_[static_cast<std::size_t>(v)];
                    if (k < 0) continue;
                    Tet t = tets[i];
                    for (int32_t& x : t) {
                        const int32_t kx = cand_of_[static_cast<std::size_t>(x)];
                        if (kx >= 0) x = -2 - kx;
                    }
                    const int32_t at = count[static_cast<std::size_t>(k)].fetch_add(1, std::memory_order_relaxed);
                    star_[at] = {static_cast<uint32_t>(c), static_cast<uint32_t>(i)};
                    star_tet_[at] = t;
                }
        });
        tbb::parallel_for(std::size_t(0), cands_.size(), [&](std::size_t k) {
            const int32_t b = star_begin_[k], e = star_begin_[k + 1];
            for (int32_t i = b + 1; i < e; ++i) {  // insertion sort: stars are short
                const StarRef r = star_[i];
                const Tet t = star_tet_[i];
                int32_t j = i;
                for (; j > b && (star_[j - 1].chunk > r.chunk ||
                                 (star_[j - 1].chunk == r.chunk && star_[j - 1].index > r.index));
                     --j) {
                    star_[j] = star_[j - 1];
                    star_tet_[j] = star_tet_[j - 1];
                }
                star_[j] = r;
                star_tet_[j] = t;
            }
        });
    }

    // The links of all candidates, computed in parallel before the serial
    // pass (they depend on the star copies only, which never change), so the
    // serial pass only makes the decisions that depend on earlier warps. A
    // candidate's link triangles are at its star's slots (star_begin_); its
    // vertices (as stored in the copies, candidates encoded, see now()) at
    // link_begin_, with room for a closed link's (a sphere: half the
    // triangles + 2); a larger link (open or not a manifold) is appended
    // afterwards, in candidate order. Also whether the link is closed, and
    // the crossing fraction towards each link vertex on the other side
    // (infinity for the others).
    template <class I>
    void build_links() {
        const std::size_t nc = cands_.size();
        std::vector<std::size_t> link_begin_(nc + 1);
        link_begin_[0] = 0;
        for (std::size_t k = 0; k < nc; ++k)
            link_begin_[k + 1] = link_begin_[k] + static_cast<std::size_t>(star_begin_[k + 1] - star_begin_[k]) / 2 + 2;
        const std::size_t room = link_begin_[nc];
        reserve_huge(link_verts_, room);
        link_verts_.resize(room);
        auto& link_tris_ = tris<I>();
        reserve_huge(link_tris_, static_cast<std::size_t>(star_begin_.back()));
        link_tris_.resize(static_cast<std::size_t>(star_begin_.back()));
        link_n_.assign(nc, 0);
        closed_.assign(nc, 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 256), [&](const tbb::blocked_range<std::size_t>& r) {
            ClosedScratch scratch;
            std::vector<int32_t> verts;
            for (std::size_t k = r.begin(); k < r.end(); ++k) {
                const int32_t c = static_cast<int32_t>(k);
                const int nt = star_begin_[c + 1] - star_begin_[c];
                verts.resize(3 * static_cast<std::size_t>(nt));
                std::array<I, 3>* tris = link_tris_.data() + star_begin_[c];
                const int n = link_of(c, verts.data(), tris);
                link_n_[k] = n;
                closed_[k] = closed(n, tris, nt, scratch);
                if (static_cast<std::size_t>(n) <= link_begin_[k + 1] - link_begin_[k])
                    std::copy(verts.begin(), verts.begin() + n, link_verts_.begin() + static_cast<std::ptrdiff_t>(link_begin_[k]));
            }
        });
        // the larger links, at the end (link_at_ says where each link is)
        link_at_.assign(link_begin_.begin(), link_begin_.end() - 1);
        std::vector<int32_t> verts;
        for (std::size_t k = 0; k < nc; ++k) {
            const std::size_t n = static_cast<std::size_t>(link_n_[k]);
            if (n <= link_begin_[k + 1] - link_begin_[k]) continue;
            const int32_t c = static_cast<int32_t>(k);
            verts.resize(3 * static_cast<std::size_t>(star_begin_[c + 1] - star_begin_[c]));
            link_of(c, verts.data(), link_tris_.data() + star_begin_[c]);
            link_at_[k] = link_verts_.size();
            link_verts_.insert(link_verts_.end(), verts.begin(), verts.begin() + static_cast<std::ptrdiff_t>(n));
        }
        // the crossing fractions (candidates' own ids: none has warped yet)
        link_t_.resize(link_verts_.size());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 256), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t k = r.begin(); k < r.end(); ++k) {
                const int32_t v = cands_[k].v;
                for (std::size_t i = link_at_[k], e = i + static_cast<std::size_t>(link_n_[k]); i < e; ++i) {
                    const int32_t x = link_verts_[i], u = x >= 0 ? x : cands_[static_cast<std::size_t>(-2 - x)].v;
                    link_t_[i] = cls_[u] == -cls_[v] ? acc_.crossing(v, u) : INFINITY;
                }
            }
        });
    }

    // The link of candidate c into verts / tris (one triangle per star tet);
    // returns the number of vertices.
    template <class I>
    int link_of(int32_t c, int32_t* verts, std::array<I, 3>* tris) const {
        const int32_t centre = -2 - c;
        int n = 0;
        for (int32_t s = star_begin_[c]; s < star_begin_[c + 1]; ++s) {
            std::array<I, 3>& tri = tris[s - star_begin_[c]];
            int k = 0;
            for (int32_t x : star_tet_[s]) {
                if (x == centre) continue;
                int i = 0;
                while (i < n && verts[i] != x) ++i;
                if (i == n) verts[n++] = x;
                tri[k++] = static_cast<I>(i);
            }
        }
        return n;
    }

    // A closed link (every edge in two triangles): the star is complete.
    struct ClosedScratch {
        std::vector<uint8_t> edge_count;
        std::vector<std::pair<int, int>> edges;
    };
    template <class I>
    static bool closed(int nverts, const std::array<I, 3>* tris, int ntris, ClosedScratch& scratch) {
        const std::span<const std::array<I, 3>> Ltris(tris, static_cast<std::size_t>(ntris));
        auto& edge_count_ = scratch.edge_count;
        const std::size_t n = static_cast<std::size_t>(nverts);
        if (n <= 64) {
            // edge counts in a small matrix (cleared where written)
            edge_count_.resize(64 * 64);
            bool ok = true;
            for (const auto& t : Ltris)
                for (int i = 0; i < 3; ++i) {
                    const int a = t[i], b = t[(i + 1) % 3];
                    uint8_t& k = edge_count_[std::min(a, b) * 64 + std::max(a, b)];
                    if (k < 255) ++k;
                }
            for (const auto& t : Ltris)
                for (int i = 0; i < 3; ++i) {
                    const int a = t[i], b = t[(i + 1) % 3];
                    if (edge_count_[std::min(a, b) * 64 + std::max(a, b)] != 2) ok = false;
                }
            for (const auto& t : Ltris)
                for (int i = 0; i < 3; ++i) {
                    const int a = t[i], b = t[(i + 1) % 3];
                    edge_count_[std::min(a, b) * 64 + std::max(a, b)] = 0;
                }
            return ok;
        }
        auto& edges = scratch.edges;
        edges.clear();
        for (const auto& t : Ltris)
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
    template <class I>
    bool one_level_curve(const int32_t* verts, int n, const std::array<I, 3>* tris, int ntris, int32_t also_zero) {
        auto& cur = cur_cls_;
        cur.resize(static_cast<std::size_t>(n));
        bool any_zero = false;
        for (int i = 0; i < n; ++i) {
            const int32_t x = now(verts[i]);
            cur[i] = (x == also_zero) ? 0 : cls_[x];
            any_zero |= cur[i] == 0;
        }
        if (n <= 32) {
            // bit sets: each class must be connected through the link edges
            // between its own vertices (what the union-find below decides)
            uint32_t adj[32] = {};
            for (int t = 0; t < ntris; ++t)
                for (int i = 0; i < 3; ++i) {
                    const int a = tris[t][i], b = tris[t][(i + 1) % 3];
                    adj[a] |= 1u << b;
                    adj[b] |= 1u << a;
                }
            auto connected = [&](uint32_t set) {
                if (!set) return true;
                uint32_t reach = set & (~set + 1), frontier = reach;
                while (frontier) {
                    const int i = __builtin_ctz(frontier);
                    frontier &= frontier - 1;
                    const uint32_t add = adj[i] & set & ~reach;
                    reach |= add;
                    frontier |= add;
                }
                return reach == set;
            };
            for (int side : {-1, 1}) {
                if (side > 0 && !any_zero) break;
                uint32_t above = 0, below = 0;
                for (int i = 0; i < n; ++i) {
                    const int8_t k = cur[i] ? cur[i] : static_cast<int8_t>(side);
                    (k > 0 ? above : below) |= 1u << i;
                }
                if (!connected(above) || !connected(below)) return false;
            }
            return true;
        }
        for (int side : {-1, 1}) {
            if (side > 0 && !any_zero) break;  // the same sets as counted below
            auto& c = side_;
            c.resize(static_cast<std::size_t>(n));
            for (int i = 0; i < n; ++i) c[i] = cur[i] ? cur[i] : static_cast<int8_t>(side);
            Components& comp = comp_;
            comp.reset(n);
            for (int t = 0; t < ntris; ++t)
                for (int i = 0; i < 3; ++i) {
                    int a = tris[t][i], b = tris[t][(i + 1) % 3];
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

    template <class I>
    void try_warp(int32_t c) {
        const auto& link_tris_ = tris<I>();
        const int32_t v = cur_[c];
        if (cls_[v] == 0) return;
        // the nearest crossing now (neighbours may have been warped); a
        // sliding vertex only along the edges that keep its interfaces
        const bool sliding = v >= acc_.warpable_below;
        // The least (fraction, vertex) over the far ends: the star's other
        // vertices are the link's, each looked at once.
        const int nl = link_n_[static_cast<std::size_t>(c)], nt = star_begin_[c + 1] - star_begin_[c];
        const int32_t* lverts = link_verts_.data() + link_at_[static_cast<std::size_t>(c)];
        const double* lt = link_t_.data() + link_at_[static_cast<std::size_t>(c)];
        const std::array<I, 3>* ltris = link_tris_.data() + star_begin_[c];
        const std::span<const int32_t> Lverts(lverts, static_cast<std::size_t>(nl));
        const std::span<const std::array<I, 3>> Ltris(ltris, static_cast<std::size_t>(nt));
        double best = alpha_;
        int32_t target = -1;
        // (a warped neighbour is on the level, so on neither side; the
        // others' fractions were found in build_links, infinity where not
        // on the other side)
        for (int i = 0; i < nl; ++i) {
            const int32_t x = lverts[i];
            if (x < 0 && cur_[-2 - x] != cands_[-2 - x].v) continue;
            const int32_t u = now(x);
            const double t = lt[i];
            if (!(t < best || (t == best && target >= 0 && u < target))) continue;
            if (sliding && (!acc_.keeps_other_levels(v, u, t) || !slide_edge(c, v, u))) continue;
            best = t, target = u;
        }
        if (target < 0) return;
        if (acc_.keeps_other_levels && !acc_.keeps_other_levels(v, target, best)) {
            ++st_.refused_other_level;
            return;
        }
        if (!closed_[static_cast<std::size_t>(c)]) {
            ++st_.refused_incomplete;
            return;
        }
        // a tet with all four vertices on the level would have no side
        const auto [pverts, pn, ptris, pnt] = pinch_link<I>(c, own_link<I>());
        if (pnt == 0) return;  // in none of the region's tets: nothing to warp for
        for (int i = 0; i < pnt; ++i) {
            const auto& t = ptris[i];
            if (cls_[now(pverts[t[0]])] == 0 && cls_[now(pverts[t[1]])] == 0 && cls_[now(pverts[t[2]])] == 0) {
                ++st_.refused_pinch;
                return;
            }
        }
        if (!one_level_curve(pverts, pn, ptris, pnt, -1)) {
            ++st_.refused_pinch;
            return;
        }
        // warped neighbours must still see one level curve with v on the
        // level (the warped vertices of this pass are the candidates whose
        // id changed; they are on the level)
        for (int32_t zx : Lverts) {
            if (zx >= 0) continue;
            const int32_t k = -2 - zx;
            if (cur_[k] == cands_[k].v) continue;
            const auto [kverts, kn, ktris, knt] = pinch_link<I>(k, other_link<I>());
            if (!one_level_curve(kverts, kn, ktris, knt, v)) {
                ++st_.refused_pinch;
                return;
            }
        }
        const Vec3 pv = acc_.position(v), pu = acc_.position(target);
        const Vec3 p = pv + (pu - pv) * best;
        // the link's positions once each; the star's tets list the link
        // triangle's vertices in their own order around the centre
        auto& lp = link_pos_;
        lp.resize(static_cast<std::size_t>(nl));
        for (int i = 0; i < nl; ++i) lp[i] = acc_.position(now(lverts[i]));
        const int32_t centre = -2 - c;
        for (int32_t s = star_begin_[c], m = 0; s < star_begin_[c + 1]; ++s, ++m) {
            Vec3 q[4];
            const Tet& t = star_tet_[s];
            for (int i = 0, k = 0; i < 4; ++i) q[i] = (t[i] == centre) ? p : lp[ltris[m][k++]];
            if (!(signed_volume(q[0], q[1], q[2], q[3]) > 0)) {
                ++st_.refused_inversion;
                return;
            }
        }
        const int32_t id = acc_.add_vertex(v, target, best);
        if (cls_.size() <= static_cast<std::size_t>(id)) cls_.resize(static_cast<std::size_t>(id) + 1, 0);
        cls_[id] = 0;
        cur_[c] = id;  // the star's tets in the chunks follow after the loop (run())
        ++st_.warped;
    }

    std::vector<TetChunk>& chunks_;
    std::vector<int8_t>& cls_;
    double alpha_;
    const WarpAccess& acc_;
    std::vector<Candidate> cands_;  // sorted by vertex
    std::vector<StarRef> star_;
    std::vector<Tet> star_tet_;     // copies of the star tets, candidates encoded (see now())
    std::vector<int32_t> star_begin_;
    std::vector<int32_t> cur_;                     // current id of each candidate
    // every candidate's link (build_links)
    std::vector<int32_t> link_verts_;
    std::vector<double> link_t_;                 // crossing fraction per link vertex
    std::vector<std::size_t> link_at_;         // where each link's vertices are
    // link triangles (local vertex indices): bytes where every star has at
    // most 85 tets (so a link at most 255 vertices), else ints
    std::vector<std::array<uint8_t, 3>> tris8_;
    std::vector<std::array<int, 3>> tris32_;
    template <class I>
    std::vector<std::array<I, 3>>& tris() {
        if constexpr (std::is_same_v<I, uint8_t>) return tris8_;
        else return tris32_;
    }
    template <class I>
    const std::vector<std::array<I, 3>>& tris() const {
        return const_cast<Warper*>(this)->tris<I>();
    }
    std::vector<int> link_n_;
    std::vector<uint8_t> closed_;
    // scratch reused by every candidate
    std::vector<int8_t> side_, cur_cls_;
    std::vector<Vec3> link_pos_;
    Components comp_;
    std::vector<std::array<int32_t, 2>> others_;  // slide_edge's scratch
    PinchLink<uint8_t> own8_, other8_;  // pinch_link's scratch
    PinchLink<int> own32_, other32_;
    WarpStats st_;
};

}  // namespace

WarpStats warp_to_cut(std::vector<TetChunk>& chunks, std::vector<int8_t>& cls, double alpha, const WarpAccess& access) {
    if (!(alpha > 0)) return {};
    Warper w(chunks, cls, std::min(alpha, 0.49), access);
    return w.run();
}

}  // namespace strata::detail
