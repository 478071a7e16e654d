#include "runtime/tet_cutting.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

#include "runtime/errors.h"
#include "runtime/progress.h"

namespace strata::detail {

std::vector<uint64_t> collect_crossing_edges(const std::vector<TetChunk>& chunks, const int8_t* cls) {
    std::vector<std::vector<uint64_t>> local(chunks.size());
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        auto& out = local[c];
        for (const Tet& t : chunks[c].tets) {
            if (!crosses(t, cls)) continue;
            for (const auto& e : kTetEdges) {
                int32_t a = t[e[0]], b = t[e[1]];
                if (cls[a] * cls[b] < 0) out.push_back(edge_key(a, b));
            }
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    });
    return merge_edge_keys(local);
}

std::vector<uint64_t> merge_edge_keys(std::vector<std::vector<uint64_t>>& per_chunk) {
    std::size_t total = 0;
    for (auto& l : per_chunk) total += l.size();
    std::vector<uint64_t> keys;
    keys.reserve(total);
    for (auto& l : per_chunk) {
        keys.insert(keys.end(), l.begin(), l.end());
        std::vector<uint64_t>().swap(l);
    }
    tbb::parallel_sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    return keys;
}

void cut_chunks(std::vector<TetChunk>& chunks, const int8_t* cls, const std::vector<uint64_t>& keys,
                int32_t first_new, Progress* progress) {
    auto lookup = [&](int32_t a, int32_t b) -> int32_t {
        uint64_t k = edge_key(a, b);
        auto it = std::lower_bound(keys.begin(), keys.end(), k);
        if (it == keys.end() || *it != k) throw RuntimeError(ErrorKind::Internal, "tet cutting: crossing edge not found");
        return first_new + static_cast<int32_t>(it - keys.begin());
    };
    // Each chunk grows in place: the pieces' count is known from the classes
    // alone, so the chunk is extended once and rewritten from the back (a
    // tet's pieces never land before it, so nothing unread is overwritten).
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        TetChunk& ch = chunks[c];
        const std::size_t n = ch.tets.size();
        std::size_t first = n, grown = n;
        for (std::size_t i = 0; i < n; ++i) {
            const int p = piece_count(ch.tets[i], cls);
            if (p > 1 && first == n) first = i;
            grown += static_cast<std::size_t>(p - 1);
        }
        if (first < n) {
            ch.tets.resize(grown);
            ch.tag.resize(grown);
            std::size_t o = grown;
            for (std::size_t i = n; i-- > first;) {
                const Tet t = ch.tets[i];
                const int32_t tag = ch.tag[i];
                const int p = piece_count(t, cls);
                if (p == 1) {
                    --o;
                    ch.tets[o] = t;
                    ch.tag[o] = tag;
                    continue;
                }
                o -= static_cast<std::size_t>(p);
                std::size_t w = o;
                const int8_t sc[4] = {cls[t[0]], cls[t[1]], cls[t[2]], cls[t[3]]};
                cut_tet(t, sc, lookup, [&](const Tet& piece) {
                    if (w >= o + static_cast<std::size_t>(p))
                        throw RuntimeError(ErrorKind::Internal, "tet cutting: more pieces than counted");
                    ch.tets[w] = piece;
                    ch.tag[w] = tag;
                    ++w;
                });
                if (w != o + static_cast<std::size_t>(p))
                    throw RuntimeError(ErrorKind::Internal, "tet cutting: fewer pieces than counted");
            }
        }
        if (progress) progress->advance();
    });
}

}  // namespace strata::detail
