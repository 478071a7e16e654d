// A least-squares fit of the interface vertices to the level sets they were
// cut at: the lattice mesher's last step (LatticeOptions::fit_interfaces).
//
// Why: a cut puts each interface vertex on its level set, so each interface
// triangle is a chord of the surface and the interface lies inside every
// convex bend of it: half a sagitta off on average, a whole one at the
// triangle's middle, and the material inside a convex interface loses
// volume (0.50 % on the nested spheres at 30 cells). Moved off the level by
// the amount that cancels the mean residual of its fan, a vertex puts its
// triangles across the surface instead of under it (the minimax polygon of
// a circle is not the inscribed one).
//
// Each vertex that lies on exactly one level (level_of) and on one
// interface with a closed fan around it (no junction curve, no corner)
// moves along the level's gradient n by the t that zeroes the mean of the
// field's residual (value minus level) at the vertex and at its fan
// triangles' centroids (from the field's second-order Taylor expansion at
// the vertex: one evaluation a vertex), all taken as moving by t together (the fan's other
// vertices move alike, so one pass reaches about where repeated passes with
// fixed neighbours would):  t = -mean(r) / |grad|,  clamped to max_step of
// the fan's shortest edge; not at all where the gradient is more than 37
// degrees off the fan's normal (a kink or ridge of the field) or the field
// is unknown around.
// Every vertex moves at once; then each moved vertex's tets are checked as
// the model stands, and where one is not positive or the smallest (largest)
// dihedral angle around the vertex ends below (above) the smaller (larger)
// of floor_deg (ceiling_deg) and its value as cut, the vertex takes half its
// step, then a quarter, then none, and its moved neighbours are checked
// again, until every moved vertex passes: no tet leaves those bounds, and
// none already outside gets worse. Each round decides from the positions at
// its start: the result does not depend on the thread count.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/tet_model.h"

namespace strata {

struct InterfaceFitOptions {
    double floor_deg = 15, ceiling_deg = 155;
    double max_step = 0.2;  // of the fan's shortest edge
};

struct InterfaceFitStats {
    std::size_t candidates = 0;  // vertices on one level and one interface
    std::size_t moved = 0;
    double seconds = 0;
};

// The field's value minus `level`'s at p, with its gradient and Hessian
// (xx, yy, zz, xy, xz, yz); NaN where unknown (then the vertex stays).
// Called concurrently: must be thread-safe.
using LevelResidual = std::function<double(int32_t level, const Vec3& p, Vec3& gradient, double hessian[6])>;

// level_of[v]: the level vertex v lies on, or -1 (on none, or on several).
// Needs the model's adjacency; leaves tets and materials as they are.
InterfaceFitStats fit_interface_vertices(TetModel& model, const std::vector<int32_t>& level_of,
                                         const LevelResidual& residual, const InterfaceFitOptions& options = {});

}  // namespace strata
