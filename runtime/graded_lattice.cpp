// Graded lattice by newest-vertex bisection of a Kuhn triangulation (see
// graded_lattice.h for the method and its references).
//
// Bisection rule (Maubach 1995, n = 3): a tet (x0, x1, x2, x3) of generation
// g has tag d = 3 - g mod 3 and refinement edge x0-x_d; with z its midpoint
// the children are (x0..x_{d-1}, z, x_{d+1}..x3) and (x1..x_d, z,
// x_{d+1}..x3), generation g + 1. Starting from the Kuhn tets of a cube
// ordered along their axis path (x0 the cube's low corner, x3 its high
// corner, tag 3) the first bisection splits the main diagonal, the second a
// face diagonal, the third a cube edge, giving the (reflected) Kuhn tets of
// the half-size cubes; the uniform refinements are conforming.
//
// Bookkeeping rests on one fact of this hierarchy: two different edges of
// its tets never share a midpoint (the midpoint's coordinates fix the
// edge's length class, and edges of one class coexist in a conforming
// uniform refinement, where they cannot cross). So "edge (a, b) has been
// bisected" is "the lattice point (a + b) / 2 is marked", and the marks are
// one bit per vertex of the lattice extended to whole coarse cubes and
// blocks.
//
// Work is organised by blocks of 2^B lattice cells (B = 3 unless the
// lattice is huge or tiny): every tet of level < B, or of level B and step 0
// (a Kuhn tet of one block), belongs to the block holding it; the few
// coarser ones ("top" tets, only when L > B) form one list handled
// serially. Each list keeps its leaves in depth-first order of their trees
// (tets a top tet hands down to a block are appended in the order the
// serial top pass makes them), so the output order does not depend on when
// a leaf was split. Two kinds of sweep alternate:
//  - predicate sweep: leaves not yet asked are asked; Refine -> bisect and
//    ask the children (depth first); tets sticking out of the box are
//    bisected unasked, those wholly outside dropped;
//  - closure sweeps: a leaf with a marked edge is bisected (children checked
//    at once), repeated per list until it is closed against the marks it
//    sees; marks made elsewhere become visible only between sweeps and make
//    the blocks around them dirty for the next sweep, until a sweep marks
//    nothing new.
// Every sweep reads marks published before it began and each list is worked
// on sequentially, so results, their order and the statistics are the same
// for any thread count. The closure's result is the unique coarsest
// conforming refinement of what the predicate asked for; it terminates
// (Maubach's theorem; in any case it stays within the uniform refinement of
// the finest level present).
#include "runtime/graded_lattice.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <memory>

#include "runtime/errors.h"
#include "runtime/progress.h"

