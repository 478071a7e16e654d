// The TetGen back end: an unstructured, quality-driven alternative to the
// lattice mesher's tets. The lattice model's material interfaces and outer
// boundary (TetModel::interface_surfaces) become a piecewise linear complex
// with one region per connected material region (seeded at the centroid of
// one of its tets); TetGen ("pq...A") fills it with Delaunay-refined tets
// whose region attributes map back to materials. The surfaces are kept
// (TetGen may split their triangles but not move them), so material volumes
// match the lattice model's (exactly without the surface clean-up below,
// within surface_tolerance * h with it).
#pragma once
#include <cstddef>

#include "runtime/tet_model.h"

namespace strata {

struct TetgenOptions {
    // Desired tet count; 0 = whatever the quality bound needs. TetGen takes
    // a maximum tet volume (-a), set to `volume_slack` * total / target_tets,
    // so the count comes out near the target when the surfaces allow it
    // (surfaces finer than that dictate more).
    std::size_t target_tets = 0;
    double volume_slack = 1.5;
    // -q<radius_edge>/<min_dihedral_deg>: TetGen's quality bounds.
    double radius_edge = 1.414;
    double min_dihedral_deg = 12.0;
    // -Y: no Steiner points on the surfaces (their triangles stay exactly
    // the lattice's; quality next to them is then bounded by theirs).
    bool preserve_surfaces = true;
    // -O<level>: TetGen's mesh optimisation level (0..10).
    int optimize_level = 4;
    // Clean the surfaces first (runtime/surface_remesh.h: flips, short-edge
    // collapses, tangential smoothing within surface_tolerance * h of the
    // lattice's surfaces). The lattice's cut triangles have angles of a few
    // degrees, which bound TetGen's tets next to them. If TetGen rejects the
    // cleaned surfaces, the lattice's own are used.
    bool remesh_surfaces = true;
    double surface_tolerance = 0.05;
    double length_scale = 0;  // h; 0 = estimated from the tets (as improve_mesh does)
    // Then run improve_mesh (runtime/mesh_improve.h) on TetGen's tets:
    // TetGen's refinement bounds the radius-edge ratio but leaves slivers;
    // flips and smoothing remove most. With target_tets set and TetGen's
    // count above it, this also simplifies towards the target.
    bool improve = true;
    bool progress = true;  // (TetGen itself is always run quietly, -Q)
};

struct TetgenStats {
    std::size_t input_points = 0, input_triangles = 0, regions = 0;
    std::size_t output_points = 0, tets = 0, dropped_tets = 0;  // dropped: in no region (enclosed air)
    bool remeshed = false;  // the cleaned surfaces were used
    double surface_min_angle_before_deg = 0, surface_min_angle_deg = 0;
    std::size_t tetgen_tets = 0;  // before improve_mesh
    double seconds = 0;
};

// The material table is copied; tets get default colours, no tet_params.
// Throws RuntimeError(BadInput) if the model has no tets or TetGen rejects
// the surfaces (e.g. self-intersecting), naming TetGen's error.
TetModel mesh_tetgen(const TetModel& lattice_model, const TetgenOptions& options = {}, TetgenStats* stats = nullptr);

}  // namespace strata
