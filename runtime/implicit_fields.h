// Implicit primitives as signed distance fields (negative inside). All are
// exact Euclidean distances except the superellipsoid (see below). Each
// factory validates its parameters and throws RuntimeError(BadInput) with the
// offending value. bounds() is the tight box of the inside.
#pragma once
#include "runtime/field.h"

namespace strata {

FieldPtr make_sphere(Vec3 center, double radius);
// Axis-aligned box; `size` is the full edge lengths.
FieldPtr make_box(Vec3 center, Vec3 size);
// Capped cylinder: `center` is the middle of the axis, `height` its full length.
FieldPtr make_cylinder(Vec3 center, Vec3 axis, double radius, double height);
FieldPtr make_torus(Vec3 center, Vec3 axis, double major_radius, double minor_radius);
// Half-space: negative on the side opposite `normal`; infinite bounds.
FieldPtr make_plane(Vec3 point, Vec3 normal);
// Segment a-b swept by a sphere of `radius`.
FieldPtr make_capsule(Vec3 a, Vec3 b, double radius);
// |x/rx|^ex + |y/ry|^ey + |z/rz|^ez = 1. Not a true distance: the value is
// the inside-outside function g turned into a length, (g^(1/e) - 1) scaled
// by the distance along the ray from the centre (see implicit_fields.cpp);
// exact for a sphere, |grad| ~ 1 near the surface for moderate shapes.
FieldPtr make_superellipsoid(Vec3 center, Vec3 radii, Vec3 exponents);

}  // namespace strata