namespace strata {
namespace {

enum : uint8_t { kUnasked, kKeep, kDrop };

struct Node {
    uint32_t v[4];  // extended-lattice vertex ids, bisection order
    uint8_t gen;    // bisections from the coarse Kuhn tet
    uint8_t state;  // kUnasked / kKeep / kDrop
};

// A list of leaves worked on by one task at a time: a block, or the top.
struct Unit {
    std::vector<Node> leaves;     // depth-first order of their trees
    std::vector<uint32_t> fresh;  // marks made in the last sweep, to publish
    bool unasked = false;         // has kUnasked leaves
};

struct Counters {
    std::size_t calls = 0, splits = 0;
};

// The marks a unit made in the current sweep (an open-addressing set; the
// sweep must see them before they are published). Clearing costs only what
// was inserted.
class MarkSet {
public:
    bool empty() const { return keys_.empty(); }
    bool contains(uint32_t z) const {
        if (keys_.empty()) return false;
        for (std::size_t s = slot(z);; s = (s + 1) & mask_) {
            if (slots_[s] == z) return true;
            if (slots_[s] == kEmpty) return false;
        }
    }
    bool insert(uint32_t z) {
        if (2 * (keys_.size() + 1) > slots_.size()) grow();
        std::size_t s = slot(z);
        for (; slots_[s] != kEmpty; s = (s + 1) & mask_)
            if (slots_[s] == z) return false;
        slots_[s] = z;
        keys_.push_back(z);
        return true;
    }
    void clear() {
        // Find every key's slot while the probe chains are intact, then empty them.
        for (uint32_t& z : keys_) {
            std::size_t s = slot(z);
            while (slots_[s] != z) s = (s + 1) & mask_;
            z = static_cast<uint32_t>(s);
        }
        for (uint32_t s : keys_) slots_[s] = kEmpty;
        keys_.clear();
    }

private:
    static constexpr uint32_t kEmpty = UINT32_MAX;  // never an id (the extended lattice has < 2^32 vertices)
    std::size_t slot(uint32_t z) const { return (static_cast<uint64_t>(z) * 0x9E3779B97F4A7C15ull >> 32) & mask_; }
    void grow() {
        std::size_t n = std::max<std::size_t>(64, 2 * slots_.size());
        slots_.assign(n, kEmpty);
        mask_ = n - 1;
        for (uint32_t z : keys_) {
            std::size_t s = slot(z);
            while (slots_[s] != kEmpty) s = (s + 1) & mask_;
            slots_[s] = z;
        }
    }
    std::vector<uint32_t> slots_, keys_;
    std::size_t mask_ = 0;
};

class Generator {
public:
    Generator(int nx, int ny, int nz, const TetPredicate& pred, const GradedLatticeOptions& opt)
        : n_{nx, ny, nz}, pred_(pred), opt_(opt) {}
    std::vector<Tet> run(GradedLatticeStats& st);

private:
    std::array<int, 3> coords(uint32_t id) const {
        uint32_t r = id / ext_[0];
        return {static_cast<int>(id - r * ext_[0]), static_cast<int>(r % ext_[1]), static_cast<int>(r / ext_[1])};
    }
    uint32_t id_of(int i, int j, int k) const {
        return static_cast<uint32_t>(i + static_cast<uint64_t>(ext_[0]) * (j + static_cast<uint64_t>(ext_[1]) * k));
    }
    bool marked(uint32_t m) const { return (marks_[m >> 6].load(std::memory_order_relaxed) >> (m & 63)) & 1; }
    bool finest(const Node& t) const { return t.gen == 3 * L_; }
    int level(const Node& t) const { return L_ - t.gen / 3; }
    bool is_top(const Node& t) const { return t.gen < block_gen_; }
    std::size_t block_index(int bi, int bj, int bk) const {
        return bi + static_cast<std::size_t>(mb_[0]) * (bj + static_cast<std::size_t>(mb_[1]) * bk);
    }
    // The block of a tet of block size or finer: the one holding its lowest corner.
    std::size_t block_of(const Node& t) const {
        std::array<int, 3> lo = coords(t.v[0]);
        for (int q = 1; q < 4; ++q) {
            auto x = coords(t.v[q]);
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]);
        }
        return block_index(lo[0] >> B_, lo[1] >> B_, lo[2] >> B_);
    }

    void choose_levels();
    void init_roots();
    // Bisects t (not finest) into a, b and records the refinement midpoint.
    void bisect(const Node& t, Node& a, Node& b, Unit& u, MarkSet& local);
    // A top tet's child that fits a block goes to that block (serial top pass only).
    bool hand_down(const Node& c, bool closure);
    void ask(const Node& t, Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n);
    bool has_marked_edge(const Node& t, const MarkSet& local) const;
    void close(const Node& t, Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n);
    void ask_unit(Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n);
    void close_unit(Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n);
    void predicate_sweep(Progress* progress);
    void closure_sweep(const std::vector<uint32_t>& list);
    // Sets the unit's fresh marks, dirtying the blocks around each (all but
    // `own`, a block closed against its own marks already). Returns how many.
    std::size_t publish(Unit& u, std::size_t own);
    std::size_t publish_all(const std::vector<uint32_t>& list, bool own_closed);
    std::vector<Tet> output(GradedLatticeStats& st, Progress* progress);

