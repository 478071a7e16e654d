// Distance field composition (paper §2.4, after Ricci 1973 and Frisken et
// al. 2000): union = min, intersection = max, difference = max(f1, -f2).
// The results are not re-distanced (exact outside a union, a bound inside),
// exactly as the paper defines them. Transforms keep distances: scale
// s f(p / s), translate, rotate; offset subtracts a distance.
#pragma once
#include <vector>

#include "runtime/field.h"

namespace strata {

// N >= 1 fields (one field is returned as is).
FieldPtr make_union(std::vector<FieldPtr> fields);
FieldPtr make_intersection(std::vector<FieldPtr> fields);
// Inside f1 and outside f2.
FieldPtr make_difference(FieldPtr f1, FieldPtr f2);
// Uniform scale about the origin: s * f(p / s), factor > 0.
FieldPtr make_scale(FieldPtr f, double factor);
FieldPtr make_translate(FieldPtr f, Vec3 offset);
// Rotation about an axis through the origin, counter-clockwise by
// `angle_degrees` looking down the axis (right-hand rule).
FieldPtr make_rotate(FieldPtr f, Vec3 axis, double angle_degrees);
// f - distance: the surface moves outward by `distance` (inward if negative).
FieldPtr make_offset(FieldPtr f, double distance);

// Rodrigues' rotation of v about the unit vector `axis` by `radians`.
Vec3 rotate_vector(const Vec3& v, const Vec3& axis, double radians);

}  // namespace strata
