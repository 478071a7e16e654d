#include "runtime/tet_cutting.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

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
    std::size_t total = 0;
    for (auto& l : local) total += l.size();
    std::vector<uint64_t> keys;
    keys.reserve(total);
    for (auto& l : local) {
        keys.insert(keys.end(), l.begin(), l.end());
        std::vector<uint64_t>().swap(l);
    }
    std::sort(keys.begin(), keys.end());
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
    // Pieces go to a per-thread scratch chunk, then back into the chunk's own
    // storage: buffers are reused instead of reallocated at every level.
    tbb::enumerable_thread_specific<TetChunk> scratch;
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        TetChunk& ch = chunks[c];
        std::size_t n = ch.tets.size(), first = n;
        for (std::size_t i = 0; i < n; ++i)
            if (crosses(ch.tets[i], cls)) {
                first = i;
                break;
            }
        if (first < n) {
            TetChunk& next = scratch.local();
            next.tets.clear();
            next.tag.clear();
            for (std::size_t i = first; i < n; ++i) {
                const Tet& t = ch.tets[i];
                int32_t tag = ch.tag[i];
                if (!crosses(t, cls)) {
                    next.tets.push_back(t);
                    next.tag.push_back(tag);
                    continue;
                }
                int8_t s[4] = {cls[t[0]], cls[t[1]], cls[t[2]], cls[t[3]]};
                cut_tet(t, s, lookup, [&](const Tet& piece) {
                    next.tets.push_back(piece);
                    next.tag.push_back(tag);
                });
            }
            ch.tets.resize(first);
            ch.tag.resize(first);
            ch.tets.insert(ch.tets.end(), next.tets.begin(), next.tets.end());
            ch.tag.insert(ch.tag.end(), next.tag.begin(), next.tag.end());
        }
        if (progress) progress->advance();
    });
}

}  // namespace strata::detail