    static constexpr std::size_t kNone = ~std::size_t(0);
    const int n_[3];
    const TetPredicate& pred_;
    GradedLatticeOptions opt_;
    int L_ = 0, B_ = 0;             // coarse cubes of 2^L cells, blocks of 2^B
    int mr_[3] = {1, 1, 1};         // coarse cubes per axis
    int mb_[3] = {1, 1, 1};         // blocks per axis
    uint8_t block_gen_ = 0;         // generation of a block's Kuhn tets, 3 (L - B); 0 if L <= B
    uint32_t ext_[3] = {1, 1, 1};   // extended lattice vertex counts
    std::vector<Unit> blocks_;
    Unit top_;
    std::unique_ptr<std::atomic<uint64_t>[]> marks_;
    std::unique_ptr<std::atomic<uint8_t>[]> dirty_;
    std::atomic<std::size_t> calls_{0}, splits_{0};
};

void Generator::choose_levels() {
    int maxc = std::max({n_[0], n_[1], n_[2]}) - 1;
    int need = 0;
    while ((1 << need) < maxc) ++need;
    L_ = std::min(std::clamp(opt_.coarsest_level, 0, 15), need);
    // Blocks of 8 cells (fewer if the lattice is smaller), larger if that
    // makes more than 2^18 of them; a block holds several coarse cubes if L < B.
    auto blocks = [&](int B) {
        uint64_t count = 1;
        for (int a = 0; a < 3; ++a) count *= static_cast<uint64_t>((n_[a] - 1 + (1 << B) - 1) >> B);
        return count;
    };
    B_ = std::min(3, need);
    while (B_ < std::min(need, 6) && blocks(B_) > (uint64_t(1) << 18)) ++B_;
    // The lattice extended to whole cubes and blocks must have < 2^32
    // vertices (32-bit ids); shrink the larger of the two until it does
    // (L = B = 0: the lattice itself, < 2^31).
    for (;;) {
        const int E = std::max(L_, B_);
        uint64_t size = 1;
        for (int a = 0; a < 3; ++a) {
            ext_[a] = (static_cast<uint32_t>((n_[a] - 1 + (1 << E) - 1) >> E) << E) + 1;
            size *= ext_[a];
        }
        if (size < (uint64_t(1) << 32) || E == 0) break;
        if (L_ >= B_) --L_;
        else --B_;
    }
    for (int a = 0; a < 3; ++a) {
        mr_[a] = static_cast<int>((ext_[a] - 1) >> L_);
        mb_[a] = static_cast<int>((ext_[a] - 1) >> B_);
    }
    block_gen_ = static_cast<uint8_t>(3 * std::max(0, L_ - B_));
}

void Generator::init_roots() {
    blocks_.resize(static_cast<std::size_t>(mb_[0]) * mb_[1] * mb_[2]);
    static const int kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    // The six Kuhn tets of the coarse cube (ci, cj, ck).
    auto make = [&](int ci, int cj, int ck, Node* out) {
        const int S = 1 << L_;
        for (int p = 0; p < 6; ++p) {
            int x[3] = {ci * S, cj * S, ck * S};
            Node& t = out[p];
            t.v[0] = id_of(x[0], x[1], x[2]);
            for (int s = 0; s < 3; ++s) {
                x[kPerm[p][s]] += S;
                t.v[s + 1] = id_of(x[0], x[1], x[2]);
            }
            t.gen = 0;
            t.state = kUnasked;
        }
    };
    if (L_ <= B_) {  // each block holds (2^(B-L))^3 coarse cubes, in k, j, i order
        const int r = 1 << (B_ - L_);
        tbb::parallel_for(std::size_t(0), blocks_.size(), [&](std::size_t b) {
            int bi = static_cast<int>(b % mb_[0]), bj = static_cast<int>((b / mb_[0]) % mb_[1]),
                bk = static_cast<int>(b / (static_cast<std::size_t>(mb_[0]) * mb_[1]));
            Unit& u = blocks_[b];
            u.leaves.resize(6 * static_cast<std::size_t>(r) * r * r);
            Node* out = u.leaves.data();
            for (int k = 0; k < r; ++k)
                for (int j = 0; j < r; ++j)
                    for (int i = 0; i < r; ++i, out += 6) make(bi * r + i, bj * r + j, bk * r + k, out);
            u.unasked = true;
        });
    } else {
        const std::size_t roots = static_cast<std::size_t>(mr_[0]) * mr_[1] * mr_[2];
        top_.leaves.resize(6 * roots);
        for (std::size_t c = 0; c < roots; ++c)
            make(static_cast<int>(c % mr_[0]), static_cast<int>((c / mr_[0]) % mr_[1]),
                 static_cast<int>(c / (static_cast<std::size_t>(mr_[0]) * mr_[1])), &top_.leaves[6 * c]);
        top_.unasked = true;
    }
}

