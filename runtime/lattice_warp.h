// Warping lattice vertices onto a level before it is cut (internal to the
// lattice mesher). A cut that passes close to a lattice vertex leaves a
// sliver next to it; isosurface stuffing (Labelle & Shewchuk, "Isosurface
// stuffing: fast tetrahedral meshes with good dihedral angles", SIGGRAPH
// 2007) and lattice cleaving (Bronson, Levine & Whitaker, "Lattice
// cleaving: conforming tetrahedral meshes of multimaterial domains with
// bounded quality", IMR 2012) instead move ("warp") such a vertex onto the
// nearest crossing of its edges, so the interface passes through it and the
// remaining crossings all lie at least `alpha` of an edge from the lattice
// vertices. The interface still interpolates points of the (piecewise
// linear) level set, so it stays O(h^2) accurate.
//
// A warp is refused where it would
//  * pinch the level set: after the warp the vertex is on the level, and the
//    interface near it is the cone over the level curves of its link; it is
//    a disk only if the link's vertices below and above the level each form
//    one connected set. Neighbours already on the level (warped earlier) are
//    tested both ways (counted below, then above), which also rules out an
//    edge of the level set around which the sides alternate. Warped
//    neighbours are re-tested with the new vertex on the level;
//  * leave a tet with all four vertices on the level (it would belong to
//    neither side);
//  * carry the vertex across another level (keeps_other_levels);
//  * invert a tet of the vertex's star (the star after earlier cuts need not
//    be convex);
//  * touch an incomplete star (lattice boundary, dropped air cells), whose
//    link is not a sphere.
// Lattice vertices are warped, and vertices of earlier cuts only by sliding
// within their interfaces (WarpAccess::slidable); each at most once. Candidates are taken in the
// order of their distance to the level (fraction of the edge, then id), so
// the result does not depend on the thread count.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/tet_cutting.h"
#include "runtime/vec3.h"

namespace strata::detail {

struct WarpAccess {
    int32_t warpable_below = 0;                        // ids below this are lattice vertices
    std::function<Vec3(int32_t)> position;             // any vertex
    // Where the cut crosses edge (a, b) whose ends are on opposite sides:
    // the fraction of the way from a to b (0..1).
    std::function<double(int32_t a, int32_t b)> crossing;
    // Appends the vertex at position(v) + t (position(u) - position(v)),
    // on the cut (for a level: values interpolated along the edge, the
    // level's volume exactly at the level); returns its id.
    std::function<int32_t(int32_t v, int32_t u, double t)> add_vertex;
    // False if moving v to that point would take it across another level
    // (of any volume): that would change the topology of the other level
    // set (a thin layer's vertex jumping over its other boundary).
    std::function<bool(int32_t v, int32_t u, double t)> keeps_other_levels;
    // Vertices of earlier cuts (ids >= warpable_below) for which this is
    // true may warp too, but only along an edge that keeps_other_levels
    // accepts: one lying in every interface the vertex is on, so the vertex
    // slides within them. A cut that crosses an earlier interface close to
    // one of its vertices (a stripe boundary across a layer, two levels
    // meeting at a junction) then moves that vertex onto the junction
    // instead of leaving a needle beside it. Null: none.
    std::function<bool(int32_t v)> slidable;
    // For a slide of v towards u: does edge (v, u) lie in every interface v
    // is on? Both ends on a level set do not make the edge part of it (the
    // level set may only touch it: then sliding would carry v off the
    // surface, into one side). `others` holds the other two vertices of each
    // tet around the edge; true if, for every bound v is on, some of those
    // tets lie below it and some above. Required with slidable.
    std::function<bool(int32_t v, int32_t u, const std::vector<std::array<int32_t, 2>>& others)> edge_in_interfaces;
    // The tets the cut assigns (a procedural layer's; for a level of a
    // lower-priority volume, those no higher volume claims). The pinch tests
    // look at the star's tets in it only: a vertex on the region's boundary
    // has a disk of them, and the vertices beyond, which the cut does not
    // classify (class 0), would otherwise count as lying on the cut and
    // refuse every slide and warp there. Null: every tet.
    std::function<bool(const TetChunk& chunk, std::size_t index)> in_region;
};

struct WarpStats {
    std::size_t candidates = 0, warped = 0;
    std::size_t refused_pinch = 0, refused_inversion = 0, refused_incomplete = 0, refused_other_level = 0;
};

// Warps vertices whose nearest crossing of the cut lies within `alpha` of
// an edge (0 < alpha < 0.5); the tets of a warped vertex's star are
// rewritten to the new vertex, whose class becomes 0 (cls grows with the
// new vertices).
// The same works for any cut given by vertex classes and edge crossings
// (the procedural material boundaries).
WarpStats warp_to_cut(std::vector<TetChunk>& chunks, std::vector<int8_t>& cls, double alpha, const WarpAccess& access);

}  // namespace strata::detail
