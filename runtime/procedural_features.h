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
// not changed).
//
// A chord bounds the feature's width from above (it equals it on an edge
// crossing the feature square on), but an edge clipping a feature's corner
// has a chord as short as it likes, at any resolution. So besides the
// narrowest chord, the summary describes the feature lost most often (the
// (outer, hidden) pair of materials on the most edges) by robust figures:
// its width is a low quantile of its chords, and the refinement that would
// show it a high quantile of edge length / chord (an edge spanning a feature
// is longer than the chord, so a lattice finer by more than that ratio puts
// a vertex in it on that edge).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/hidden_features.h"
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
    // Quantiles (nearest rank) over the dominant pair's hidden edges: of the
    // chords for its width, of length / chord for the refinement.
    double width_quantile = 0.1;
    double finer_quantile = 0.9;
};

// Scans the edges of the tets of `chunks` tagged `tag`. vertex_material[v]
// is F at vertex v for every vertex of those tets; position(v) its place.
// Parallel (TBB), the same result for any thread count.
HiddenFeatures find_hidden_features(const std::vector<detail::TetChunk>& chunks, int32_t tag,
                                    const int32_t* vertex_material, const std::function<Vec3(int32_t)>& position,
                                    const std::function<MaterialId(const Vec3&)>& F,
                                    const HiddenFeatureOptions& options = {});

}  // namespace strata