void Generator::bisect(const Node& t, Node& a, Node& b, Unit& u, MarkSet& local) {
    const int d = 3 - t.gen % 3;
    const uint32_t z = static_cast<uint32_t>((static_cast<uint64_t>(t.v[0]) + t.v[d]) / 2);
    for (int i = 0; i < d; ++i) a.v[i] = t.v[i], b.v[i] = t.v[i + 1];
    a.v[d] = b.v[d] = z;
    for (int i = d + 1; i < 4; ++i) a.v[i] = b.v[i] = t.v[i];
    a.gen = b.gen = static_cast<uint8_t>(t.gen + 1);
    a.state = b.state = kUnasked;
    if (!marked(z) && local.insert(z)) u.fresh.push_back(z);
}

bool Generator::hand_down(const Node& c, bool closure) {
    if (is_top(c)) return false;
    std::size_t b = block_of(c);
    blocks_[b].leaves.push_back(c);
    blocks_[b].unasked = true;
    if (closure) dirty_[b].store(1, std::memory_order_relaxed);  // check it against the marks this pass
    return true;
}

void Generator::ask(const Node& t, Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n) {
    LatticeTet lt;
    for (int q = 0; q < 4; ++q) lt.v[q] = coords(t.v[q]);
    bool sticks_out = false;
    for (int a = 0; a < 3; ++a) {
        int outside = 0;
        for (int q = 0; q < 4; ++q) {
            if (lt.v[q][a] > n_[a] - 1) sticks_out = true;
            if (lt.v[q][a] >= n_[a] - 1) ++outside;
        }
        // All four on or beyond the box's far face (a tet is never flat):
        // wholly outside, dropped unasked. Finest tets lie in one lattice
        // cell, so one sticking out always ends here.
        if (outside == 4) return;
    }
    if (!sticks_out) {
        lt.level = level(t);
        lt.step = t.gen % 3;
        CellVerdict v = pred_(lt);
        ++n.calls;
        if (v != CellVerdict::Refine || finest(t)) {
            Node k = t;
            k.state = (v == CellVerdict::Drop) ? kDrop : kKeep;
            out.push_back(k);
            return;
        }
    }
    Node a, b;
    bisect(t, a, b, u, local);
    ++n.splits;
    for (const Node* c : {&a, &b})
        if (!(top && hand_down(*c, false))) ask(*c, u, top, out, local, n);
}

bool Generator::has_marked_edge(const Node& t, const MarkSet& local) const {
    if (finest(t)) return false;  // edges of one cell: no lattice midpoints
    static const int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    // Vertices of level >= 2 tets, and of Kuhn tets of 2-cell cubes, are
    // even lattice points: every edge has a lattice midpoint. Otherwise
    // check the coordinates' parity.
    const bool all_even = level(t) >= 2 || t.gen % 3 == 0;
    std::array<std::array<int, 3>, 4> x{};
    if (!all_even)
        for (int q = 0; q < 4; ++q) x[q] = coords(t.v[q]);
    for (const auto& e : kEdges) {
        if (!all_even && (((x[e[0]][0] ^ x[e[1]][0]) | (x[e[0]][1] ^ x[e[1]][1]) | (x[e[0]][2] ^ x[e[1]][2])) & 1))
            continue;
        uint32_t z = static_cast<uint32_t>((static_cast<uint64_t>(t.v[e[0]]) + t.v[e[1]]) / 2);
        if (marked(z) || local.contains(z)) return true;
    }
    return false;
}

void Generator::close(const Node& t, Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n) {
    if (!has_marked_edge(t, local)) {
        if (t.state == kUnasked) u.unasked = true;
        out.push_back(t);
        return;
    }
    Node a, b;
    bisect(t, a, b, u, local);
    ++n.splits;
    for (const Node* c : {&a, &b})
        if (!(top && hand_down(*c, true))) close(*c, u, top, out, local, n);
}

