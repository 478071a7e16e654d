// Features of a procedural material function that the lattice misses.
//
// The mesher classifies every vertex of a procedural range by its function F
// and cuts the tets where F changes between an edge's two ends. A feature of
// F thinner than the edges (a mortar joint, a pin stripe) that lies between
// two vertices F gives the same material leaves no trace: the cut never sees
// it. This scan finds such features: on every edge of the range whose two
// ends F gives one material, it evaluates F at a few interior points; where
// one gives another material, bisection from that point towards each end
// locates the feature's chord along the edge. It only reads F (the model is
// not changed) and reports the narrowest chord, which bounds the feature's
// width from above (it equals it on an edge crossing the feature square on).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/material.h"
#include "runtime/tet_cutting.h"
#include "runtime/vec3.h"

namespace strata {

struct HiddenFeatureOptions {
    // Interior points sampled on an edge, evenly spaced (3: t = 1/4, 1/2,
    // 3/4), so a feature crossing an edge square on is found whenever it is
    // wider than 1/(samples + 1) of the edge, and often when narrower.
    int samples = 3;
    // Bisection steps locating each end of a hidden feature's chord.
    int bisection_steps = 20;
};

struct HiddenFeatures {
    std::size_t edges = 0;          // distinct edges of the range's tets
    std::size_t edges_checked = 0;  // ... whose ends F gives one material
    std::size_t edges_hidden = 0;   // ... with another material at an interior point
    double longest_edge = 0;        // of the range's edges
    // The largest ratio of a hidden edge's length to its narrowest chord:
    // the lattice, N times finer, would show every feature found only if
    // N > finer (an edge spanning a feature is longer than its chord).
    double finer = 0;
    // The narrowest hidden chord (ties: the smallest edge key), if any.
    double width = 0;
    Vec3 where{};                    // the chord's midpoint
    uint64_t edge = 0;               // its edge's key (detail::edge_key)
    MaterialId outer = kNoMaterial;  // F at the edge's ends
    MaterialId hidden = kNoMaterial; // F inside the chord
};

// Scans the edges of the tets of `chunks` tagged `tag`. vertex_material[v]
// is F at vertex v for every vertex of those tets; position(v) its place.
// Parallel (TBB), the same result for any thread count.
HiddenFeatures find_hidden_features(const std::vector<detail::TetChunk>& chunks, int32_t tag,
                                    const int32_t* vertex_material, const std::function<Vec3(int32_t)>& position,
                                    const std::function<MaterialId(const Vec3&)>& F,
                                    const HiddenFeatureOptions& options = {});

}  // namespace strata
