// Writing and reading TetModels in the formats simulation users load.
//
// write_model dispatches on the extension:
//   .vtu   VTK XML UnstructuredGrid (tetra cells, raw appended binary):
//          CellData `material` (Int32, indexes FieldData `material_names`),
//          FieldData with every material parameter, PointData `color`;
//   .msh   Gmsh 4.1 ASCII, one named physical volume per material;
//   .mesh  Medit, reference = material index + 1;
//   .node  TetGen .node + .ele beside it (region attribute = material + 1);
//          `.ele` names the same pair;
//   .obj / .ply   the visible boundary with vertex colours.
// Every file is written atomically (a temporary `path.tmp-XXXXXX` in the
// same folder, fsync, rename), so a failed run leaves no partial file.
// Errors: RuntimeError CannotCreate / Io naming the path; BadInput for an
// unknown extension.
#pragma once
#include <string>

#include "runtime/tet_model.h"

namespace strata {

void write_model(const TetModel& model, const std::string& path);

// Reads a .vtu (as written by write_model, or any VTK XML unstructured grid of
// tetrahedra with raw appended or inline ascii data). Materials come from
// FieldData `material_names` and the parameter arrays when present.
// Throws RuntimeError MissingInput / BadInput naming the path.
TetModel read_model(const std::string& path);

// One PLY per material interface `<a>__<b>.ply` (faces from a towards b) and
// per material boundary `<m>.ply`, each coloured with its material(s), into
// `dir` (created if missing). Returns the paths written.
std::vector<std::string> write_surfaces(const TetModel& model, const std::string& dir);

// The individual writers (used by write_model; exposed for tests and tools).
void write_vtu(const TetModel& model, const std::string& path);
void write_gmsh(const TetModel& model, const std::string& path);
void write_medit(const TetModel& model, const std::string& path);
void write_tetgen(const TetModel& model, const std::string& node_path);  // also writes the .ele
void write_surface_obj(const SurfaceMesh& mesh, const std::string& path);
void write_surface_ply(const SurfaceMesh& mesh, const std::string& path);

}  // namespace strata
