// Exact closest-point queries against a triangle soup (CGAL AABB tree), and
// the self-intersection test that decides whether pseudo-normal signs can
// be trusted. The CGAL types stay in mesh_distance_cgal.cpp.
#pragma once
#include <cstddef>
#include <memory>
#include <vector>

#include "runtime/triangle_mesh.h"

namespace strata {

class MeshDistance {
public:
    // Degenerate triangles (repeated index, zero area) are left out of the tree.
    // Throws RuntimeError(BadInput) if no triangle is left.
    explicit MeshDistance(const TriangleMesh& mesh);
    ~MeshDistance();
    MeshDistance(const MeshDistance&) = delete;
    MeshDistance& operator=(const MeshDistance&) = delete;

    struct Closest {
        Vec3 point;
        int triangle = -1;  // index into mesh.triangles
        double distance = 0;
    };
    // Thread-safe (the tree is built in the constructor).
    Closest closest(const Vec3& p) const;
    double distance(const Vec3& p) const { return closest(p).distance; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Pairs of triangles that share no vertex and intersect (exact predicates).
// If `triangles` is given it receives the sorted indices of the triangles involved.
std::size_t count_self_intersections(const TriangleMesh& mesh, std::vector<int>* triangles = nullptr);

}  // namespace strata
