#include "runtime/triangle_mesh.h"

#include <algorithm>
#include <numeric>
#include <sstream>

#include "runtime/errors.h"

namespace strata {

Box TriangleMesh::bounds() const {
    Box b;
    for (const auto& t : triangles)
        for (int v : t) b.extend(vertices[v]);
    return b;
}

double TriangleMesh::signed_volume() const {
    // Sum of signed tetrahedra (origin, a, b, c), taken relative to the box
    // centre so large coordinates do not cancel catastrophically.
    Vec3 c = bounds().center();
    double v6 = 0;
    for (const auto& t : triangles) {
        Vec3 a = vertices[t[0]] - c, b = vertices[t[1]] - c, d = vertices[t[2]] - c;
        v6 += dot(a, cross(b, d));
    }
    return v6 / 6.0;
}

void TriangleMesh::flip_orientation() {
    for (auto& t : triangles) std::swap(t[1], t[2]);
}

void validate_mesh(const TriangleMesh& mesh, const std::string& name) {
    if (mesh.triangles.empty())
        throw RuntimeError(ErrorKind::BadInput, name + ": the mesh has no triangles (empty mesh)");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        const Vec3& p = mesh.vertices[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            std::ostringstream s;
            s << name << ": vertex " << i << " has a non-finite coordinate (" << p.x << ", " << p.y << ", " << p.z
              << ")";
            throw RuntimeError(ErrorKind::BadInput, s.str());
        }
    }
    const long n = static_cast<long>(mesh.vertices.size());
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        for (int v : mesh.triangles[t])
            if (v < 0 || v >= n) {
                std::ostringstream s;
                s << name << ": triangle " << t << " refers to vertex " << v << " but the mesh has " << n
                  << " vertices";
                throw RuntimeError(ErrorKind::BadInput, s.str());
            }
}

