// Sliver repair: improve_mesh's repair mode (ImproveOptions::
// repair_below_dihedral_deg > 0), for models in which only a few tets are
// bad (a warped lattice, TetGen output): their cost is the bad tets, not
// the model.
//
//   score every tet (parallel; dihedral score, runtime/dihedral_score.h)
//   Q = tets scoring below `below` (a dihedral angle outside [below, above])
//   while Q is not empty: t = worst tet of Q
//     skip t if it failed before and nothing around it changed since
//     try: 2->3 flips of its faces, edge removal on its edges (3->2, 4->4,
//          larger rings, 2->2 and 4->4 across interfaces, 2->2 on the
//          boundary); half-edge collapses of its short edges (< collapse
//          length * h, best first); smoothing of its vertices (Laplacian,
//          then optimisation-based, then a compass search on the star's
//          minimum; sliding on an interface, with a volume-preserving
//          normal correction)
//     success: queue the bad tets the action made, reshaped or touched
//     failure: remember when t was tried (and give up on t after
//              repair_max_tries_per_tet failures)
//
// Every action must raise the minimum score of the tets it touches (flips
// and collapses: the tets replaced vs the new ones; smoothing: the star)
// and pass improve_mesh's interface checks (normal turn, distance to the
// original interface, material volume budget) at their initial, unrelaxed
// tolerances. Flips never mix materials; collapses keep every material
// region's topology (link condition). Sequential and deterministic; the
// setup (scores, interface triangles) is parallel and deterministic too.
// Internal to mesh_improve.
#pragma once
#include "runtime/mesh_improve.h"

namespace strata::improve {

ImproveStats repair_mesh(TetModel& model, const ImproveOptions& options);

// More than repair_crowded_fraction of the tets bad: features thinner than
// the lattice, which local actions mostly cannot mend (fewer tries each, no
// compass search).
inline bool crowded(std::size_t bad, std::size_t tets, const ImproveOptions& options) {
    return static_cast<double>(bad) > options.repair_crowded_fraction * static_cast<double>(tets);
}

}  // namespace strata::improve
