#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>

#include "runtime/errors.h"
#include "runtime/mesh_distance.h"

namespace strata {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using TriangleIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriangleIt>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 to_cgal(const Vec3& p) { return {p.x, p.y, p.z}; }

bool degenerate(const TriangleMesh& mesh, const std::array<int, 3>& t) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return true;
    Vec3 n = cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    return !(dot(n, n) > 0);
}

}  // namespace

struct MeshDistance::Impl {
    std::vector<Triangle> triangles;
    std::vector<int> index;  // tree triangle -> mesh triangle
    Tree tree;
};

MeshDistance::MeshDistance(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
        const auto& tri = mesh.triangles[t];
        if (degenerate(mesh, tri)) continue;
        impl_->triangles.emplace_back(to_cgal(mesh.vertices[tri[0]]), to_cgal(mesh.vertices[tri[1]]),
                                      to_cgal(mesh.vertices[tri[2]]));
        impl_->index.push_back(t);
    }
    if (impl_->triangles.empty())
        throw RuntimeError(ErrorKind::BadInput, "every triangle of the mesh is degenerate (zero area)");
    impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
    impl_->tree.build();
    impl_->tree.accelerate_distance_queries();
}

MeshDistance::~MeshDistance() = default;

MeshDistance::Closest MeshDistance::closest(const Vec3& p) const {
    const K::Point_3 q = to_cgal(p);
    auto [point, id] = impl_->tree.closest_point_and_primitive(q);
    Closest c;
    c.point = {point.x(), point.y(), point.z()};
    c.triangle = impl_->index[static_cast<std::size_t>(id - impl_->triangles.cbegin())];
    c.distance = std::sqrt(CGAL::squared_distance(q, point));
    return c;
}

std::size_t count_self_intersections(const TriangleMesh& mesh, std::vector<int>* triangles) {
    using EK = CGAL::Exact_predicates_inexact_constructions_kernel;
    using BoxT = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int, CGAL::Box_intersection_d::ID_EXPLICIT>;
    std::vector<EK::Triangle_3> tris(mesh.triangles.size());
    std::vector<BoxT> boxes;
    boxes.reserve(mesh.triangles.size());
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
        const auto& tri = mesh.triangles[t];
        if (degenerate(mesh, tri)) continue;
        auto P = [&](int v) { return EK::Point_3(mesh.vertices[v].x, mesh.vertices[v].y, mesh.vertices[v].z); };
        tris[t] = EK::Triangle_3(P(tri[0]), P(tri[1]), P(tri[2]));
        boxes.emplace_back(tris[t].bbox(), t);
    }
    std::vector<std::pair<int, int>> pairs;
    auto callback = [&](const BoxT& a, const BoxT& b) {
        int s = a.info(), t = b.info();
        const auto &ts = mesh.triangles[s], &tt = mesh.triangles[t];
        for (int u : ts)
            for (int v : tt)
                if (u == v) return;  // neighbours touch by construction
        if (CGAL::do_intersect(tris[s], tris[t])) pairs.push_back({std::min(s, t), std::max(s, t)});
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), callback);
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    if (triangles) {
        triangles->clear();
        for (auto [s, t] : pairs) {
            triangles->push_back(s);
            triangles->push_back(t);
        }
        std::sort(triangles->begin(), triangles->end());
        triangles->erase(std::unique(triangles->begin(), triangles->end()), triangles->end());
    }
    return pairs.size();
}

}  // namespace strata
