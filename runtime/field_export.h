// A sampled field written as an OpenVDB level set (.vdb): a FloatGrid of
// class GRID_LEVEL_SET whose voxel (i, j, k) is grid vertex (i, j, k)
// (transform: scale h, then translate by grid.origin). Vertices with
// |value| < half_width_voxels * h are active; the rest are inactive, with
// the background +-half_width_voxels * h (signed flood fill), as OpenVDB
// level sets expect. Written atomically.
#pragma once
#include <string>
#include <vector>

#include "runtime/grid.h"

namespace strata {

// half_width_voxels in voxels, as OpenVDB counts it (3 is its default).
// Throws RuntimeError: BadInput (size mismatch, non-positive width),
// CannotCreate / Io (output).
void write_field_vdb(const std::string& path, const Grid& grid, const std::vector<float>& values,
                     double half_width_voxels = 3.0, const std::string& name = "distance");

// The float grid `name` (or the first float grid if empty) of a .vdb file,
// sampled at the vertices of `grid` (inactive voxels give their stored
// background-signed value). Throws RuntimeError (MissingInput / BadInput).
std::vector<float> read_field_vdb(const std::string& path, const Grid& grid, const std::string& name = "");

}  // namespace strata
