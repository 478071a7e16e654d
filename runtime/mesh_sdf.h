// The signed distance field of a triangle mesh (paper §4.2, `surface_mesh`).
//
// sample(): the triangles, in patches of neighbours along a Morton curve
// about a cell across (one triangle each where triangles are a cell or
// larger), are rasterised into the grid over their boxes grown by the exact
// band (a few cells); grid vertices within the band get the exact distance
// to the nearest triangle. Bounding balls skip the exact test where a vertex
// already holds a nearer value. Signs come from the angle-weighted
// pseudo-normal of the closest feature (Baerentzen & Aanaes 2005) when the
// mesh is a closed, consistently oriented 2-manifold without self-
// intersections, and from the generalized winding number (|w| > 1/2 is
// inside) otherwise, with a warning naming the defects. (A manifold,
// consistently oriented mesh whose only defect is holes keeps pseudo-normal
// signs away from the hole rims and uses w near them.) Beyond the exact band,
// each vertex's nearest triangle is propagated outward by parallel sweeps
// (runtime/closest_point_transform.h) and its exact distance taken, as far as
// `band`; near a hole's virtual cap the far signs are re-derived from w.
//
// eval(): the exact signed distance at one point (CGAL AABB tree + the same
// sign test), for point queries and tests.
#pragma once
#include <array>
#include <memory>
#include <mutex>
#include <string>

#include "runtime/field.h"
#include "runtime/triangle_mesh.h"

namespace strata {

struct MeshFieldOptions {
    // Exact distances within this many grid cells of the surface; beyond, closest-point propagation.
    double exact_band_cells = 3.0;
    enum class Inside { Automatic, PseudoNormals, WindingNumbers };
    Inside inside = Inside::Automatic;
    // Look for intersecting triangle pairs (which break pseudo-normal signs).
    bool check_self_intersections = true;
    // Emit strata::warn() about defects and about the inside test chosen.
    bool warn = true;
};

class MeshDistance;
class WindingNumber;

class MeshField final : public Field {
public:
    // `name` (usually the file name) prefixes warnings and errors.
    // Throws RuntimeError(BadInput) for an empty mesh, non-finite coordinates
    // or bad indices.
    MeshField(TriangleMesh mesh, std::string name, const MeshFieldOptions& options = {});
    ~MeshField() override;

    double eval(const Vec3& p) const override;
    Box bounds() const override;
    void sample(const Grid& grid, double band, std::vector<float>& out) const override;

    const TriangleMesh& mesh() const { return mesh_; }
    const MeshDefects& defects() const { return defects_; }
    bool uses_winding_numbers() const { return winding_; }
    // Generalized winding number at p (built on first use if pseudo-normals are in charge).
    double winding_number(const Vec3& p) const;

private:
    // Sign (+1 outside, -1 inside) of p whose closest point lies on `feature` of triangle t.
    double pseudo_normal_sign(const Vec3& p, const Vec3& closest, int t, int feature) const;
    const WindingNumber& winding() const;
    // > 0 if the normals point out of the region the winding number calls inside.
    double orientation_from_winding() const;

    TriangleMesh mesh_;
    std::string name_;
    MeshFieldOptions options_;
    MeshDefects defects_;
    bool winding_ = false;
    bool local_signs_ = false;  // winding mode, but pseudo-normal signs are valid away from holes
    Box bounds_;
    std::vector<Vec3> face_normal_;                  // unit
    std::vector<Vec3> vertex_normal_;                // angle-weighted pseudo-normals
    std::vector<std::array<Vec3, 3>> edge_normal_;   // per triangle corner edge
    std::vector<int> defect_edges_;                  // pairs of vertex indices: holes / non-manifold edges
    std::vector<Box> cap_boxes_;                     // where holes' virtual caps may lie
    std::vector<Vec3> tri_centre_;                   // bounding ball of each triangle
    std::vector<double> tri_radius_;
    // Per triangle: how far beside it (a fraction of the band) a point can
    // have it as its nearest triangle (runtime/nearest_reach.h); empty: all
    // the way (winding-number meshes).
    std::vector<double> tri_reach_;
    double mean_radius_ = 1;
    std::vector<int> morton_;                        // triangles along a Morton curve of their centres
    std::unique_ptr<MeshDistance> distance_;
    mutable std::unique_ptr<WindingNumber> winding_number_;
    mutable std::once_flag winding_once_;
};

// Reads the file (runtime/mesh_io.h) and builds its field; `name` in
// messages is the path as given.
std::shared_ptr<const MeshField> make_mesh_field(const std::string& path, const MeshFieldOptions& options = {});
std::shared_ptr<const MeshField> make_mesh_field(TriangleMesh mesh, const std::string& name,
                                                 const MeshFieldOptions& options = {});

}  // namespace strata
