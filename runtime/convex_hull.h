// Convex hull of a point set or of a mesh's vertices (CGAL convex_hull_3),
// as a closed, outward-oriented triangle mesh: `convex_hull { file }` (paper
// §5.1 uses it for the outer clay layer of the lost-wax cat).
#pragma once
#include <string>
#include <vector>

#include "runtime/triangle_mesh.h"

namespace strata {

// Throws RuntimeError(BadInput), prefixed by `name`, if the points span no
// volume (fewer than four points, all collinear or coplanar) or are not finite.
TriangleMesh convex_hull(const std::vector<Vec3>& points, const std::string& name = "convex hull");
// The hull of the vertices that the mesh's triangles use.
TriangleMesh convex_hull(const TriangleMesh& mesh, const std::string& name = "convex hull");

}  // namespace strata
