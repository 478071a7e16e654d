// Fast marching (Sethian, "Level Set Methods and Fast Marching Methods", 1999)
// on the 6-neighbour lattice. The march works on magnitudes |T| and carries a
// sign per vertex: a vertex takes the sign of the first known vertex that
// reaches it, and only same-signed known neighbours (or exact zeros) feed its
// update, so the inside and outside march independently away from the band.
//
// Update: the upwind discretisation of |grad T| = 1/F at a vertex. Along each
// axis the smaller known neighbour a gives the one-sided difference (T - a)/h;
// where the next vertex in the same direction is also known and not larger,
// the second-order difference (3T - 4a + a2)/(2h) is used instead (Sethian
// §8.3). The quadratic  sum_d c_d (T - b_d)^2 = (h/F)^2  is solved over the
// axes whose first-order values lie below the solution; if the second-order
// solution is not causal (below a neighbour it depends on) the first-order
// one is kept.
//
// Priority queue: a radix heap with lazy deletion (a decreased vertex is
// pushed again; stale entries are skipped on pop). It pops in exactly the
// order a binary heap would; ties are broken by vertex index, so the result
// is deterministic. Each entry moves through at most 64 buckets, so a march
// is O(N log C) (C the key range) with sequential memory access.
//
// On return: known[i] = 1 for every vertex given a value below the limit,
// 0 for vertices clamped to +-limit (their sign comes from a flood fill of
// the signs reached by the march).
#include "runtime/fast_marching.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <deque>
#include <cstring>
#include <limits>
#include <string>

#include "runtime/errors.h"

namespace strata {
namespace {

enum : std::uint8_t { kFar = 0, kTrial = 1, kKnown = 2 };

// A front entry packed into one integer: the bits of the (non-negative)
// float key, which order like the floats, above the vertex index. Integer
// comparison then orders by key and breaks ties by index, which keeps the
// march deterministic and lets the heap pick children without branches.
inline std::uint64_t pack(float key, std::uint32_t index) {
    std::uint32_t bits;
    std::memcpy(&bits, &key, sizeof bits);
    return (static_cast<std::uint64_t>(bits) << 32) | index;
}
inline float key_of(std::uint64_t e) {
    std::uint32_t bits = static_cast<std::uint32_t>(e >> 32);
    float key;
    std::memcpy(&key, &bits, sizeof key);
    return key;
}
inline std::uint32_t index_of(std::uint64_t e) { return static_cast<std::uint32_t>(e); }

// The front: a radix heap (Ahuja, Mehlhorn, Orlin & Tarjan 1990) over the
// packed entries. Fast marching is monotone (every value pushed is at least
// the value last popped, as the update solves for T above its known
// neighbours), which is what a radix heap needs; it pops entries in exactly
// increasing order, like a binary heap, but its buckets are appended and
// scanned sequentially, which on large grids is several times faster than a
// comparison heap's scattered sifts. Bucket b holds entries whose highest bit
// differing from the last popped entry is bit b-1 (bucket 0: equal to it).
class RadixHeap {
public:
    bool empty() const { return size_ == 0; }
    void push(std::uint64_t e) {
        // Rounding could in principle produce a value just below the last one
        // popped; it is then taken next (the march stays deterministic).
        if (e < last_) e = last_;
        add(e);
        ++size_;
    }
    std::uint64_t pop() {
        if (buckets_[0].empty()) {
            // The lowest non-empty bucket holds the minimum; re-bucket it
            // relative to that minimum.
            int b = 1 + std::countr_zero(occupied_);
            std::vector<std::uint64_t>& from = buckets_[b];
            occupied_ &= ~(std::uint64_t(1) << (b - 1));
            std::uint64_t m = from[0];
            for (std::uint64_t e : from) m = std::min(m, e);
            last_ = m;
            for (std::uint64_t e : from) add(e);
            from.clear();
        }
        std::uint64_t e = buckets_[0].back();
        buckets_[0].pop_back();
        --size_;
        return e;
    }

private:
    void add(std::uint64_t e) {
        int b = e == last_ ? 0 : 64 - std::countl_zero(e ^ last_);
        buckets_[b].push_back(e);
        if (b > 0) occupied_ |= std::uint64_t(1) << (b - 1);
    }
    std::vector<std::uint64_t> buckets_[65];
    std::uint64_t occupied_ = 0;  // bit b-1 set: bucket b (b >= 1) is not empty
    std::uint64_t last_ = 0;
    std::size_t size_ = 0;
};

// The march runs on its own copy of the values in a bricked layout: 4x4x4
// blocks of vertices stored contiguously (a 4x4 slab of floats is one 64-byte
// cache line), so a vertex's six neighbours and their neighbours mostly share
// its cache lines instead of lying a whole z-plane apart. One ring of bricks
// of padding around the lattice holds "ghost" vertices that look known with
// value +inf, which no update can use, so neighbour steps need no bounds
// checks and no lattice coordinates: the position inside a brick is in the
// index's low bits. The "known" state is a bit per vertex (2 MB at 256^3, so
// the checks stay in cache); a vertex not known has a NaN value until the
// front reaches it (far), and a finite or infinite value with its sign fixed
// once it is on the front (trial).
class Marcher {
public:
    static constexpr int kB = 4, kPad = 1;  // brick edge; padding in bricks

