#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "runtime/convex_hull.h"
#include "runtime/errors.h"

namespace strata {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;

// True if the points span 3D (exact predicates), so the hull has volume.
bool spans_volume(const std::vector<Point>& p) {
    if (p.size() < 4) return false;
    std::size_t b = 1;
    while (b < p.size() && p[b] == p[0]) ++b;
    if (b == p.size()) return false;
    std::size_t c = b + 1;
    while (c < p.size() && CGAL::collinear(p[0], p[b], p[c])) ++c;
    if (c >= p.size()) return false;
    for (std::size_t d = c + 1; d < p.size(); ++d)
        if (CGAL::orientation(p[0], p[b], p[c], p[d]) != CGAL::COPLANAR) return true;
    return false;
}

}  // namespace

TriangleMesh convex_hull(const std::vector<Vec3>& points, const std::string& name) {
    std::vector<Point> pts;
    pts.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec3& v = points[i];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            throw RuntimeError(ErrorKind::BadInput, name + ": point " + std::to_string(i) + " is not finite");
        pts.emplace_back(v.x, v.y, v.z);
    }
    if (!spans_volume(pts))
        throw RuntimeError(ErrorKind::BadInput, name + ": the points are " +
                                                    (pts.size() < 4 ? std::string("fewer than four")
                                                                    : std::string("coplanar or collinear")) +
                                                    "; their convex hull has no volume");
    CGAL::Surface_mesh<Point> hull;
    CGAL::convex_hull_3(pts.begin(), pts.end(), hull);
    // convex_hull_3 orders its vertices and faces by a random sequence
    // (CGAL's default random, shared with every other CGAL call in the
    // process), so the same points gave hulls in different orders from run
    // to run, and the models built on them differed. Canonical order:
    // vertices sorted by coordinates, each triangle started at its smallest
    // vertex (orientation kept), triangles sorted.
    std::vector<typename CGAL::Surface_mesh<Point>::Vertex_index> verts(hull.vertices().begin(), hull.vertices().end());
    std::sort(verts.begin(), verts.end(), [&](auto a, auto b) {
        const Point &p = hull.point(a), &q = hull.point(b);
        return std::make_tuple(p.x(), p.y(), p.z()) < std::make_tuple(q.x(), q.y(), q.z());
    });
    TriangleMesh out;
    std::vector<int> index(hull.number_of_vertices() + hull.number_of_removed_vertices(), -1);
    for (auto v : verts) {
        index[v.idx()] = static_cast<int>(out.vertices.size());
        const Point& p = hull.point(v);
        out.vertices.push_back({p.x(), p.y(), p.z()});
    }
    for (auto f : hull.faces()) {
        std::vector<int> poly;
        for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) poly.push_back(index[v.idx()]);
        std::rotate(poly.begin(), std::min_element(poly.begin(), poly.end()), poly.end());
        for (std::size_t k = 1; k + 1 < poly.size(); ++k) out.triangles.push_back({poly[0], poly[k], poly[k + 1]});
    }
    for (auto& t : out.triangles) std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    std::sort(out.triangles.begin(), out.triangles.end());
    // convex_hull_3 orients faces outward; keep that invariant explicit.
    if (out.signed_volume() < 0) out.flip_orientation();
    return out;
}

TriangleMesh convex_hull(const TriangleMesh& mesh, const std::string& name) {
    std::vector<char> used(mesh.vertices.size(), 0);
    for (const auto& t : mesh.triangles)
        for (int v : t)
            if (v >= 0 && v < static_cast<int>(used.size())) used[v] = 1;
    std::vector<Vec3> pts;
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
        if (used[i]) pts.push_back(mesh.vertices[i]);
    return convex_hull(pts, name);
}

}  // namespace strata
