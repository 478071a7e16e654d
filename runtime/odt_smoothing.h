// Smoothing of the vertices that lie on no interface: the last step of
// every model `strata run` does not keep as cut (after repair, --improve,
// --tets or TetGen; lang/cli/realize.cpp). Each such vertex moves towards the volume-weighted
// mean of the circumcentres of its tets, the minimiser of the optimal
// Delaunay triangulation energy over its star (L. Chen and J. Xu, "Optimal
// Delaunay triangulations", J. Comput. Math. 22, 2004; P. Alliez,
// D. Cohen-Steiner, M. Yvinec and M. Desbrun, "Variational tetrahedral
// meshing", SIGGRAPH 2005), by the full step, or a half or a quarter of it.
//
// Why: the lattice's tets next to a cut are shaped by the cut, and its
// vertices there stay where the lattice put them; moving them towards the
// cut's side evens those tets out. Vertices on an interface or the outer
// boundary never move, so the interfaces, the boundary and every
// material's volume stay exactly as they were (the tets of a vertex on no
// interface are all of one material, and their union does not change).
//
// A move is kept only if, over the vertex's tets, the smallest dihedral
// angle does not fall, the largest does not rise, the smallest radius ratio
// does not fall, no more of them have a dihedral angle outside
// [below_deg, above_deg] (the repair's bounds) and the mean radius ratio
// rises: the model's extremes never get worse and no tet turns bad. A
// vertex whose star is already round (settled_radius_ratio) as the
// smoothing starts, or when its turn comes, is not tried.
// The vertices to try are processed in colour classes (no two of a class
// share a tet; greedy colouring in vertex order), each class in parallel:
// the result does not depend on the thread count.
#pragma once
#include <cstddef>

#include "runtime/tet_model.h"

namespace strata {

struct OdtSmoothingOptions {
    // One sweep gives most of the gain (bench/bench_interior_smoothing.cpp:
    // a second adds 10-40 % of the first one's for about as much time again).
    int sweeps = 1;
    double below_deg = 12, above_deg = 162;
    // A vertex whose star's worst tet has at least this radius ratio is
    // left where it is: such stars hold no angle near the bounds, and
    // moving them is most of the tries for little of the gain (the spheres
    // at 30 cells: 68 % of the tries, 2.6 % of the radius ratio gained;
    // the mean radius ratio the same to three digits on the spheres at 30
    // and 40 cells and the armadillo at 36, 48 and 144 adaptive, for
    // a quarter less smoothing time; bench/bench_interior_smoothing.cpp).
    // 1 or more: every vertex is tried.
    double settled_radius_ratio = 0.8;
    // Measure the mean radius ratio before and after (the stats' two
    // fields; 0 otherwise): two passes over every tet, 15 % of the
    // smoothing's time on the 193 k tets of the spheres at 30 cells.
    bool measure_radius_ratio = true;
};

struct OdtSmoothingStats {
    std::size_t candidates = 0;  // vertices on no interface or boundary
    std::size_t moves = 0;       // accepted moves, over all sweeps
    double mean_radius_ratio_before = 0, mean_radius_ratio_after = 0;
    double seconds = 0;
};

// Leaves tets, materials and adjacency as they are (builds the adjacency
// first if the model has none).
OdtSmoothingStats smooth_interior_vertices(TetModel& model, const OdtSmoothingOptions& options = {});

// Every tet's shape as the smoothing measures it, taken in one pass with
// the count of bad tets by the repair's test (dihedral_score.h's
// BadTetTest, as scan_dihedrals counts): for `strata run`, which asks
// whether to repair before it smooths, and where nothing is bad smooths
// from these shapes instead of measuring every tet a second time (a pass
// of 3 ms on the 193 k tets of the spheres at 30 cells). Stops early once
// a tet is bad (then only bad() > 0 is meaningful, and the shapes are
// not kept). Valid for the model as scanned only.
class TetShapeScan {
public:
    TetShapeScan();
    ~TetShapeScan();
    TetShapeScan(TetShapeScan&&) noexcept;
    TetShapeScan& operator=(TetShapeScan&&) noexcept;
    std::size_t bad() const { return bad_; }

private:
    friend TetShapeScan scan_tet_shapes(const TetModel&, double, double);
    friend OdtSmoothingStats smooth_interior_vertices(TetModel&, const OdtSmoothingOptions&, TetShapeScan&&);
    struct Store;
    Store* store_ = nullptr;  // every tet's shape, or null
    std::size_t bad_ = 0;
};
TetShapeScan scan_tet_shapes(const TetModel& model, double below_deg, double above_deg);

// The same smoothing (the same model, byte for byte), from the shapes of
// a scan of this model as it stands; a scan that found a bad tet holds no
// shapes, and then the smoothing measures the tets itself.
OdtSmoothingStats smooth_interior_vertices(TetModel& model, const OdtSmoothingOptions& options, TetShapeScan&& scan);

}  // namespace strata
