// The volumetric model (paper §4.1): tetrahedra with four vertices, four face
// neighbours and one material each; faces on the visible boundary (tet vs
// nothing) carry a boundary triangle with render data. The model owns a copy
// of the material table so it is self-describing.
//
// Invariants (checked by model_check.h):
//  - every tet is positively oriented: det(v1-v0, v2-v0, v3-v0) > 0;
//  - face f of a tet is the one opposite vertex f, its outward-ordered
//    vertices are kTetFaces[f];
//  - neighbors[t][f] is the tet sharing face f, or kNoNeighbor;
//  - `boundary` holds one triangle per face with kNoNeighbor, in (tet, face)
//    order, outward oriented.
// The arrays are public so operators can edit in place; after changing
// `tets` directly call rebuild_adjacency(). The editing methods below keep
// everything consistent themselves.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "runtime/material.h"
#include "runtime/vec3.h"

namespace strata {

using Tet = std::array<int32_t, 4>;
using Color3 = std::array<float, 3>;
constexpr int32_t kNoNeighbor = -1;

// Face f is opposite vertex f; listed counter-clockwise seen from outside.
inline constexpr int kTetFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
// The six edges as local vertex pairs (the cutter's edge codes follow this order).
inline constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
// kEdgeOf[a][b]: the edge between local vertices a and b (-1 on the diagonal).
inline constexpr int kEdgeOf[4][4] = {{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5}, {2, 4, 5, -1}};

// Per-tet material parameters, present only once an operator varies them
// inside a material (paper: "sub-tetrahedron material variations").
struct TetParams {
    float density = 0, youngs_modulus = 0, poisson_ratio = 0, toughness = 0;
};

// A face of the visible boundary with its render data.
struct BoundaryTriangle {
    int32_t tet = -1;
    int32_t face = -1;                 // local face of `tet`
    std::array<int32_t, 3> v{};        // outward-oriented model vertices
    std::array<std::array<float, 3>, 3> normal{};  // per-corner shading normals
    std::array<std::array<float, 2>, 3> uv{};      // per-corner texture coordinates (box projection)
};

// An indexed triangle mesh extracted from a model (boundary or interface).
struct SurfaceMesh {
    std::vector<Vec3> positions;
    std::vector<Color3> colors;
    std::vector<std::array<int32_t, 3>> triangles;
    double area() const;
};

// The faces between two materials a < b (b == kNoMaterial: between a and air,
// i.e. a's part of the visible boundary), oriented from a towards b.
struct InterfaceSurface {
    MaterialId a = kNoMaterial, b = kNoMaterial;
    SurfaceMesh mesh;
};

class TetModel {
public:
    std::vector<Vec3> positions;
    std::vector<Color3> colors;                  // one per vertex
    std::vector<Tet> tets;
    std::vector<std::array<int32_t, 4>> neighbors;  // one per tet
    std::vector<MaterialId> tet_material;        // one per tet
    std::vector<TetParams> tet_params;           // empty, or one per tet
    std::vector<BoundaryTriangle> boundary;
    MaterialTable materials;
    // The spacing h of the lattice the model was meshed on (tolerances of
    // improvement, repair and TetGen are in h); 0 if unknown (read from a
    // file, built by hand): then it is estimated (lattice_spacing_estimate).
    double lattice_spacing = 0;

    TetModel() = default;
    TetModel(const TetModel& o);
    TetModel& operator=(const TetModel& o);
    TetModel(TetModel&&) noexcept = default;
    TetModel& operator=(TetModel&&) noexcept = default;

    int32_t num_tets() const { return static_cast<int32_t>(tets.size()); }
    int32_t num_vertices() const { return static_cast<int32_t>(positions.size()); }
    double tet_volume(int32_t t) const;
    Vec3 tet_centroid(int32_t t) const;
    Box bounds() const;

