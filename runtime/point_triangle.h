// Closest point on a triangle, with the feature (face, edge, vertex) it lies
// on: the feature picks the pseudo-normal for the sign (Baerentzen & Aanaes
// 2005). Voronoi-region walk after Ericson, "Real-Time Collision Detection" §5.1.5.
#pragma once
#include "runtime/vec3.h"

namespace strata {

enum class TriangleFeature : unsigned char { Face, Vertex0, Vertex1, Vertex2, Edge01, Edge12, Edge20 };

struct ClosestOnTriangle {
    Vec3 point;
    TriangleFeature feature;
};

inline ClosestOnTriangle closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return {a, TriangleFeature::Vertex0};
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return {b, TriangleFeature::Vertex1};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double v = d1 / (d1 - d3);
        return {a + ab * v, TriangleFeature::Edge01};
    }
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return {c, TriangleFeature::Vertex2};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double w = d2 / (d2 - d6);
        return {a + ac * w, TriangleFeature::Edge20};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return {b + (c - b) * w, TriangleFeature::Edge12};
    }
    const double denom = va + vb + vc;
    if (!(denom > 0)) {
        // Degenerate (zero-area) triangle that slipped through: nearest vertex.
        double da = dot(ap, ap), db = dot(bp, bp), dc = dot(cp, cp);
        if (da <= db && da <= dc) return {a, TriangleFeature::Vertex0};
        return db <= dc ? ClosestOnTriangle{b, TriangleFeature::Vertex1} : ClosestOnTriangle{c, TriangleFeature::Vertex2};
    }
    const double v = vb / denom, w = vc / denom;
    return {a + ab * v + ac * w, TriangleFeature::Face};
}

}  // namespace strata
