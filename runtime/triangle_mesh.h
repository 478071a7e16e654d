// An indexed triangle mesh (a soup is fine: nothing here assumes manifoldness)
// with optional per-vertex attributes, plus the defect analysis that decides
// how a mesh's inside is determined (pseudo-normals vs winding numbers).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "runtime/vec3.h"

namespace strata {

struct TriangleMesh {
    std::vector<Vec3> vertices;
    std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
    std::vector<Vec3> colors;                  // per vertex, rgb in [0,1]; empty if none
    std::vector<double> quality;               // per vertex (PLY quality/confidence); empty if none

    std::size_t num_vertices() const { return vertices.size(); }
    std::size_t num_triangles() const { return triangles.size(); }
    bool has_colors() const { return !colors.empty() && colors.size() == vertices.size(); }
    bool has_quality() const { return !quality.empty() && quality.size() == vertices.size(); }

    Box bounds() const;  // box of the vertices referenced by triangles (empty box if none)
    // Signed volume (divergence theorem); positive for a closed mesh oriented outward.
    double signed_volume() const;
    void flip_orientation();  // reverses every triangle
};

// Throws RuntimeError(BadInput) naming `name` if the mesh has no triangles,
// a non-finite coordinate (naming the vertex index) or an out-of-range index.
void validate_mesh(const TriangleMesh& mesh, const std::string& name);

// Edge-based topology: for each triangle corner e (edge v[e] -> v[(e+1)%3]),
// the triangle across it, or kBoundary / kNonManifold.
struct MeshTopology {
    static constexpr int kBoundary = -1;
    static constexpr int kNonManifold = -2;
    std::vector<std::array<int, 3>> neighbor;
};

struct MeshDefects {
    std::size_t boundary_edges = 0;       // edges with one incident triangle (holes)
    std::size_t nonmanifold_edges = 0;    // edges with more than two
    std::size_t nonmanifold_vertices = 0; // vertices whose triangles form more than one fan
    std::size_t inconsistent_edges = 0;   // two triangles traversing the edge the same way
    std::size_t degenerate_faces = 0;     // repeated index or (near) zero area
    std::size_t unused_vertices = 0;      // not referenced by any triangle (harmless)
    std::size_t self_intersecting_pairs = 0;  // filled in by callers that test for it
    std::size_t edges = 0;

    // No holes, no non-manifold edges or vertices, consistent orientation, no
    // degenerate faces, no self-intersections: pseudo-normal signs are valid.
    bool closed_manifold() const {
        return boundary_edges == 0 && nonmanifold_edges == 0 && nonmanifold_vertices == 0 &&
               inconsistent_edges == 0 && degenerate_faces == 0 && self_intersecting_pairs == 0;
    }
    // "12 boundary edges (holes) and 3 non-manifold edges"; empty if none.
    std::string describe() const;
};

MeshTopology build_topology(const TriangleMesh& mesh);
MeshDefects analyze_defects(const TriangleMesh& mesh, const MeshTopology& topology);
inline MeshDefects analyze_defects(const TriangleMesh& mesh) { return analyze_defects(mesh, build_topology(mesh)); }

}  // namespace strata
