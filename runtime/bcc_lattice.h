// Body-centred cubic background lattice (internal to the lattice mesher;
// LatticeOptions::kind = Bcc). The tets of the BCC lattice, as used by
// isosurface stuffing (Labelle & Shewchuk, "Isosurface stuffing: fast
// tetrahedral meshes with good dihedral angles", SIGGRAPH 2007), are all
// congruent: dihedral angles 60 and 90 degrees, radius ratio 0.949, against
// the five-tet cube's mean of 0.786.
//
// The vertices are the lattice points plus one centre per kept cell. For
// every face shared by two kept cells there are four tets: the two centres
// and each edge of the face. A face of a kept cell whose neighbour is not
// kept (air, or beyond the lattice) is closed by a pyramid of the cell's
// centre over the face, split into two tets along the face's diagonal
// through its lowest corner. No other tet has that face, and the BCC tets of
// the adjacent faces share only its edges, so any diagonal conforms.
// Counting per cell, each of its six faces gives it two tets (half of the
// four of a shared face, or its two pyramid tets): 12 tets per kept cell.
#pragma once
#include <array>
#include <cstdint>
#include <memory_resource>
#include <vector>

#include "runtime/tet_cutting.h"

namespace strata::detail {

// BCC points in doubled lattice coordinates (lattice points even, cell
// centres odd), so orientations are exact integer determinants.
using BccPoint = std::array<int64_t, 3>;
// Six times the signed volume of tet (a, b, c, d) in doubled coordinates.
int64_t bcc_orient(const BccPoint& a, const BccPoint& b, const BccPoint& c, const BccPoint& d);

// Numbers the centres: centre[c] = first + (number of kept cells before c)
// for kept cells, -1 for the others. Cells are ordered i + cx (j + cy k)
// (cx = nx - 1, ...). Returns the number of kept cells.
int32_t number_bcc_centres(const std::vector<uint8_t>& kept, int32_t first, std::vector<int32_t>& centre);

// The tets of the kept cells (centre[c] >= 0) of an nx * ny * nz point
// lattice (point (i, j, k) has id i + nx (j + ny k)), all positively
// oriented. chunks[c] gets the tets of cell layer k = c / jblocks, rows
// j0 = (c % jblocks) * rows .. j0 + rows; tags are -1. Deterministic.
// The chunks' storage comes from `memory` (nullptr: the heap).
void bcc_lattice_tets(int nx, int ny, int nz, const std::vector<int32_t>& centre, int rows,
                      std::vector<TetChunk>& chunks, std::pmr::memory_resource* memory = nullptr);

}  // namespace strata::detail
