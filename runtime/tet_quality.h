// Per-tet quality measures for mesh improvement (paper §4.4) and reporting.
//
// The paper's score, 0 (worst) .. 10 (best):
//   Quality(t) = alpha * A(t) + (1 - alpha) * V(t),   alpha = 0.7
//   A(t) = 10 * min(1, sqrt(2 * min solid angle(t)))       (steradians)
//   V(t) = 10 * min(1, sqrt(volume(t) / ideal volume))
// with ideal volume = total model volume / desired tet count. A saturates at
// a minimum solid angle of 0.5 sr (the regular tet has 0.5513 sr).
// Dihedral angles and the radius ratio come from model_check.h
// (tet_dihedral_angles, tet_radius_ratio); this file only adds what that
// one lacks.
#pragma once
#include "runtime/tet_model.h"

namespace strata {

constexpr double kQualityAlpha = 0.7;

// The solid angle (steradians) at each corner of the tet, corner i at
// vertex i (Van Oosterom & Strackee 1983). Orientation-independent.
void tet_solid_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double out[4]);
double tet_min_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// The paper's shape and size terms and their blend (see above). A tet with
// non-positive signed volume scores 0.
double quality_shape_term(double min_solid_angle);                 // A(t)
double quality_volume_term(double volume, double ideal_volume);    // V(t)
double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double ideal_volume,
                   double alpha = kQualityAlpha);

// Minimum and maximum dihedral angle of one tet, degrees.
struct DihedralRange {
    double min_deg = 0, max_deg = 0;
};
DihedralRange tet_dihedral_range(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Quality(t) of every tet of a model; ideal volume = total volume / desired
// count (desired_count <= 0: the model's own count).
std::vector<double> model_tet_qualities(const TetModel& model, double desired_count = 0, double alpha = kQualityAlpha);

// The lattice spacing h a model was built with: TetModel::lattice_spacing
// if set (mesh_lattice sets it), else estimated from its tets: cube root of
// six times the median tet volume (exact for the five-tet lattice, whose
// corner tets have volume h^3 / 6; the BCC lattice's tets have h^3 / 12, so
// it gives 0.79 h there). 0 for an empty model.
double lattice_spacing_estimate(const TetModel& model);

// Tets whose smallest dihedral angle is below `deg` degrees.
std::size_t count_tets_below_dihedral(const TetModel& model, double deg);

// The dihedral bounds `strata run` repairs toward by default (the issue's
// goal), which it and `strata info` report against.
inline constexpr double kGoodMinDihedralDeg = 12, kGoodMaxDihedralDeg = 162;

// The tets with a dihedral angle outside [below_deg, above_deg], for telling
// the user where a model misses the bounds: how many, the worst (the
// smallest minimum angle under the bound; if none is under it, the largest
// maximum over it), its angles and centroid, and the materials
// of it and its face neighbours (sorted, distinct; kNoMaterial is left out).
// Needs the model's neighbours.
struct BadTetSurvey {
    std::size_t count = 0;
    int32_t worst = -1;  // -1: none
    double worst_min_deg = 0, worst_max_deg = 0;
    Vec3 worst_centroid{0, 0, 0};
    std::vector<MaterialId> materials_at_worst;
    bool on_boundary = false;  // the worst tet has a face on the model's surface
};
BadTetSurvey survey_bad_tets(const TetModel& model, double below_deg, double above_deg);

}  // namespace strata
