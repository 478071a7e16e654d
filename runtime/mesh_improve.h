// Mesh improvement and simplification (paper §4.4): the lattice mesher's
// model gets fewer, better shaped tets while its material interfaces and
// outer boundary stay where they were (within a tolerance).
//
//   for q = 0 .. 10:
//     T = { tets with Quality(t) <= q }        (runtime/tet_quality.h)
//     for each t in T try: 2->3 flips and edge removals (3->2, 4->4, larger
//       rings; across an interface the 2->2 flip on each side, on the outer
//       boundary the 2->2 flip), half-edge collapses, moving a vertex to the
//       average of its neighbours (then optimisation-based smoothing)
//
// An action is refused if it lowers the minimum Quality of the tets it
// touches, inverts or flattens a tet, mixes materials (flips only among tets
// of one material; collapses keep every material region's topology, checked
// with the link condition of each region), or degrades an interface beyond
// the tolerance: a vertex on an interface (or on the outer boundary) moves
// only along it and collapses only onto a neighbour along the same
// interface(s); the new interface triangles must stay within tol * h of the
// original interface, keep their normals (no flips, bounded turn), and each
// material's volume must stay within `volume_tolerance` of the original.
// If the target count is not met after a pass, the interface and volume
// tolerances are relaxed (as the paper says) and the collapse quality floor
// lowered (see simplify_floor), and the loop repeated. docs/mesh-quality.md
// has the details and measurements.
//
// Sequential and deterministic: the same model in gives the same model out.
//
// Repair mode (repair_below_dihedral_deg > 0, runtime/sliver_repair.h): for
// models in which only a few tets are bad (the warped lattice leaves them
// where interfaces meet, in thin layers, where a warp was refused): only the
// tets with a dihedral angle outside [below, above] and their surroundings
// are worked on, worst first, each action raising the minimum dihedral
// score of the tets it touches; no simplification. Its cost is the bad
// tets plus a linear setup of a few tens of milliseconds per 300 k tets.
//
//   ImproveOptions o;
//   o.repair_below_dihedral_deg = 12;   // and repair_above_dihedral_deg = 162
//   ImproveStats st = improve_mesh(model, o);   // st.bad_before, st.bad_after, ...
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "runtime/tet_model.h"

namespace strata {

struct ImproveOptions {
    // Desired tet count; 0 = improve quality only (the ideal volume of the
    // Quality score is then the model's mean tet volume).
    std::size_t target_tets = 0;
    // How far (in units of the lattice spacing h) an interface may move from
    // the original one, at first ...
    double interface_tolerance = 0.05;
    // ... and how far it may be relaxed (x relax_factor per pass) when the
    // target is not met.
    double max_interface_tolerance = 0.2;
    double relax_factor = 2.0;
    // A new interface triangle's normal may turn at most this much.
    double max_normal_change_deg = 30.0;
    // Each material's volume stays within this fraction of the original at
    // first, relaxed (x relax_factor per pass) up to max_volume_tolerance
    // while the target is unmet: collapses on convex interfaces always cut
    // a little volume off (the new triangles are chords).
    double volume_tolerance = 0.002;
    double max_volume_tolerance = 0.008;
    // Simplifying (target_tets > 0), a collapse may also lower the minimum
    // quality of the tets around it as long as none ends below this floor
    // (Quality, 0..10): the paper's rule alone stalls well above half the
    // lattice's count, since collapsing a vertex of a regular lattice always
    // distorts some tet. Lowered by simplify_floor_step after each pass that
    // misses the target, down to min_simplify_floor.
    double simplify_floor = 6.5;
    double simplify_floor_step = 0.5;
    double min_simplify_floor = 4.0;
    // Passes of the q = 0..10 loop (each pass after the first relaxes the
    // interface tolerance while the target is unmet).
    int max_passes = 8;
    // The lattice spacing h; 0 = estimated from the tets (cube root of six
    // times the median tet volume, exact for the five-tet lattice).
    double length_scale = 0;
    // Quality score blend (paper: 0.7).
    double alpha = 0.7;
    bool progress = true;
    // Keep the answers the loop asks again of an unchanged neighbourhood
    // (a vertex's interface faces and collapse candidates, edge removals
    // that failed for their ring alone, the cached qualities as scores):
    // the same decisions, faster (docs/mesh-quality.md). false asks every
    // question afresh, for the tests that check the answers are the same.
    bool reuse_answers = true;

