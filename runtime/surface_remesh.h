// Clean-up of a model's interface surfaces before TetGen meshes the volume
// they bound: the lattice mesher's surfaces have triangles with angles of a
// few degrees and edges far shorter than h (cuts passing near lattice
// vertices), and TetGen's tets next to a surface can only be as good as its
// triangles. Edge flips (max-min angle), short-edge collapses and tangential
// smoothing, each refused if a triangle normal turns too far or the surface
// leaves the original by more than tolerance * h. Edges where patches of
// different labels meet (or that are not shared by exactly two triangles)
// and their vertices are left alone, so junction curves stay exactly.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "runtime/vec3.h"

namespace strata {

// Triangles with a label each (e.g. the material pair of an interface);
// each label's triangles consistently oriented.
struct LabeledSurface {
    std::vector<Vec3> positions;
    std::vector<std::array<int32_t, 3>> triangles;
    std::vector<int64_t> labels;  // one per triangle
};

struct SurfaceRemeshOptions {
    double h = 1;                // length scale: edges shorter than collapse_below * h are collapsed
    double tolerance = 0.1;      // the surface stays within tolerance * h of the original
    double collapse_below = 0.5;
    double max_normal_change_deg = 25;
    int iterations = 4;
};

struct SurfaceRemeshStats {
    std::size_t flips = 0, collapses = 0, smooths = 0;
    double min_angle_before_deg = 0, min_angle_after_deg = 0;
};

// Edits `s` in place; unused vertices are dropped. Deterministic.
SurfaceRemeshStats remesh_surfaces(LabeledSurface& s, const SurfaceRemeshOptions& options);

// Smallest angle of a triangle, degrees.
double triangle_min_angle_deg(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace strata
