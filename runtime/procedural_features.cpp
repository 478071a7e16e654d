// Hidden features of a procedural function (see procedural_features.h).
//
// Edges are gathered per chunk, then merged into one sorted list of unique
// keys, so every edge is scanned once whatever the chunking. The scan is a
// parallel reduction whose combine is exact (integer sums, max, and a min
// ordered by (width, edge key)), so its result does not depend on how TBB
// splits the range: the same for any thread count.
#include "runtime/procedural_features.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

namespace strata {
namespace {

constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

std::vector<uint64_t> range_edges(const std::vector<detail::TetChunk>& chunks, int32_t tag) {
    std::vector<std::vector<uint64_t>> local(chunks.size());
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        const detail::TetChunk& ch = chunks[c];
        auto& out = local[c];
        for (std::size_t i = 0; i < ch.tets.size(); ++i) {
            if (ch.tag[i] != tag) continue;
            const Tet& t = ch.tets[i];
            for (const auto& e : kEdges) out.push_back(detail::edge_key(t[e[0]], t[e[1]]));
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    });
    std::size_t total = 0;
    for (const auto& l : local) total += l.size();
    std::vector<uint64_t> keys;
    keys.reserve(total);
    for (auto& l : local) {
        keys.insert(keys.end(), l.begin(), l.end());
        std::vector<uint64_t>().swap(l);
    }
    tbb::parallel_sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    return keys;
}

// The better of two results' narrowest chords: smaller width, then smaller key.
bool narrower(const HiddenFeatures& a, const HiddenFeatures& b) {
    if (a.edges_hidden == 0) return false;
    if (b.edges_hidden == 0) return true;
    return a.width < b.width || (a.width == b.width && a.edge < b.edge);
}

HiddenFeatures combine(const HiddenFeatures& a, const HiddenFeatures& b) {
    HiddenFeatures r = narrower(b, a) ? b : a;
    r.edges = a.edges + b.edges;
    r.edges_checked = a.edges_checked + b.edges_checked;
    r.edges_hidden = a.edges_hidden + b.edges_hidden;
    r.longest_edge = std::max(a.longest_edge, b.longest_edge);
    r.finer = std::max(a.finer, b.finer);
    return r;
}

}  // namespace

HiddenFeatures find_hidden_features(const std::vector<detail::TetChunk>& chunks, int32_t tag,
                                    const int32_t* vertex_material, const std::function<Vec3(int32_t)>& position,
                                    const std::function<MaterialId(const Vec3&)>& F, const HiddenFeatureOptions& options) {
    const std::vector<uint64_t> keys = range_edges(chunks, tag);
    const int samples = std::max(1, options.samples);
    const int steps = std::max(1, options.bisection_steps);
    auto scan = [&](const tbb::blocked_range<std::size_t>& range, HiddenFeatures acc) {
        for (std::size_t r = range.begin(); r != range.end(); ++r) {
            const int32_t a = detail::key_lo(keys[r]), b = detail::key_hi(keys[r]);
            const Vec3 pa = position(a), d = position(b) - pa;
            const double len = length(d);
            ++acc.edges;
            acc.longest_edge = std::max(acc.longest_edge, len);
            const MaterialId m = vertex_material[a];
            if (vertex_material[b] != m) continue;  // the cut sees this one
            ++acc.edges_checked;
            auto is_m = [&](double t) { return F(pa + d * t) == m; };
            double best = INFINITY, covered = 0, mid = 0;
            MaterialId hidden = kNoMaterial;
            for (int s = 1; s <= samples; ++s) {
                const double t = static_cast<double>(s) / (samples + 1);
                if (t <= covered) continue;  // inside the chord just found
                const MaterialId x = F(pa + d * t);
                if (x == m) continue;
                // F is m at 0 and 1, not at t: one boundary in each half
                double lo = 0, hi = t;
                for (int k = 0; k < steps; ++k) {
                    const double c = 0.5 * (lo + hi);
                    (is_m(c) ? lo : hi) = c;
                }
                const double s0 = 0.5 * (lo + hi);
                lo = t, hi = 1;
                for (int k = 0; k < steps; ++k) {
                    const double c = 0.5 * (lo + hi);
                    (is_m(c) ? hi : lo) = c;
                }
                const double s1 = 0.5 * (lo + hi);
                covered = s1;
                if ((s1 - s0) * len < best) best = (s1 - s0) * len, mid = 0.5 * (s0 + s1), hidden = x;
            }
            if (!std::isfinite(best)) continue;
            acc.finer = std::max(acc.finer, len / best);
            HiddenFeatures one;
            one.edges_hidden = 1;
            one.width = best;
            one.where = pa + d * mid;
            one.edge = keys[r];
            one.outer = m;
            one.hidden = hidden;
            if (narrower(one, acc)) {
                acc.width = one.width, acc.where = one.where, acc.edge = one.edge;
                acc.outer = one.outer, acc.hidden = one.hidden;
            }
            ++acc.edges_hidden;
        }
        return acc;
    };
    return tbb::parallel_reduce(tbb::blocked_range<std::size_t>(0, keys.size(), 1024), HiddenFeatures{}, scan, combine);
}

}  // namespace strata
