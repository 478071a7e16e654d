// A velocity painted on a surface mesh (paper §2.4, Figure 3a): the speed at
// a point is the mesh's per-vertex attribute at the closest surface point
// (barycentric interpolation), mapped linearly from [0, 1] to [min, max].
// Off the surface the value is extended from the closest point, so the
// fast-marching front carries the painted pattern outward and inward.
#pragma once
#include <memory>
#include <string>

#include "runtime/field.h"
#include "runtime/triangle_mesh.h"

namespace strata {

enum class PaintedAttribute { Quality, Red, Green, Blue, Gray };

// Throws RuntimeError(BadInput) naming `name` when the mesh does not carry
// the attribute (no vertex colours, no PLY quality).
FieldPtr make_painted_speed(const TriangleMesh& mesh, const std::string& name, PaintedAttribute attribute,
                            double min_speed, double max_speed);

}  // namespace strata