    Marcher(const Grid& g, const std::vector<float>& values, const std::vector<std::uint8_t>& known,
            const FastMarchingOptions& opt)
        : g_(g), opt_(opt) {
        const int dims[3] = {g.nx, g.ny, g.nz};
        for (int d = 0; d < 3; ++d) bricks_[d] = (dims[d] + kB - 1) / kB + 2 * kPad;
        across_[0] = kB * kB * kB;
        across_[1] = across_[0] * static_cast<std::size_t>(bricks_[0]);
        across_[2] = across_[1] * static_cast<std::size_t>(bricks_[1]);
        const std::size_t padded = across_[2] * static_cast<std::size_t>(bricks_[2]);
        if (padded > std::numeric_limits<std::uint32_t>::max())
            throw RuntimeError(ErrorKind::Resource, "fast marching: a grid of " + std::to_string(g.size()) +
                                                        " vertices is too large (at most about 2^32); lower --resolution");
        // Everything starts as a ghost; the lattice's own vertices are then set.
        v_.assign(padded, std::numeric_limits<float>::infinity());
        bits_.assign((padded + 63) / 64, ~std::uint64_t(0));
        if (opt.speed) speed_.assign(padded, 1.0f);
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    std::size_t lin = g.index(i, j, k), b = brick_index(i, j, k);
                    if (known[lin] && !std::isnan(values[lin])) {
                        v_[b] = values[lin];
                    } else {
                        v_[b] = nan;
                        clear_known(b);
                    }
                    if (opt.speed) speed_[b] = (*opt.speed)[lin];
                }
    }

    void run() {
        // Seed the front with the unknown neighbours of the band, in lattice order.
        for (int k = 0; k < g_.nz; ++k)
            for (int j = 0; j < g_.ny; ++j)
                for (int i = 0; i < g_.nx; ++i) {
                    std::size_t b = brick_index(i, j, k);
                    if (is_known(b)) visit_neighbours(b);
                }
        const double limit = opt_.limit;
        while (!heap_.empty()) {
            const std::uint64_t e = heap_.pop();
            std::size_t b = index_of(e);
            // Every push lowers the vertex's value, so the first entry popped
            // for a vertex is its current value; later ones are stale.
            if (is_known(b)) continue;
            if (key_of(e) > limit) break;
            set_known(b);
            visit_neighbours(b);
        }
    }

    // Writes the result back in lattice order with each vertex's state.
    void export_to(std::vector<float>& values, std::vector<std::uint8_t>& state) const {
        for (int k = 0; k < g_.nz; ++k)
            for (int j = 0; j < g_.ny; ++j)
                for (int i = 0; i < g_.nx; ++i) {
                    std::size_t lin = g_.index(i, j, k), b = brick_index(i, j, k);
                    float v = v_[b];
                    state[lin] = is_known(b) ? kKnown : (std::isnan(v) ? kFar : kTrial);
                    if (state[lin] != kFar) values[lin] = v;
                }
    }

private:
    std::size_t brick_index(int i, int j, int k) const {
        i += kPad * kB;
        j += kPad * kB;
        k += kPad * kB;
        std::size_t brick = (static_cast<std::size_t>(k / kB) * bricks_[1] + j / kB) * bricks_[0] + i / kB;
        return brick * across_[0] + static_cast<std::size_t>((k % kB) * kB * kB + (j % kB) * kB + i % kB);
    }
    // The vertex one step along axis d (dir = +-1) from b. Inside a brick the
    // coordinate along d is bits [2d, 2d+1] of the index.
    std::size_t step(std::size_t b, int d, int dir) const {
        const int shift = 2 * d;
        const std::size_t in = std::size_t(1) << shift;
        const unsigned l = (b >> shift) & (kB - 1);
        if (dir > 0) return l < kB - 1 ? b + in : b - (kB - 1) * in + across_[d];
        return l > 0 ? b - in : b + (kB - 1) * in - across_[d];
    }
    bool is_known(std::size_t i) const { return (bits_[i >> 6] >> (i & 63)) & 1u; }
    void set_known(std::size_t i) { bits_[i >> 6] |= std::uint64_t(1) << (i & 63); }
    void clear_known(std::size_t i) { bits_[i >> 6] &= ~(std::uint64_t(1) << (i & 63)); }

