// Hidden features of a procedural function (see procedural_features.h).
//
// Edges are gathered per chunk, then merged into one sorted list of unique
// keys, so every edge is scanned once whatever the chunking. The scan runs
// over fixed blocks of that list, each keeping its own hits, and the blocks
// are joined in order: the hits come out sorted by key, and every figure
// drawn from them (sums, a minimum, quantiles under a total order) is the
// same for any thread count.
#include "runtime/procedural_features.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace strata {
namespace {

std::vector<uint64_t> range_edges(const std::vector<detail::TetChunk>& chunks, int32_t tag) {
    std::vector<std::vector<uint64_t>> local(chunks.size());
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        const detail::TetChunk& ch = chunks[c];
        auto& out = local[c];
        for (std::size_t i = 0; i < ch.tets.size(); ++i) {
            if (ch.tag[i] != tag) continue;
            const Tet& t = ch.tets[i];
            for (const auto& e : kTetEdges) out.push_back(detail::edge_key(t[e[0]], t[e[1]]));
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    });
    return detail::merge_edge_keys(local);
}

// One edge hiding a feature.
struct Hit {
    uint64_t key;
    double chord, ratio;  // chord length; edge length / chord
    Vec3 mid;             // the chord's midpoint
    MaterialId outer, hidden;
};

// The entry of idx at quantile q (nearest rank) in the order `less`.
template <class Less>
std::size_t quantile_index(std::vector<std::size_t>& idx, double q, Less less) {
    std::sort(idx.begin(), idx.end(), less);
    const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(idx.size()));
    return idx[static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(idx.size()))) - 1];
}

}  // namespace

HiddenFeatures find_hidden_features(const std::vector<detail::TetChunk>& chunks, int32_t tag,
                                    const int32_t* vertex_material, const std::function<Vec3(int32_t)>& position,
                                    const std::function<MaterialId(const Vec3&)>& F, const HiddenFeatureOptions& options) {
    const std::vector<uint64_t> keys = range_edges(chunks, tag);
    const int samples = std::max(1, options.samples);
    const int steps = std::max(1, options.bisection_steps);
    // Fixed blocks of keys, each with its own list of hits: concatenated in
    // block order they are sorted by key, whatever the thread count.
    constexpr std::size_t kBlock = 4096;
    const std::size_t nblocks = (keys.size() + kBlock - 1) / kBlock;
    struct Block {
        std::size_t edges = 0, checked = 0;
        double longest = 0;
        std::vector<Hit> hits;
    };
    std::vector<Block> blocks(nblocks);
    tbb::parallel_for(std::size_t(0), nblocks, [&](std::size_t bi) {
        Block& blk = blocks[bi];
        const std::size_t end = std::min(keys.size(), (bi + 1) * kBlock);
        for (std::size_t r = bi * kBlock; r < end; ++r) {
            const int32_t a = detail::key_lo(keys[r]), b = detail::key_hi(keys[r]);
            const Vec3 pa = position(a), d = position(b) - pa;
            const double len = length(d);
            ++blk.edges;
            blk.longest = std::max(blk.longest, len);
            const MaterialId m = vertex_material[a];
            if (vertex_material[b] != m) continue;  // the cut sees this one
            ++blk.checked;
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
            if (std::isfinite(best) && best > 0) blk.hits.push_back({keys[r], best, len / best, pa + d * mid, m, hidden});
        }
    });
    HiddenFeatures out;
    std::vector<Hit> hits;
    for (Block& blk : blocks) {
        out.edges += blk.edges, out.edges_checked += blk.checked;
        out.longest_edge = std::max(out.longest_edge, blk.longest);
        hits.insert(hits.end(), blk.hits.begin(), blk.hits.end());
        std::vector<Hit>().swap(blk.hits);
    }
    out.edges_hidden = hits.size();
    if (hits.empty()) return out;
    out.narrowest = INFINITY;
    for (const Hit& h : hits) out.narrowest = std::min(out.narrowest, h.chord);
    // the pair on the most edges
    std::vector<std::pair<std::pair<MaterialId, MaterialId>, std::size_t>> pairs;
    {
        std::vector<std::pair<MaterialId, MaterialId>> all(hits.size());
        for (std::size_t i = 0; i < hits.size(); ++i) all[i] = {hits[i].outer, hits[i].hidden};
        std::sort(all.begin(), all.end());
        for (const auto& p : all)
            if (!pairs.empty() && pairs.back().first == p) ++pairs.back().second;
            else pairs.push_back({p, 1});
    }
    auto top = pairs.front();
    for (const auto& p : pairs)
        if (p.second > top.second) top = p;  // first (smallest pair) among equals
    out.outer = top.first.first, out.hidden = top.first.second, out.pair_edges = top.second;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < hits.size(); ++i)
        if (hits[i].outer == out.outer && hits[i].hidden == out.hidden) idx.push_back(i);
    // orders by value, then key: a total order, so the quantiles are unique
    const Hit& w = hits[quantile_index(idx, options.width_quantile, [&](std::size_t i, std::size_t j) {
        return hits[i].chord < hits[j].chord || (hits[i].chord == hits[j].chord && hits[i].key < hits[j].key);
    })];
    out.width = w.chord, out.where = w.mid;
    out.finer = hits[quantile_index(idx, options.finer_quantile, [&](std::size_t i, std::size_t j) {
                    return hits[i].ratio < hits[j].ratio || (hits[i].ratio == hits[j].ratio && hits[i].key < hits[j].key);
                })].ratio;
    return out;
}

}  // namespace strata