    // --- repair mode (runtime/sliver_repair.h) ------------------------------
    // > 0: repair instead of improve. Only "bad" tets -- a dihedral angle
    // below this (degrees) or above repair_above_dihedral_deg -- and their
    // neighbourhoods are worked on: flips (2-3, 3-2, 4-4, edge removal, 2-2
    // and 4-4 across interfaces), vertex smoothing (Laplacian, then
    // optimisation-based; sliding on interfaces) and collapses of a bad
    // tet's short edges. Each action must raise the minimum dihedral score
    // (runtime/dihedral_score.h) of the tets it touches and pass the
    // interface and volume checks above (interface_tolerance,
    // volume_tolerance, max_normal_change_deg: not relaxed); the loop runs,
    // worst tet first, until no bad tet can be improved. No
    // simplification: target_tets, the relaxation and the Quality score
    // are not used. Cost: a linear setup with a small constant, plus work
    // proportional to the bad tets. 0 = the improve_mesh loop above.
    double repair_below_dihedral_deg = 0;
    double repair_above_dihedral_deg = 162;
    // Repair collapses only edges of a bad tet shorter than this * h.
    double repair_collapse_length = 0.5;
    // Repair stops after this many successful actions per initially bad
    // tet (a safety net against cycling; 0 = no limit).
    int repair_max_actions_per_tet = 50;
    // A bad tet on which every action failed is tried again whenever its
    // surroundings change, at most this many times (1..255; 0 = no limit:
    // until no bad tet can be improved). A limit bounds the cost where bad
    // tets cannot be repaired: two nearly coincident spheres in precedence
    // (48 cells, 1.5 % bad junction tets) failed 95 times per bad tet, 41 s
    // of retries when a neighbour moved a little; 16 takes 12 s and leaves
    // as many (6427 against 6465 of 745 k), while the paper scripts, whose
    // tets need a try or two (the demo: 13.6 k tries for 15 k bad tets),
    // keep their angles and bad counts (the demo 5 tets more of 882 k;
    // 4 leaves it 6 tets at 11.4 degrees instead of 3 at 11.7).
    int repair_max_tries_per_tet = 16;
    // And where more than this fraction of the tets is bad, each gets at
    // most repair_crowded_tries tries. So many bad tets
    // mean features thinner than the lattice spacing (the urban tree's 0.01
    // mortar joints at h = 0.05: 6 % bad), most of which no local action
    // can mend; the limit keeps repair's time near linear there (46 s -> 21 s
    // on that model) while models with a few bad tets (demo candy 1.5 %,
    // almond candy 2 0.6 %) get every try they need.
    double repair_crowded_fraction = 0.02;
    int repair_crowded_tries = 2;
    // Smoothing a vertex whose star keeps a bad tet after the Laplacian and
    // gradient steps: a compass search on the star's minimum score (26
    // directions, steps 0.2 h halving to 0.0125 h). The gradient step
    // follows one worst tet at a time and stalls where two bad tets of the
    // star pull the vertex apart. The layered armadillo sampled at 288
    // cells with accuracy 0.3 h (octree lattice, session 11): without it,
    // a cluster of 5-6 needles along a knife edge of the skin's inner level
    // survives every rung of the tolerance ladder. Not where the input is
    // crowded with bad tets (repair_crowded_fraction), and in
    // repair_with_tolerance_ladder not in its first repair, only in the
    // rungs (coarsened models) and the second pass (a few bad tets left): a
    // failing search costs about 130 evaluations of the star, and where
    // thousands of bad tets cannot be mended that is minutes (two spheres
    // of radius 1 in precedence, 0.05 apart, 48 cells, 1 % bad: 12 s of
    // repair became 187 s, and 5.9 k tets stayed bad instead of 5.2 k).
    bool repair_compass_search = true;
    // Repair's last action on a bad tet: split one of its edges (longest
    // first) inside one material at a new vertex, placed by a compass search
    // in the ring of tets round the edge; kept only if every tet of the ring
    // is then within the bounds (runtime/edge_split.cpp). Adds a vertex and
    // as many tets as the ring had. Not where the input is crowded, and in
    // repair_with_tolerance_ladder only in the second pass: in the rungs it
    // changes their course (measured, session 12: through `strata run` the
    // armadillo at 200 and 288 cells, clean without it, kept 1-5 bad tets
    // with it in the rungs in three of four variants tried; with it in
    // every rung the one variant that stayed clean took 1.4x as long on two
    // nearly coincident spheres, whose bad tets mostly cannot be mended).
    bool repair_edge_split = true;
    // repair_with_tolerance_ladder: where the kept repair still leaves a few
    // bad tets (at most repair_second_pass_max_fraction of the tets), the
    // kept model is repaired once more, its interfaces now the reference,
    // at min(kept tolerance, this) * h, with the compass search; kept if it
    // leaves fewer bad tets with the same topology. 0 = no second pass. A
    // fresh pass starts from shapes the first one reached, with fresh try
    // counts: on the armadillo at 200 and 288 cells (octree, accuracy
    // 0.2-0.5 h) the last 4-5 bad tets go, where raising the first pass's
    // tolerance or its try and action limits does not (session 11).
    double repair_second_pass_tolerance = 0.1;
    double repair_second_pass_max_fraction = 0.0005;
    // Volume-preserving placement of interface vertices. Smoothing: after
    // the move along the interface, remove the displacement's component
    // along the gradient of the material volume on one side, so the
    // volumes on both sides stay as they were (exactly: a tet's volume is
    // affine in each vertex). Sliding alone shrinks convex materials (the
    // new triangles are chords). Default on in repair mode, off in the
    // improve loop (whose results it changes; opt in).
    bool repair_preserve_volume = true;
    bool improve_preserve_volume = false;
    // Collapsing v -> w on one interface (either mode): then move w along
    // that gradient to give back the volume the collapse cut off, if the
    // moved w passes every check and lowers no score (else w stays). Off by
    // default: on the unwarped spheres it cuts repair's volume drift from
    // 0.018 % to 0.011 % but leaves 5 bad tets instead of 0 (w leaves the
    // interface by up to tol * h).
    bool collapse_preserve_volume = false;
};

struct ImproveStats {
    std::size_t tets_before = 0, tets_after = 0;
    std::size_t vertices_before = 0, vertices_after = 0;
    std::size_t flips_23 = 0, flips_32 = 0, flips_22 = 0, flips_44 = 0;
    std::size_t edge_removals = 0;  // other edge removals: larger rings, interface and boundary flips, caps
    std::size_t collapses = 0, smooths = 0;
    std::size_t relabels = 0;  // repair: folded tets given a neighbour's material (then flipped or collapsed)
    std::size_t edge_splits = 0;  // repair: edges split at a new vertex (repair_edge_split)
    int passes = 0;
    double final_interface_tolerance = 0;  // in units of h
    double length_scale = 0;               // h used
    double min_quality_before = 0, min_quality_after = 0;
    bool target_met = true;  // false if target_tets was not reached within max_passes
    double seconds = 0;
    // Repair mode: tets outside [below, above] before and after, the
    // extreme dihedral angles (degrees) over the whole model, how many bad
    // tets were tried, the setup (scoring, indices) and write-back times.
    std::size_t bad_before = 0, bad_after = 0;
    double min_dihedral_before = 0, min_dihedral_after = 0;
    double max_dihedral_before = 0, max_dihedral_after = 0;
    std::size_t repair_tries = 0;
    // repair_with_tolerance_ladder: the tolerance (in h) of a second pass
    // that was kept (0: none). The interfaces then lie within
    // final_interface_tolerance + this of the unrepaired ones.
    double second_pass_tolerance = 0;
    double setup_seconds = 0, write_seconds = 0;
};

// The repair `strata run` makes by default: repair mode toward the angle
// goals (kGoodMinDihedralDeg .. kGoodMaxDihedralDeg, runtime/tet_quality.h)
// on a lattice of spacing h, without a progress bar; every other option at
// its default. (The benches that time or measure that pipeline use it too.)
ImproveOptions default_repair_options(double h);

// How far (in units of h) repair may move the interfaces of a model whose
// every interface was coarsened by the adaptive lattice
// (LatticeStats::min_accuracy > 0, in field units; 0 gives the default
// 0.05): 1.5 x the accuracy, between 0.05 and 0.3. A coarsened interface
// already lies about 4x its accuracy from the level set (the layered
// armadillo at 144 cells, accuracy 0.2 h: 0.78 h), and its last slivers sit
// in tets several spacings across, which 0.05 h barely lets repair touch.
double coarsened_repair_tolerance(double min_accuracy, double h);

// Repair mode (options.repair_below_dihedral_deg > 0) at
// options.interface_tolerance; if bad tets remain and max_tolerance is
// larger, the original is repaired again at each of 0.1, 0.2, 0.3 h below
// max_tolerance and at max_tolerance, until one leaves no bad tet. The model
// kept is the first without bad tets, else the one with the fewest (then
// the largest minimum dihedral angle; ties to the smaller tolerance), among
// those with the first repair's topology (the Euler characteristic of every
// material's boundary and interface; a guard, since with more room
// relabelling once pinched a layer 0.24 h thick to a point, before
// relabel_keeps_manifolds). So the result is never worse than the first
// repair's, and is that very model when it left nothing bad.
// Why a ladder and not one larger tolerance: the greedy repair does not
// improve monotonically with its freedom. On the layered armadillo sampled
// at 288 cells, accuracy 0.2 h, tolerances 0.05, 0.15, 0.2, 0.25, 0.3 h left
// 4, 13, 0, 0, 8 bad tets; at 144 cells (accuracy 0.2 and 0.4 h, 3 or 5
// bisection levels) 0.05 h left 3-11 tets at 10.1-11.95 degrees and 0.3 h
// none, with no growth of the interface's distance from the level set
// (bench_adaptive). Then, if bad tets remain, the second pass
// (ImproveOptions::repair_second_pass_tolerance). The stats are the kept
// repair's, with the second pass's counts added (bad_before stays the
// first's); final_interface_tolerance is the kept rung's tolerance and
// second_pass_tolerance the second pass's, if kept; seconds is the whole
// ladder's, the rungs not kept included.
ImproveStats repair_with_tolerance_ladder(TetModel& model, const ImproveOptions& options, double max_tolerance);
// The same into `out`, leaving `input` as it was: for a caller that keeps
// the unrepaired model anyway (`strata run`, to fall back on), the rungs
// start from it instead of from a copy of their own.
ImproveStats repair_with_tolerance_ladder(const TetModel& input, TetModel& out, const ImproveOptions& options,
                                          double max_tolerance);

// The tets repair works on (a dihedral angle outside [repair_below_dihedral_deg,
// repair_above_dihedral_deg], as repair's own score counts them, and any
// tet that is not positively oriented) and the model's extreme dihedral
// angles, in one parallel pass: bad == 0 means repair would leave the model
// as it is. (repair_mesh starts with it, and measures what it left by it.)
// With `stop_at_bad`, the pass ends early once some bad tet is found: then
// only bad > 0 is meaningful (a partial count, the extremes unset); with
// none bad, the result is the full one. (Repair's first look: on a large
// model with bad tets, the whole pass was a tenth of each repair.)
struct DihedralScan {
    std::size_t bad = 0;
    double min_score = INFINITY;  // the smallest dihedral score (runtime/dihedral_score.h)
    double min_deg = INFINITY, max_deg = -INFINITY;
};
DihedralScan scan_dihedrals(const TetModel& model, const ImproveOptions& options, bool stop_at_bad = false);

// Improves (or, with repair_below_dihedral_deg > 0, repairs) `model` in
// place; its neighbours and boundary are rebuilt. A repair that changes
// nothing leaves the model untouched (same arrays, byte for byte).
// Throws RuntimeError(BadInput) if the model has non-positive tets.
ImproveStats improve_mesh(TetModel& model, const ImproveOptions& options = {});

}  // namespace strata
