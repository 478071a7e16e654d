// The adaptive lattice for a tet count: `mesher = adaptive` with `tets = N`
// and no accuracy set. Simplifying the lattice with every interface at the
// lattice spacing down to N is the slow way there (improve_mesh, 3-20 k tets
// a second); the paper's other §4.4 tool, coarsening where interpolation is
// accurate, gets most of the way at lattice speed. So the accuracy is
// chosen for N: the coarsest lattice (the largest accuracy tried) with at
// least N tets, and improve_mesh simplifies only the rest, moving the
// interfaces less. Through `strata run` (docs/mesh-quality.md, "Getting N
// tets"): three spherical shells at 20 cells to 15 000 tets 11.5 -> 1.2 s,
// volume errors 0.67-0.79 % -> 0.08-0.22 %, min dihedral 13.9 -> 17.0
// degrees; the layered armadillo at 48 cells to half 15.9 -> 4.9 s.
#pragma once
#include <cstddef>

#include "runtime/lattice_mesher.h"

namespace strata {

struct CountSearch {
    double accuracy = 0;          // chosen (field units; 0: none, the lattice as asked)
    std::size_t first_tets = 0;   // the lattice as asked (every interface at the lattice spacing)
    int lattices = 0;             // lattices meshed, the first included
};

// mesh_lattice(scene, materials, options) if options is not adaptive,
// target is 0, some layer or material (or options.adaptive_accuracy) sets
// an accuracy, or that lattice has at most kCountSlack * target tets.
// Otherwise lattices at LatticeOptions::adaptive_accuracy = a * h are tried
// (a = 0.1, 0.4, 1.6, 6.4 until one has fewer than `target` tets, then
// bisection in log a; at most 12 lattices in all, stopping at one within
// kCountSlack of the target), and of all those meshed the one with the
// fewest tets, at least `target`, is returned. (The counts fall in steps:
// on a sphere a whole band of cells coarsens at one accuracy, so the
// nearest may be well above the target.) Deterministic (each lattice is).
// stats: the returned lattice's.
constexpr double kCountSlack = 1.15;
TetModel mesh_lattice_for_count(const SampledScene& scene, const MaterialTable& materials, const LatticeOptions& options,
                                std::size_t target, LatticeStats* stats = nullptr, CountSearch* search = nullptr);

}  // namespace strata