namespace {

bool repeated_index(const std::array<int, 3>& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

struct HalfEdge {
    std::uint64_t key;  // (min vertex, max vertex)
    int tri;
    int corner;
    bool forward;  // v[corner] < v[corner+1]
    bool operator<(const HalfEdge& o) const {
        return key != o.key ? key < o.key : (tri != o.tri ? tri < o.tri : corner < o.corner);
    }
};

std::vector<HalfEdge> sorted_half_edges(const TriangleMesh& mesh) {
    std::vector<HalfEdge> he;
    he.reserve(mesh.triangles.size() * 3);
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
        const auto& tri = mesh.triangles[t];
        if (repeated_index(tri)) continue;
        for (int e = 0; e < 3; ++e) {
            auto a = static_cast<std::uint32_t>(tri[e]), b = static_cast<std::uint32_t>(tri[(e + 1) % 3]);
            std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
            he.push_back({key, t, e, a < b});
        }
    }
    std::sort(he.begin(), he.end());
    return he;
}

struct UnionFind {
    std::vector<int> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(int a, int b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

}  // namespace

MeshTopology build_topology(const TriangleMesh& mesh) {
    MeshTopology topo;
    topo.neighbor.assign(mesh.triangles.size(), {MeshTopology::kNonManifold, MeshTopology::kNonManifold,
                                                  MeshTopology::kNonManifold});
    auto he = sorted_half_edges(mesh);
    for (std::size_t i = 0; i < he.size();) {
        std::size_t j = i;
        while (j < he.size() && he[j].key == he[i].key) ++j;
        std::size_t count = j - i;
        if (count == 1) {
            topo.neighbor[he[i].tri][he[i].corner] = MeshTopology::kBoundary;
        } else if (count == 2) {
            topo.neighbor[he[i].tri][he[i].corner] = he[i + 1].tri;
            topo.neighbor[he[i + 1].tri][he[i + 1].corner] = he[i].tri;
        }  // else leave kNonManifold
        i = j;
    }
    return topo;
}

MeshDefects analyze_defects(const TriangleMesh& mesh, const MeshTopology& /*topology*/) {
    MeshDefects d;
    const Box box = mesh.bounds();
    const double diag = box.empty() ? 0.0 : length(box.size());
    const double area_eps = 1e-12 * diag * diag;
    for (const auto& t : mesh.triangles) {
        if (repeated_index(t)) {
            ++d.degenerate_faces;
            continue;
        }
        Vec3 n = cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]]);
        if (length(n) <= area_eps) ++d.degenerate_faces;
    }

    // Edges, grouped by their (unordered) end points.
    auto he = sorted_half_edges(mesh);
    const std::size_t ntri = mesh.triangles.size();
    UnionFind fans(ntri * 3);  // one element per triangle corner
    std::vector<char> on_nonmanifold_edge(mesh.vertices.size(), 0);
    auto corner_of = [&](int tri, int vertex) {
        const auto& t = mesh.triangles[tri];
        int c = t[0] == vertex ? 0 : (t[1] == vertex ? 1 : 2);
        return tri * 3 + c;
    };
    for (std::size_t i = 0; i < he.size();) {
        std::size_t j = i;
        while (j < he.size() && he[j].key == he[i].key) ++j;
        std::size_t count = j - i;
        ++d.edges;
        if (count == 1) {
            ++d.boundary_edges;
        } else if (count == 2) {
            if (he[i].forward == he[i + 1].forward) ++d.inconsistent_edges;
            int a = static_cast<int>(he[i].key >> 32), b = static_cast<int>(he[i].key & 0xffffffffu);
            fans.unite(corner_of(he[i].tri, a), corner_of(he[i + 1].tri, a));
            fans.unite(corner_of(he[i].tri, b), corner_of(he[i + 1].tri, b));
        } else {
            ++d.nonmanifold_edges;
            on_nonmanifold_edge[he[i].key >> 32] = 1;
            on_nonmanifold_edge[he[i].key & 0xffffffffu] = 1;
        }
        i = j;
    }

    // A vertex is manifold when its corners form one fan (joined across manifold edges).
    std::vector<std::pair<int, int>> vertex_fan;
    vertex_fan.reserve(ntri * 3);
    std::vector<char> used(mesh.vertices.size(), 0);
    for (std::size_t t = 0; t < ntri; ++t) {
        const auto& tri = mesh.triangles[t];
        for (int c = 0; c < 3; ++c) used[tri[c]] = 1;
        if (repeated_index(tri)) continue;
        for (int c = 0; c < 3; ++c) vertex_fan.push_back({tri[c], fans.find(static_cast<int>(t * 3 + c))});
    }
    std::sort(vertex_fan.begin(), vertex_fan.end());
    vertex_fan.erase(std::unique(vertex_fan.begin(), vertex_fan.end()), vertex_fan.end());
    for (std::size_t i = 0; i < vertex_fan.size();) {
        std::size_t j = i;
        while (j < vertex_fan.size() && vertex_fan[j].first == vertex_fan[i].first) ++j;
        // Vertices on non-manifold edges are already reported through the edge.
        if (j - i > 1 && !on_nonmanifold_edge[vertex_fan[i].first]) ++d.nonmanifold_vertices;
        i = j;
    }
    d.unused_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
    return d;
}

std::string MeshDefects::describe() const {
    std::vector<std::string> parts;
    auto add = [&](std::size_t n, const char* one, const char* many) {
        if (n) parts.push_back(std::to_string(n) + " " + (n == 1 ? one : many));
    };
    add(boundary_edges, "boundary edge (hole)", "boundary edges (holes)");
    add(nonmanifold_edges, "non-manifold edge", "non-manifold edges");
    add(nonmanifold_vertices, "non-manifold vertex", "non-manifold vertices");
    add(inconsistent_edges, "inconsistently oriented edge", "inconsistently oriented edges");
    add(degenerate_faces, "degenerate face", "degenerate faces");
    add(self_intersecting_pairs, "self-intersecting triangle pair", "self-intersecting triangle pairs");
    std::string s;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        if (i) s += (i + 1 == parts.size()) ? " and " : ", ";
        s += parts[i];
    }
    return s;
}

}  // namespace strata
