// What the procedural-feature scan (runtime/procedural_features.h) finds in
// one procedural range: features of its material function thinner than the
// lattice edges, lost where they lie between two vertices of one material.
// Kept apart from the scan so the mesher's public stats can carry it.
#pragma once
#include <cstddef>

#include "runtime/material.h"
#include "runtime/vec3.h"

namespace strata {

struct HiddenFeatures {
    std::size_t edges = 0;          // distinct edges of the range's tets
    std::size_t edges_checked = 0;  // ... whose ends F gives one material
    std::size_t edges_hidden = 0;   // ... with another material at an interior point
    double longest_edge = 0;        // of the range's edges: features at least this wide are never lost
    // The narrowest hidden chord of all (ties: the smallest edge key); 0: none.
    double narrowest = 0;
    // The feature lost on the most edges (ties: the smaller pair), if any,
    // by robust figures, as corner-clipping chords are short at any resolution:
    MaterialId outer = kNoMaterial;   // F at the edges' ends
    MaterialId hidden = kNoMaterial;  // F inside the chords
    std::size_t pair_edges = 0;       // edges hiding it
    double width = 0;                 // its width: a low quantile of its chords
    Vec3 where{};                     // an example: that chord's midpoint
    double finer = 0;                 // how much finer a lattice shows it: a high quantile of edge length / chord
};

}  // namespace strata