    // --- derived data -----------------------------------------------------
    // Recomputes neighbours (faces matched through a vertex-to-tet index) and
    // the boundary triangles with their render data. Parallel, deterministic.
    // render_data false leaves the triangles' normals and uvs unset, for a
    // caller that moves boundary vertices next and then calls
    // update_render_data() itself (the lattice mesher, which fits them).
    void rebuild_adjacency(bool render_data = true);
    // Recomputes `boundary` from `neighbors` (faces with kNoNeighbor).
    void rebuild_boundary(bool render_data = true);
    // Shading normals (angle weighted, split at creases over 60 degrees) and
    // box-projected uvs of the boundary triangles.
    void update_render_data();
    // Vertex colour = mean colour of the materials of the incident tets.
    void set_default_colors();
    // Fills tet_params from the materials if empty.
    void ensure_tet_params();

    // --- surfaces ---------------------------------------------------------
    // The watertight visible boundary (faces tet vs nothing), vertex colours.
    SurfaceMesh boundary_surface() const;
    // Every material interface (pairs a < b), plus every material's part of the
    // visible boundary (b == kNoMaterial); sorted by (a, b), b = none last.
    std::vector<InterfaceSurface> interface_surfaces() const;
    // The closed boundary of the region of material m (outward), coloured with m.
    SurfaceMesh material_boundary(MaterialId m) const;

    // --- editing (each keeps neighbours and boundary consistent) ----------
    // Removes the listed tets; faces they shared become boundary; vertices no
    // longer used are dropped (indices compacted, order kept).
    void remove_tets(const std::vector<int32_t>& ids);
    // Fracture: the listed faces (tet, local face) stop being shared; vertices
    // are duplicated where the tets around them fall apart into separate fans.
    // Returns the number of vertices added.
    int32_t separate_along_faces(const std::vector<std::pair<int32_t, int>>& faces);
    // Moves a vertex. Returns false (and still moves it) if an incident tet
    // became non-positive, so FEM callers can back off.
    bool move_vertex(int32_t v, const Vec3& p);
    // tet parameters <- (1-w) * tet parameters + w * material's.
    void blend_tet_params(int32_t t, const Material& m, double w);
    // vertex colour <- (1-w) * colour + w * c.
    void blend_vertex_color(int32_t v, const Vec3& c, double w);
    // Conforming cut of every tet crossing `level` of a per-vertex scalar
    // (linear along edges, values within eps of the level count as on it):
    // after this no tet has vertices on both sides. New vertices are
    // appended (values extended, colours interpolated); children inherit the
    // parent's material and parameters. Returns the parent of every tet.
    // Adjacency is rebuilt. Used by CSG: cut, then remove the inside.
    std::vector<int32_t> cut_at_level(std::vector<double>& vertex_values, double level, double eps = 0);

    // --- spatial queries (a uniform grid index, built on first use) -----
    std::vector<int32_t> tets_in_sphere(const Vec3& c, double r) const;      // centroid inside
    std::vector<int32_t> vertices_in_sphere(const Vec3& c, double r) const;  // sorted ids
    int32_t locate(const Vec3& p) const;  // a tet containing p, or -1
    // Outward normal of the visible boundary nearest to p (interpolated
    // shading normal of the closest boundary triangle); {0,0,0} if none.
    Vec3 normal_at(const Vec3& p) const;
    // Tets incident to vertex v, sorted (from the index; valid until the next edit).
    std::vector<int32_t> tets_of_vertex(int32_t v) const;
    // Drops the cached indices (call after editing the arrays by hand; the
    // editing methods do it themselves). invalidate_geometry() keeps the
    // vertex-to-tet index, for callers that only moved vertices.
    void invalidate_index() const;
    void invalidate_geometry() const;

    struct Topology;  // vertex -> tets (tet_index.h)
    struct Geometry;  // uniform grids over tets, vertices, boundary triangles
    const Topology& topology() const;
    const Geometry& geometry() const;

private:
    mutable std::shared_ptr<const Topology> topo_;
    mutable std::shared_ptr<const Geometry> geo_;
    mutable std::shared_ptr<std::mutex> cache_mutex_ = std::make_shared<std::mutex>();
};

// Signed volume of the tet (a, b, c, d): det(b-a, c-a, d-a) / 6.
inline double signed_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    return dot(cross(b - a, c - a), d - a) / 6.0;
}

}  // namespace strata
