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
// pushed again; stale entries are skipped on pop). Ties are broken by vertex
// index, so the result is deterministic. O(N log N).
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
        buckets_[bucket(e)].push_back(e);
        ++size_;
    }
    std::uint64_t pop() {
        if (buckets_[0].empty()) {
            int b = 1;
            while (buckets_[b].empty()) ++b;
            std::vector<std::uint64_t>& from = buckets_[b];
            last_ = *std::min_element(from.begin(), from.end());
            for (std::uint64_t e : from) buckets_[bucket(e)].push_back(e);
            from.clear();
        }
        std::uint64_t e = buckets_[0].back();
        buckets_[0].pop_back();
        --size_;
        return e;
    }

private:
    int bucket(std::uint64_t e) const { return e == last_ ? 0 : 64 - std::countl_zero(e ^ last_); }
    std::vector<std::uint64_t> buckets_[65];
    std::uint64_t last_ = 0;
    std::size_t size_ = 0;
};

// Per-vertex state lives in two places chosen for cache behaviour: a bit
// per vertex for "known" (2 MB at 256^3, so the checks stay in cache) and the
// value itself, NaN while a vertex is far (not yet reached). A vertex that is
// neither known nor NaN is on the front.
class Marcher {
public:
    Marcher(const Grid& g, std::vector<float>& values, const std::vector<std::uint8_t>& known,
            const FastMarchingOptions& opt)
        : g_(g), v_(values), bits_((g.size() + 63) / 64, 0), opt_(opt) {
        stride_[0] = 1;
        stride_[1] = static_cast<std::ptrdiff_t>(g.nx);
        stride_[2] = static_cast<std::ptrdiff_t>(g.nx) * g.ny;
        dims_[0] = g.nx;
        dims_[1] = g.ny;
        dims_[2] = g.nz;
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (std::size_t i = 0; i < g.size(); ++i) {
            if (known[i] && !std::isnan(v_[i]))
                set_known(i);
            else
                v_[i] = nan;
        }
    }

    void run() {
        const std::size_t n = g_.size();
        // Seed the front with the unknown neighbours of the band, in index order.
        int c[3] = {0, 0, 0};
        for (std::size_t i = 0; i < n; ++i) {
            if (is_known(i)) visit_neighbours(i, c);
            if (++c[0] == dims_[0]) {
                c[0] = 0;
                if (++c[1] == dims_[1]) {
                    c[1] = 0;
                    ++c[2];
                }
            }
        }
        const double limit = opt_.limit;
        while (!heap_.empty()) {
            const std::uint64_t e = heap_.pop();
            std::size_t i = index_of(e);
            // Every push lowers the vertex's value, so the first entry popped
            // for a vertex is its current value; later ones are stale.
            if (is_known(i)) continue;
            if (key_of(e) > limit) break;
            set_known(i);
            coords(i, c);
            visit_neighbours(i, c);
        }
    }

    bool is_known(std::size_t i) const { return (bits_[i >> 6] >> (i & 63)) & 1u; }

private:
    void set_known(std::size_t i) { bits_[i >> 6] |= std::uint64_t(1) << (i & 63); }

    void coords(std::size_t i, int c[3]) const {
        std::size_t layer = static_cast<std::size_t>(g_.nx) * g_.ny;
        c[2] = static_cast<int>(i / layer);
        std::size_t r = i - static_cast<std::size_t>(c[2]) * layer;
        c[1] = static_cast<int>(r / g_.nx);
        c[0] = static_cast<int>(r - static_cast<std::size_t>(c[1]) * g_.nx);
    }

    // Propagate from the newly known vertex i (at lattice coordinates c) to
    // its neighbours that are not known yet.
    void visit_neighbours(std::size_t i, const int c[3]) {
        const bool negative = std::signbit(v_[i]);
        for (int d = 0; d < 3; ++d) {
            for (int dir = -1; dir <= 1; dir += 2) {
                int cn = c[d] + dir;
                if (cn < 0 || cn >= dims_[d]) continue;
                std::size_t j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + dir * stride_[d]);
                if (is_known(j)) continue;
                if (std::isnan(v_[j])) {
                    // First contact fixes the sign.
                    v_[j] = negative ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
                }
                int cj[3] = {c[0], c[1], c[2]};
                cj[d] = cn;
                update(j, cj);
            }
        }
    }

    void update(std::size_t j, const int c[3]) {
        const bool negative = std::signbit(v_[j]);
        double a[3], a2[3];
        bool has2[3];
        int count = 0;
        for (int d = 0; d < 3; ++d) {
            double best = std::numeric_limits<double>::infinity(), best2 = 0;
            bool best_has2 = false;
            for (int dir = -1; dir <= 1; dir += 2) {
                int cn = c[d] + dir;
                if (cn < 0 || cn >= dims_[d]) continue;
                std::size_t n1 = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(j) + dir * stride_[d]);
                if (!is_known(n1)) continue;
                float vn = v_[n1];
                if (vn != 0.0f && std::signbit(vn) != negative) continue;
                double m = std::fabs(static_cast<double>(vn));
                if (m >= best) continue;
                best = m;
                best_has2 = false;
                int cn2 = cn + dir;
                if (cn2 >= 0 && cn2 < dims_[d]) {
                    std::size_t n2 = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(n1) + dir * stride_[d]);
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
            }
            if (best < std::numeric_limits<double>::infinity()) {
                a[count] = best;
                a2[count] = best2;
                has2[count] = best_has2;
                ++count;
            }
        }
        if (count == 0) return;
        double speed = opt_.speed ? static_cast<double>((*opt_.speed)[j]) : 1.0;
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
                double coef = 1.0, b = a[d];
                if (has2[d]) {
                    coef = 2.25;
                    b = (4.0 * a[d] - a2[d]) / 3.0;
                }
                qa += coef;
                qb += -2.0 * coef * b;
                qc += coef * b * b;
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
    std::vector<float>& v_;
    std::vector<std::uint64_t> bits_;
    const FastMarchingOptions& opt_;
    std::ptrdiff_t stride_[3];
    int dims_[3];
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
    if (n > std::numeric_limits<std::uint32_t>::max())
        throw RuntimeError(ErrorKind::Resource, "fast marching: a grid of " + std::to_string(n) +
                                                    " vertices is too large (at most 2^32); lower --resolution");

    // After the march: known, on the front (a finite or infinite value, its
    // sign fixed) or never reached (NaN).
    std::vector<std::uint8_t> state(n);
    auto classify = [&](const auto& m) {
        for (std::size_t i = 0; i < n; ++i)
            state[i] = m.is_known(i) ? kKnown : (std::isnan(values[i]) ? kFar : kTrial);
    };
    // Sign hints for regions the march cannot reach (no known vertex there).
    std::vector<std::uint8_t> hint(n);
    for (std::size_t i = 0; i < n; ++i) hint[i] = std::signbit(values[i]) ? 1 : 0;
    {
        Marcher m(grid, values, known, options);
        m.run();
        classify(m);
    }
    bool clamped = false;
    for (std::size_t i = 0; i < n && !clamped; ++i) clamped = state[i] != kKnown;
    if (clamped) clamp_unreached(grid, values, state, hint, options.limit);
    for (std::size_t i = 0; i < n; ++i) known[i] = state[i] == kKnown ? 1 : 0;
}

}  // namespace strata
