// Triangle mesh files. Reading goes through OpenMesh's readers (OBJ, OFF,
// PLY ascii/binary, STL ascii/binary) into a plain indexed soup, so
// non-manifold input survives unchanged; polygons are fan-triangulated.
// Writing is our own plain OBJ/PLY writer, atomic (temp file + rename).
#pragma once
#include <string>

#include "runtime/triangle_mesh.h"

namespace strata {

// Throws RuntimeError: MissingInput if the file is absent or unreadable,
// BadInput if the format is unsupported or the data is bad (no triangles,
// non-finite coordinates, bad indices), naming the file.
// Vertex colours (OBJ/OFF/PLY where present) and PLY vertex `quality`
// (or `confidence`) are kept.
TriangleMesh read_mesh(const std::string& path);

// Plain ASCII OBJ (vertex colours as the common "v x y z r g b" extension).
void write_obj(const std::string& path, const TriangleMesh& mesh);
// PLY with per-vertex colour (uchar rgb) and quality when the mesh has them;
// binary little-endian unless ascii is set.
void write_ply(const std::string& path, const TriangleMesh& mesh, bool ascii = false);

}  // namespace strata