    // Propagate from the newly known vertex b to its neighbours not known yet.
    void visit_neighbours(std::size_t b) {
        const bool negative = std::signbit(v_[b]);
        for (int d = 0; d < 3; ++d) {
            for (int dir = -1; dir <= 1; dir += 2) {
                std::size_t j = step(b, d, dir);
                if (is_known(j)) continue;  // also every ghost
                if (std::isnan(v_[j])) {
                    // First contact fixes the sign.
                    v_[j] = negative ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
                }
                update(j);
            }
        }
    }

    void update(std::size_t j) {
        const bool negative = std::signbit(v_[j]);
        double a[3], a2[3];
        bool has2[3];
        int count = 0;
        for (int d = 0; d < 3; ++d) {
            double best = std::numeric_limits<double>::infinity(), best2 = 0;
            bool best_has2 = false;
            for (int dir = -1; dir <= 1; dir += 2) {
                std::size_t n1 = step(j, d, dir);
                if (!is_known(n1)) continue;
                float vn = v_[n1];
                // Ghosts (+inf) fail one of these two tests.
                if (vn != 0.0f && std::signbit(vn) != negative) continue;
                double m = std::fabs(static_cast<double>(vn));
                if (m >= best) continue;
                best = m;
                best_has2 = false;
                std::size_t n2 = step(n1, d, dir);
                if (is_known(n2)) {
                    float vn2 = v_[n2];
                    if (vn2 == 0.0f || std::signbit(vn2) == negative) {
                        double m2 = std::fabs(static_cast<double>(vn2));
                        if (m2 <= m) {
                            best_has2 = true;
                            best2 = m2;
                        }
                    }
                }
            }
            if (best < std::numeric_limits<double>::infinity()) {
                a[count] = best;
                a2[count] = best2;
                has2[count] = best_has2;
                ++count;
            }
        }
        if (count == 0) return;
        double speed = opt_.speed ? static_cast<double>(speed_[j]) : 1.0;
        if (!(speed > 0)) speed = 1e-12;  // guarded by callers; never divide by zero
        const double r = g_.h / speed;

        // Sort the (at most three) axes by their first-order neighbour value.
        int order[3] = {0, 1, 2};
        if (count >= 2 && a[order[1]] < a[order[0]]) std::swap(order[0], order[1]);
        if (count == 3) {
            if (a[order[2]] < a[order[1]]) std::swap(order[1], order[2]);
            if (a[order[1]] < a[order[0]]) std::swap(order[0], order[1]);
        }

        // First order: add axes while the solution exceeds the next neighbour.
        double t = a[order[0]] + r;
        int used = 1;
        double sa = a[order[0]], saa = a[order[0]] * a[order[0]];
        for (int m = 2; m <= count; ++m) {
            double am = a[order[m - 1]];
            if (t <= am) break;
            // Solve sum_{k<m} (t - a_k)^2 = r^2.
            sa += am;
            saa += am * am;
            double disc = sa * sa - m * (saa - r * r);
            if (disc < 0) break;
            t = (sa + std::sqrt(disc)) / m;
            used = m;
        }

        // Second order over the same axes, where available.
        bool any2 = false;
        for (int k = 0; k < used; ++k) any2 |= has2[order[k]];
        if (any2) {
            double qa = 0, qb = 0, qc = -r * r, amax = 0;
            for (int k = 0; k < used; ++k) {
                int d = order[k];
                double coef = 1.0, bb = a[d];
                if (has2[d]) {
                    coef = 2.25;
                    bb = (4.0 * a[d] - a2[d]) / 3.0;
                }
                qa += coef;
                qb += -2.0 * coef * bb;
                qc += coef * bb * bb;
                amax = std::max(amax, a[d]);
            }
            double disc = qb * qb - 4.0 * qa * qc;
            if (disc >= 0) {
                double t2 = (-qb + std::sqrt(disc)) / (2.0 * qa);
                if (t2 >= amax && t2 <= t) t = t2;
            }
        }

        float tf = static_cast<float>(t);
        if (tf < std::fabs(v_[j])) {
            v_[j] = negative ? -tf : tf;
            heap_.push(pack(tf, static_cast<std::uint32_t>(j)));
        }
    }

