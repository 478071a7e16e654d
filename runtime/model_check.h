// Conformity and quality measures of a TetModel, computed from the tets
// alone (faces matched by sorting, not through the stored neighbours), then
// compared with the stored neighbours and boundary triangles.
#pragma once
#include <array>
#include <cstddef>
#include <string>

#include "runtime/tet_model.h"

namespace strata {

struct ModelCheck {
    std::size_t nonpositive_tets = 0;       // signed volume <= 0
    std::size_t overshared_faces = 0;       // a face in more than two tets
    std::size_t misoriented_faces = 0;      // shared face with the same orientation on both sides
    std::size_t neighbor_errors = 0;        // stored neighbours disagree with the matched faces
    std::size_t boundary_faces = 0;         // faces in exactly one tet (plus both sides of crack faces)
    std::size_t crack_faces = 0;            // faces in two tets that an operator separated (both neighbours none)
    std::size_t boundary_list_errors = 0;   // `boundary` does not list exactly those faces
    std::size_t nonmanifold_edges = 0;      // boundary edges not shared by exactly two boundary triangles, opposite
    std::size_t bad_vertex_refs = 0;        // indices out of range or repeated in a tet
    bool conforming() const {
        return nonpositive_tets == 0 && overshared_faces == 0 && misoriented_faces == 0 && neighbor_errors == 0 &&
               boundary_list_errors == 0 && nonmanifold_edges == 0 && bad_vertex_refs == 0;
    }
    std::string summary() const;  // "conforming" or the list of problems
};

ModelCheck check_model(const TetModel& model);

struct QualityStats {
    double min_dihedral_deg = 0, max_dihedral_deg = 0;
    double min_radius_ratio = 0, mean_radius_ratio = 0;  // 3 r_in / r_circ, 1 for the regular tet
    std::array<std::size_t, 10> radius_ratio_histogram{};  // bins of width 0.1 over [0, 1]
    double min_volume = 0, max_volume = 0;
};

QualityStats measure_quality(const TetModel& model);

// The six dihedral angles (radians) and the radius ratio of one tet.
void tet_dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double out[6]);
double tet_radius_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

}  // namespace strata
