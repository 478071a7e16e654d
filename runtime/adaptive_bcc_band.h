// BCC cells in the fine band of the adaptive lattice (internal to the
// lattice mesher). The graded lattice (runtime/graded_lattice.h) meshes the
// band around interfaces with Kuhn tets of one cell, whose long diagonals
// (sqrt 3 h) put the interface several times farther from the level set
// than the body-centred cubic lattice of the uniform path (12 tets a cell,
// edges <= h, cell centres with tricubic values; Labelle & Shewchuk,
// "Isosurface stuffing", SIGGRAPH 2007). So a cell whose six Kuhn tets are
// all there becomes a BCC cell: towards a neighbour that is a BCC cell too,
// the four tets of the two centres and each edge of the shared face; towards
// any other (a Kuhn cell, a coarser tet, the lattice's edge), the cell's
// centre over the two triangles in which its own Kuhn tets split that face,
// which are the neighbour's faces there too, the graded lattice being
// conforming. The result is conforming: faces between BCC cells are the BCC
// lattice's, every other face of a BCC cell is triangulated as before. The
// mesher asks for every such cell, and keeps the lattice fine one cell
// around the cells a level crosses, so there the tets, hence the
// interfaces, are exactly the uniform BCC lattice's (a level between two
// centres crosses their edge).
//
// Until session 9 a cell next to a coarser tet stayed Kuhn, and the lattice
// was fine two cells around the crossed cells so that those and their
// neighbours could all be BCC cells: on the nested spheres at 96 cells,
// 3.27 M tets with mean radius ratio 0.772 against 3.15 M and 0.835 now,
// with the same interfaces (bench/bench_adaptive.cpp).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/tet_model.h"

namespace strata::detail {

// tets: a conforming graded lattice of an nx * ny * nz point lattice (ids
// i + nx (j + ny k)), positively oriented. Every cell wants(i, j, k) whose
// six Kuhn tets are in `tets` becomes a BCC cell: its Kuhn tets are removed
// and the BCC tets appended, positively oriented, the centre of returned
// cell r having id first + r.
// Returns the BCC cells in increasing order of i + (nx-1) (j + (ny-1) k).
// Deterministic (serial).
std::vector<std::array<int, 3>> make_bcc_band(int nx, int ny, int nz, std::vector<Tet>& tets,
                                              const std::function<bool(int, int, int)>& wants, int32_t first);

}  // namespace strata::detail
