// Conforming cut of tetrahedra at one level of a per-vertex classification
// (internal to the runtime: used by the lattice mesher and TetModel::cut_at_level).
//
// Every vertex has a class -1 / 0 / +1 (below, on, above the level). A tet
// with vertices on both strict sides is cut along the level: edges with
// endpoints of opposite strict class get one crossing vertex each (shared
// through an edge key, so neighbours use the same one), and the two sides
// (tet, pyramid or prism) are split into tets. Quads are split along the
// diagonal through their vertex with the smallest global id, a rule that only
// depends on the quad itself, so every face is triangulated identically from
// both of its tets: the result is conforming (no T-junctions), and since the
// rule induces no cycles on a prism, each prism splits into three tets.
// Vertices classed 0 let the cut pass through them, which is how values at
// (or within epsilon of) the level are treated consistently.
#pragma once
#include <array>
#include <cstdint>
#include <memory_resource>
#include <vector>

#include "runtime/tet_model.h"

namespace strata {
class Progress;
}

namespace strata::detail {

inline uint64_t edge_key(int32_t a, int32_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}
inline int32_t key_lo(uint64_t k) { return static_cast<int32_t>(k >> 32); }
inline int32_t key_hi(uint64_t k) { return static_cast<int32_t>(k & 0xffffffffu); }

// Tets with a payload every piece inherits (a parent index, a substance tag).
// The storage may come from a memory resource (the lattice mesher's
// huge-page arena, runtime/huge_arena.h); the default is the heap.
struct TetChunk {
    std::pmr::vector<Tet> tets;
    std::pmr::vector<int32_t> tag;
    TetChunk() = default;
    explicit TetChunk(std::pmr::memory_resource* r) : tets(r), tag(r) {}
};

// True if the tet has vertices of both strict classes.
inline bool crosses(const Tet& t, const int8_t* cls) {
    int8_t lo = 1, hi = -1;
    for (int i = 0; i < 4; ++i) {
        lo = std::min(lo, cls[t[i]]);
        hi = std::max(hi, cls[t[i]]);
    }
    return lo < 0 && hi > 0;
}

// The number of pieces cut_tet makes of the tet (1 if it does not cross):
// one vertex alone on its side 4, two against two 6, with one vertex on
// the level 3, with two 2.
inline int piece_count(const Tet& t, const int8_t* cls) {
    int nn = 0, np = 0;
    for (int i = 0; i < 4; ++i) {
        nn += cls[t[i]] < 0;
        np += cls[t[i]] > 0;
    }
    if (nn == 0 || np == 0) return 1;
    switch (4 - nn - np) {
        case 0: return (nn == 1 || np == 1) ? 4 : 6;
        case 1: return 3;
        default: return 2;
    }
}

// The sorted unique keys of per-chunk lists that are each sorted and unique
// (emptied on the way): how edge gatherings over chunks end.
std::vector<uint64_t> merge_edge_keys(std::vector<std::vector<uint64_t>>& per_chunk);

// Sorted unique keys of the edges that cross (endpoint classes -1 and +1) in
// tets that cross. Parallel over chunks, deterministic.
std::vector<uint64_t> collect_crossing_edges(const std::vector<TetChunk>& chunks, const int8_t* cls);

// Replaces every crossing tet by its pieces. The crossing vertex of the edge
// with key keys[r] has id first_new + r. Parallel over chunks, deterministic.
void cut_chunks(std::vector<TetChunk>& chunks, const int8_t* cls, const std::vector<uint64_t>& keys,
                int32_t first_new, Progress* progress = nullptr);

// Cuts one positively oriented tet; `cross(a, b)` gives the id of the crossing
// vertex on edge (a, b); `emit(Tet)` receives positively oriented pieces.
template <class Cross, class Emit>
void cut_tet(const Tet& t, const int8_t s[4], Cross&& cross, Emit&& emit);

}  // namespace strata::detail

#include "runtime/tet_cutting_impl.h"
