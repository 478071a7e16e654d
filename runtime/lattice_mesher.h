// The lattice mesher (paper §4.3): every cube of the sampling lattice becomes
// five tets (the central tet's orientation alternating with the parity of
// i+j+k so face diagonals match), then every tet is cut at the layer
// boundaries of every volume, in precedence order, each level by a conforming
// plane cut of the linear interpolant (runtime/tet_cutting.h). Tets in
// procedural layers are then subdivided along the procedural material
// boundaries. Each final tet gets the material of the first volume whose
// range at the tet gives one; tets no volume claims are air and dropped.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "runtime/hidden_features.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_model.h"

namespace strata {

// The background lattice's tets: five per cube (corner-sharing tets of
// radius ratio 0.732 around a regular one, mean 0.786), or body-centred
// cubic (runtime/bcc_lattice.h: a centre vertex per cell, 12 congruent tets
// of radius ratio 0.949 per cell, dihedral angles 60 and 90 degrees).
enum class LatticeKind { Five, Bcc };

// The adaptive mesher's background lattice. Bisection: the Kuhn bisection
// hierarchy (runtime/graded_lattice.h) with BCC cells where it is fine
// (runtime/adaptive_bcc_band.h). Octree: the graded BCC lattice of a
// balanced octree (runtime/octree_bcc_lattice.h). Measured on the nested
// spheres and the layered armadillo (bench/bench_adaptive.cpp, BENCH_LATTICE):
// with every interface at the lattice spacing, bisection needs about 20 %
// fewer tets, both at a mean radius ratio over 0.83; where `accuracy`
// coarsens interfaces, the octree's coarse tets are BCC tets, mean radius
// ratio 0.79-0.83 against 0.64, at about the same tets for the same
// Hausdorff distance (about 1.5x the tets at equal RMS error).
// Auto takes the octree where some level may be coarsened, else bisection.
enum class AdaptiveLattice { Auto, Bisection, Octree };

struct LatticeOptions {
    // Field values within snap * h of a level count as on the level (the cut
    // then passes through the vertex instead of making a sliver next to it),
    // capped at a quarter of the volume's thinnest layer. Snapping moves
    // interfaces by up to snap * h, an O(h) volume error, so the default is
    // tiny and keeps the O(h^2) convergence; 0.1 raises the minimum dihedral
    // angle about tenfold (nested spheres, 40 cells: 0.42 -> 4.4 degrees)
    // at a cost in accuracy that no longer shrinks as h^2.
    // Default 0: snapping makes every vertex near a saddle of the field "on
    // the level", and around an edge whose two ends are both on the level the
    // tets can alternate inside/outside, pinching the boundary into a
    // non-manifold edge (seen on the lumpy candy and the urban tree). Without
    // snapping the boundary is the level set of a generic piecewise-linear
    // function, a closed 2-manifold; the slivers it leaves are the mesh
    // improvement step's job (paper §4.4).
    double snap = 0;
    // Warp lattice vertices whose nearest crossing of a level lies within
    // this fraction of an edge onto the level before cutting it
    // (runtime/lattice_warp.h: isosurface stuffing / lattice cleaving). The
    // interface then passes through them instead of leaving a sliver, and
    // it still interpolates the level set (O(h^2)). 0 = off; < 0.5.
    double warp = 0.3;
    // With warping: vertices of earlier cuts may slide along edges lying in
    // their interfaces onto a later cut that crosses them close by (a
    // procedural boundary across a layer, another volume's level), instead
    // of leaving a needle beside the junction (WarpAccess::slidable).
    bool slide = true;
    // Adaptive background lattice (paper §4.4; runtime/graded_lattice.h):
    // tets of lattice spacing only where a level crosses, coarser ones (up
    // to 2^adaptive_levels cells) elsewhere, conforming, no hanging nodes.
    bool adaptive = false;
    int adaptive_levels = 3;
    // Adaptive: the lattice stays fine one cell around the cells a fine
    // level crosses, and every fine cell becomes a BCC cell
    // (runtime/adaptive_bcc_band.h: 12 tets, a centre with tricubic values),
    // so the interfaces there are the uniform BCC lattice's; false: Kuhn
    // tets (6 a cell, long diagonals: about 1.3-4x the interface error).
    bool adaptive_bcc = true;
    // Adaptive with BCC cells (adaptive_bcc): which graded lattice.
    AdaptiveLattice adaptive_lattice = AdaptiveLattice::Auto;
    // Background lattice of the uniform path (ignored when adaptive). Bcc
    // has 12 tets a cell against 5 (about 2.3x the tets at the same
    // resolution, 1.7x the time), higher quality and, with its centres'
    // tricubic values, smaller interface errors; at (5/12)^(1/3) of the
    // resolution it has the five-tet tet count (bench/bench_warp.cpp).
    LatticeKind kind = LatticeKind::Bcc;
    // Bcc: the cell centres may warp onto levels too (they lie on no
    // interface before the cuts).
    bool warp_centres = true;
    // Where a level crosses a coarse tet, the tet may stay coarse if the
    // linear interpolant of its vertices is within this distance (field
    // units) of the samples inside it near the level, for every volume
    // crossing there; a layer's own LayerRange::accuracy (>= 0), and a
    // material's Material::accuracy, override it for their levels (the
    // strictest wins). <= 0 (default): interfaces at the lattice spacing,
    // in BCC cells -- the uniform BCC lattice's very interfaces, with 54 %
    // of its tets on nested spheres at 96 cells (bench/bench_adaptive.cpp).
    // Coarsened interfaces pay on shapes with thin parts (the armadillo
    // sampled at 144 cells: a third of the uniform count at equal Hausdorff
    // distance), not on smooth ones (the spheres).
    double adaptive_accuracy = 0;
    // Adaptive: refuse (RuntimeError, Resource) before cutting when the
    // graded lattice's tets would need more than this many bytes
    // (kBytesPerLatticeTet each); 0 = unchecked. sample_scene cannot
    // estimate them (SamplingOptions::tets_per_cell).
    std::size_t max_memory = 0;
    // Don't cut at a volume's levels where a higher-priority volume already
    // claims every tet around (the result is conforming either way).
    bool skip_claimed = true;
    // Move the vertices that lie on one level and one interface off it, by
    // the least-squares amount that puts their triangles across the level
    // set instead of under it (runtime/interface_fit.h). On the nested
    // spheres at 30 cells: volume error 0.50 % -> 0.05 %, interface distance
    // -39 % (max) and -49 % (RMS); on the layered armadillo 8-13 % less RMS
    // at 32-128 cells and 12-13 % adaptive at 144 (its largest errors sit at
    // features thinner than the lattice: bench/bench_adaptive.cpp). Costs
    // 7-9 % of `strata run`'s default pipeline on the spheres (3.7-4.8 ms of
    // 51 ms at 30 cells).
    // false (`strata run --no-fit`): every interface vertex on its level.
    bool fit_interfaces = true;
    // Bisection steps locating procedural material boundaries on edges.
    int bisection_steps = 20;
    // Procedural crossings are kept at least this fraction of an edge from
    // its ends (avoids needle tets where the function changes at a vertex).
    double procedural_margin = 0.02;
    bool progress = true;
};

// What the mesher found of a procedural range's material function that the
// lattice cannot show (runtime/procedural_features.h): features thinner
// than the edges, lying between two vertices the function gives the same
// material, are lost there.
struct ProceduralFeatureStats : HiddenFeatures {
    int origin = -1;       // LayerRange::origin of the range (the layer it came from)
    std::string function;  // Substance::procedural_name
    double seconds = 0;    // detection time
};

struct LatticeStats {
    std::size_t lattice_tets = 0;     // background tets: five (Bcc: 12) per non-air cell, or the adaptive lattice's
    std::size_t levels_cut = 0;       // level passes run
    std::size_t procedural_passes = 0;
    std::size_t crossing_vertices = 0;
    std::size_t warp_candidates = 0, warped = 0;  // lattice vertices near a level / moved onto it
    std::size_t warp_refused_pinch = 0, warp_refused_inversion = 0, warp_refused_incomplete = 0;
    std::size_t warp_refused_other_level = 0;
    std::size_t peak_tets = 0;        // before dropping air
    std::size_t interface_fit_candidates = 0, interface_fit_moved = 0;  // fit_interfaces: vertices fitted / moved
    double interface_fit_seconds = 0;
    // Adaptive: the smallest accuracy (field units) any level or material
    // is held to; 0 when some interface stays at the lattice spacing
    // (accuracy 0), and on the uniform lattices. > 0: every interface may
    // be coarsened (see coarsened_repair_tolerance in mesh_improve.h).
    double min_accuracy = 0;
    // Adaptive: the background lattice used (Bisection or Octree; Auto on
    // the uniform lattices).
    AdaptiveLattice adaptive_lattice = AdaptiveLattice::Auto;
    std::vector<ProceduralFeatureStats> procedural_features;  // one per procedural range meshed
    double seconds = 0;
};

// Throws RuntimeError (Resource) if the lattice is too large to index with
// 32-bit vertex ids, (BadInput) if a volume's sample count does not match.
TetModel mesh_lattice(const SampledScene& scene, const MaterialTable& materials, const LatticeOptions& options = {},
                      LatticeStats* stats = nullptr);

}  // namespace strata