void Generator::ask_unit(Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n) {
    local.clear();
    out.clear();
    u.unasked = false;
    for (const Node& t : u.leaves)
        if (t.state == kUnasked) ask(t, u, top, out, local, n);
        else out.push_back(t);
    u.leaves.assign(out.begin(), out.end());
}

void Generator::close_unit(Unit& u, bool top, std::vector<Node>& out, MarkSet& local, Counters& n) {
    local.clear();
    // Repeat until a pass over the leaves splits nothing: a split may mark
    // an edge of a leaf passed earlier.
    for (;;) {
        std::size_t before = n.splits;
        out.clear();
        for (const Node& t : u.leaves) close(t, u, top, out, local, n);
        if (n.splits == before) break;
        u.leaves.assign(out.begin(), out.end());
    }
}

void Generator::predicate_sweep(Progress* progress) {
    {
        MarkSet local;
        std::vector<Node> out;
        Counters n;
        if (top_.unasked) ask_unit(top_, true, out, local, n);  // serial: it hands tets down to blocks
        calls_ += n.calls;
        splits_ += n.splits;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks_.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        MarkSet local;
        std::vector<Node> out;
        Counters n;
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
            Unit& u = blocks_[c];
            if (!u.unasked) continue;
            ask_unit(u, false, out, local, n);
            // New leaves may have edges split by others already.
            dirty_[c].store(1, std::memory_order_relaxed);
        }
        if (progress) progress->advance(r.size());
        calls_ += n.calls;
        splits_ += n.splits;
    });
}

void Generator::closure_sweep(const std::vector<uint32_t>& list) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        MarkSet local;
        std::vector<Node> out;
        Counters n;
        for (std::size_t i = r.begin(); i != r.end(); ++i) close_unit(blocks_[list[i]], false, out, local, n);
        splits_ += n.splits;
    });
}

std::size_t Generator::publish(Unit& u, std::size_t own) {
    const int S = 1 << B_;
    for (uint32_t z : u.fresh) {
        marks_[z >> 6].fetch_or(uint64_t(1) << (z & 63), std::memory_order_relaxed);
        // The blocks whose closure holds z: one, or two per axis on a block face.
        auto x = coords(z);
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            hi[a] = std::min(x[a] >> B_, mb_[a] - 1);
            lo[a] = (x[a] % S == 0 && x[a] > 0) ? (x[a] >> B_) - 1 : hi[a];
        }
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    std::size_t d = block_index(i, j, k);
                    if (d != own) dirty_[d].store(1, std::memory_order_relaxed);
                }
    }
    std::size_t n = u.fresh.size();
    std::vector<uint32_t>().swap(u.fresh);
    return n;
}

std::size_t Generator::publish_all(const std::vector<uint32_t>& list, bool own_closed) {
    std::atomic<std::size_t> total{publish(top_, kNone)};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        std::size_t n = 0;
        for (std::size_t i = r.begin(); i != r.end(); ++i) n += publish(blocks_[list[i]], own_closed ? list[i] : kNone);
        total += n;
    });
    return total.load();
}

std::vector<Tet> Generator::output(GradedLatticeStats& st, Progress* progress) {
    // Unit u = 0 is the top, u >= 1 block u - 1.
    auto unit = [&](std::size_t u) -> Unit& { return u == 0 ? top_ : blocks_[u - 1]; };
    const std::size_t units = blocks_.size() + 1;
    std::vector<std::size_t> offset(units + 1, 0);
    tbb::parallel_for(std::size_t(0), units, [&](std::size_t u) {
        std::size_t n = 0;
        for (const Node& t : unit(u).leaves) n += t.state == kKeep;
        offset[u + 1] = n;
    });
    for (std::size_t u = 0; u < units; ++u) offset[u + 1] += offset[u];
    std::vector<Tet> tets(offset.back());
    std::vector<std::array<std::size_t, 16>> per_level(units);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, units), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t u = r.begin(); u != r.end(); ++u) {
            std::size_t o = offset[u];
            per_level[u].fill(0);
            for (const Node& t : unit(u).leaves) {
                if (t.state != kKeep) continue;
                std::array<int, 3> x[4];
                Tet& out = tets[o++];
                for (int q = 0; q < 4; ++q) {
                    x[q] = coords(t.v[q]);
                    out[q] = static_cast<int32_t>(x[q][0] + static_cast<int64_t>(n_[0]) * (x[q][1] + static_cast<int64_t>(n_[1]) * x[q][2]));
                }
                long long a[3], b[3], c[3];
                for (int i = 0; i < 3; ++i) a[i] = x[1][i] - x[0][i], b[i] = x[2][i] - x[0][i], c[i] = x[3][i] - x[0][i];
                long long det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                                a[2] * (b[0] * c[1] - b[1] * c[0]);
                if (det < 0) std::swap(out[2], out[3]);
                ++per_level[u][level(t)];
            }
            std::vector<Node>().swap(unit(u).leaves);
        }
        if (progress) progress->advance(r.size());
    });
    for (const auto& pl : per_level)
        for (int l = 0; l < 16; ++l) st.per_level[l] += pl[l];
    st.tets = tets.size();
    return tets;
}

