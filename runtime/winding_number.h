// Generalized winding number (Jacobson, Kavan & Sorkine-Hornung 2013):
// w(q) = sum of signed solid angles of the triangles / 4 pi; ~1 inside and
// ~0 outside a closed outward mesh, degrading gracefully across holes,
// non-manifold edges and self-intersections.
// Accelerated with a bounding volume hierarchy whose far-away nodes are
// replaced by their dipole (first-order) term, as in Barill et al.,
// "Fast Winding Numbers for Soups and Clouds" (2018); near nodes and leaves
// are summed exactly (Van Oosterom & Strackee solid angle).
#pragma once
#include <array>
#include <vector>

#include "runtime/triangle_mesh.h"

namespace strata {

class WindingNumber {
public:
    // beta: a node is "far" from q when |q - centre| > beta * radius.
    explicit WindingNumber(const TriangleMesh& mesh, double beta = 2.0);
    // Thread-safe; deterministic (fixed traversal order).
    double operator()(const Vec3& q) const;
    // The O(n) exact sum (reference for tests).
    double exact(const Vec3& q) const;

private:
    struct Node {
        Vec3 center;       // area-weighted centroid
        Vec3 area_normal;  // sum of area * unit normal
        double radius = 0; // from center to farthest corner of the node's box
        int first = 0, count = 0;  // leaf: triangles order_[first, first+count)
        int left = -1, right = -1;
    };
    int build(int first, int count, std::vector<Vec3>& centroids);
    std::vector<std::array<Vec3, 3>> tris_;
    std::vector<int> order_;
    std::vector<Node> nodes_;
    double beta_;
};

// Signed solid angle of triangle (a, b, c) seen from q, in steradians;
// positive when q sees the triangle's back (q is inside an outward mesh).
double solid_angle(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace strata
