// BCC cells in the fine band of the adaptive lattice (internal to the
// lattice mesher). The graded lattice (runtime/graded_lattice.h) meshes the
// band around interfaces with Kuhn tets of one cell, whose long diagonals
// (sqrt 3 h) put the interface several times farther from the level set
// than the body-centred cubic lattice of the uniform path (12 tets a cell,
// edges <= h, cell centres with tricubic values; Labelle & Shewchuk,
// "Isosurface stuffing", SIGGRAPH 2007). So where a cell and its face
// neighbours are all at the finest level, its six Kuhn tets are replaced by
// BCC tets: with a neighbour that is a BCC cell too, the four tets of the
// two centres and each edge of the shared face; else the cell's centre over
// the two triangles in which its own Kuhn tets (hence, the mesh being
// conforming, the neighbour's tets) split that face. The result is
// conforming: faces between BCC cells are the BCC lattice's, every other
// face of a BCC cell is triangulated as before. The mesher asks for the
// cells a level crosses and their face neighbours (a level between two
// centres crosses their edge), so near the interfaces the tets, hence the
// interfaces, are exactly the uniform BCC lattice's.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/tet_model.h"

namespace strata::detail {

// tets: a conforming graded lattice of an nx * ny * nz point lattice (ids
// i + nx (j + ny k)), positively oriented. Every cell wants(i, j, k) whose
// six Kuhn tets are in `tets` and whose face neighbours hold no coarser tet
// becomes a BCC cell: its Kuhn tets are removed and the BCC tets appended,
// positively oriented, the centre of returned cell r having id first + r.
// Returns the BCC cells in increasing order of i + (nx-1) (j + (ny-1) k).
// Deterministic (serial).
std::vector<std::array<int, 3>> make_bcc_band(int nx, int ny, int nz, std::vector<Tet>& tets,
                                              const std::function<bool(int, int, int)>& wants, int32_t first);

}  // namespace strata::detail