std::vector<Tet> Generator::run(GradedLatticeStats& st) {
    choose_levels();
    st.coarsest_level = L_;
    const std::size_t nmarks = (static_cast<std::size_t>(ext_[0]) * ext_[1] * ext_[2] + 63) / 64;
    marks_.reset(new std::atomic<uint64_t>[nmarks]);
    for (std::size_t i = 0; i < nmarks; ++i) marks_[i].store(0, std::memory_order_relaxed);
    init_roots();
    dirty_.reset(new std::atomic<uint8_t>[blocks_.size()]);
    for (std::size_t c = 0; c < blocks_.size(); ++c) dirty_[c].store(0, std::memory_order_relaxed);
    std::unique_ptr<Progress> progress;
    if (opt_.progress) progress = std::make_unique<Progress>("graded lattice", 2 * blocks_.size() + 1);

    std::vector<uint32_t> all(blocks_.size()), list;
    for (std::size_t c = 0; c < blocks_.size(); ++c) all[c] = static_cast<uint32_t>(c);
    MarkSet top_local;
    std::vector<Node> top_out;
    for (bool first = true;; first = false) {
        predicate_sweep(first ? progress.get() : nullptr);
        publish_all(all, false);
        // Closure: the top first (serially; it may hand tets down to blocks,
        // which it then dirties), then the dirty blocks in parallel.
        for (;;) {
            if (!top_.leaves.empty()) {
                Counters n;
                close_unit(top_, true, top_out, top_local, n);
                splits_ += n.splits;
            }
            list.clear();
            for (std::size_t c = 0; c < blocks_.size(); ++c)
                if (dirty_[c].load(std::memory_order_relaxed)) {
                    dirty_[c].store(0, std::memory_order_relaxed);
                    list.push_back(static_cast<uint32_t>(c));
                }
            closure_sweep(list);
            ++st.closure_passes;
            if (publish_all(list, true) == 0) break;
        }
        bool unasked = top_.unasked;
        for (const Unit& u : blocks_) unasked = unasked || u.unasked;
        if (!unasked) break;
    }
    marks_.reset();
    dirty_.reset();
    st.predicate_calls = calls_.load();
    st.bisections = splits_.load();
    return output(st, progress.get());
}

}  // namespace

std::vector<Tet> graded_lattice_tets(int nx, int ny, int nz, const TetPredicate& predicate,
                                     const GradedLatticeOptions& options, GradedLatticeStats* stats) {
    auto t0 = std::chrono::steady_clock::now();
    GradedLatticeStats st;
    std::vector<Tet> tets;
    if (nx >= 2 && ny >= 2 && nz >= 2) {
        if (static_cast<uint64_t>(nx) * ny * nz > static_cast<uint64_t>(INT32_MAX))
            throw RuntimeError(ErrorKind::Resource, "the lattice has " +
                                                        std::to_string(static_cast<uint64_t>(nx) * ny * nz) +
                                                        " vertices, more than 32-bit vertex ids can index; lower the resolution");
        Generator g(nx, ny, nz, predicate, options);
        tets = g.run(st);
    }
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    return tets;
}

}  // namespace strata