    const Grid& g_;
    const FastMarchingOptions& opt_;
    int bricks_[3];
    std::size_t across_[3];
    std::vector<float> v_, speed_;
    std::vector<std::uint64_t> bits_;
    RadixHeap heap_;
};

// Vertices the march never reached (beyond the limit) get +-limit with the
// sign of the region around them: a breadth-first flood from the vertices
// that have a sign, in index order, so the result is deterministic.
void clamp_unreached(const Grid& g, std::vector<float>& values, const std::vector<std::uint8_t>& state,
                     const std::vector<std::uint8_t>& sign_hint, double limit) {
    const std::size_t n = g.size();
    const float lim = static_cast<float>(std::min(limit, static_cast<double>(std::numeric_limits<float>::max())));
    std::vector<std::uint8_t> has_sign(n, 0);
    std::deque<std::size_t> queue;
    for (std::size_t i = 0; i < n; ++i) {
        if (state[i] == kKnown) {
            has_sign[i] = 1;
        } else if (state[i] == kTrial) {
            values[i] = std::signbit(values[i]) ? -lim : lim;
            has_sign[i] = 1;
            queue.push_back(i);
        }
    }
    // Flood outward from the front (trial vertices border every unreached region).
    const std::size_t layer = static_cast<std::size_t>(g.nx) * g.ny;
    while (!queue.empty()) {
        std::size_t i = queue.front();
        queue.pop_front();
        int k = static_cast<int>(i / layer);
        std::size_t rem = i - static_cast<std::size_t>(k) * layer;
        int jy = static_cast<int>(rem / g.nx), ix = static_cast<int>(rem % g.nx);
        const float val = values[i];
        auto visit = [&](std::size_t j) {
            if (has_sign[j]) return;
            has_sign[j] = 1;
            values[j] = std::signbit(val) ? -lim : lim;
            queue.push_back(j);
        };
        if (ix > 0) visit(i - 1);
        if (ix + 1 < g.nx) visit(i + 1);
        if (jy > 0) visit(i - g.nx);
        if (jy + 1 < g.ny) visit(i + g.nx);
        if (k > 0) visit(i - layer);
        if (k + 1 < g.nz) visit(i + layer);
    }
    // Regions with no known vertex at all keep the sign they came with.
    for (std::size_t i = 0; i < n; ++i)
        if (!has_sign[i]) values[i] = sign_hint[i] ? -lim : lim;
}

}  // namespace

void fast_march(const Grid& grid, std::vector<float>& values, std::vector<std::uint8_t>& known,
                const FastMarchingOptions& options) {
    const std::size_t n = grid.size();
    if (values.size() != n || known.size() != n)
        throw RuntimeError(ErrorKind::Internal, "fast_march: value/known arrays do not match the grid size");
    if (options.speed && options.speed->size() != n)
        throw RuntimeError(ErrorKind::Internal, "fast_march: speed array does not match the grid size");
    if (n == 0) return;

    // Sign hints for regions the march cannot reach (no known vertex there).
    std::vector<std::uint8_t> hint(n), state(n);
    for (std::size_t i = 0; i < n; ++i) hint[i] = std::signbit(values[i]) ? 1 : 0;
    {
        Marcher m(grid, values, known, options);
        m.run();
        m.export_to(values, state);
    }
    bool clamped = false;
    for (std::size_t i = 0; i < n && !clamped; ++i) clamped = state[i] != kKnown;
    if (clamped) clamp_unreached(grid, values, state, hint, options.limit);
    for (std::size_t i = 0; i < n; ++i) known[i] = state[i] == kKnown ? 1 : 0;
}

}  // namespace strata
