// Quality measures against hand-computed values: the regular tet, the
// right-corner tet and a symmetric sliver; solid angles also against the
// Gram-Euler relation (sum of solid angles = 2 * sum of dihedrals - 4 pi),
// dihedral angles against a half-plane construction written here.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/tet_quality.h"
#include "tet_test_util.h"

namespace strata {
namespace {

// Dihedral angle at edge (p, q) between the half-planes towards r and s:
// the angle between r and s projected perpendicular to the edge.
double dihedral_at(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) {
    Vec3 e = normalize(q - p);
    Vec3 u = (r - p) - e * dot(r - p, e), v = (s - p) - e * dot(s - p, e);
    return std::acos(std::clamp(dot(normalize(u), normalize(v)), -1.0, 1.0));
}

double sum_dihedrals(const Vec3 p[4]) {
    const int e[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}, {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    double s = 0;
    for (auto& x : e) s += dihedral_at(p[x[0]], p[x[1]], p[x[2]], p[x[3]]);
    return s;
}

TEST(TetQuality, RegularTet) {
    // edge length 2: vertices of a cube's alternate corners
    const Vec3 p[4] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    double s[4];
    tet_solid_angles(p[0], p[1], p[2], p[3], s);
    const double omega = 3 * std::acos(1.0 / 3.0) - M_PI;  // 0.5513 sr
    for (double x : s) EXPECT_NEAR(x, omega, 1e-12);
    EXPECT_NEAR(omega, 0.5513, 1e-4);
    EXPECT_NEAR(tet_min_solid_angle(p[0], p[1], p[2], p[3]), omega, 1e-12);
    DihedralRange d = tet_dihedral_range(p[0], p[1], p[2], p[3]);
    EXPECT_NEAR(d.min_deg, 70.5288, 1e-4);
    EXPECT_NEAR(d.max_deg, 70.5288, 1e-4);
    EXPECT_NEAR(tet_radius_ratio(p[0], p[1], p[2], p[3]), 1.0, 1e-12);
    // A saturates (2 * 0.5513 > 1); at the ideal volume V does too
    EXPECT_DOUBLE_EQ(quality_shape_term(omega), 10.0);
    const double vol = std::abs(signed_volume(p[0], p[1], p[2], p[3]));
    EXPECT_NEAR(vol, 8.0 / 3.0, 1e-12);
    // orientation-independent measures, but a negative tet scores 0
    const double q = tet_quality(p[0], p[1], p[2], p[3], vol);
    const double q_swapped = tet_quality(p[0], p[1], p[3], p[2], vol);
    EXPECT_TRUE((q == 10.0 && q_swapped == 0.0) || (q == 0.0 && q_swapped == 10.0)) << q << " " << q_swapped;
}

TEST(TetQuality, RightCornerTet) {
    const Vec3 p[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    double s[4];
    tet_solid_angles(p[0], p[1], p[2], p[3], s);
    EXPECT_NEAR(s[0], M_PI / 2, 1e-12);  // an octant
    // at (1,0,0): tan(omega/2) = 1 / (3 + 2 sqrt 2)
    const double other = 2 * std::atan(1 / (3 + 2 * std::sqrt(2.0)));
    EXPECT_NEAR(other, 0.33984, 1e-5);
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(s[i], other, 1e-12);
    EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 2 * sum_dihedrals(p) - 4 * M_PI, 1e-12);
    DihedralRange d = tet_dihedral_range(p[0], p[1], p[2], p[3]);
    EXPECT_NEAR(d.min_deg, std::acos(1 / std::sqrt(3.0)) * 180 / M_PI, 1e-9);  // 54.7356
    EXPECT_NEAR(d.max_deg, 90.0, 1e-9);
    EXPECT_NEAR(tet_radius_ratio(p[0], p[1], p[2], p[3]), std::sqrt(3.0) - 1, 1e-12);
    // Quality with alpha = 0.7: A = 10 sqrt(2 * 0.33984); V with ideal volume 1/3 (twice this one)
    const double A = 10 * std::sqrt(2 * other);
    EXPECT_NEAR(quality_shape_term(other), A, 1e-12);
    EXPECT_NEAR(A, 8.2443, 1e-4);
    const double V = 10 * std::sqrt(0.5);
    EXPECT_NEAR(quality_volume_term(1.0 / 6, 1.0 / 3), V, 1e-12);
    EXPECT_NEAR(tet_quality(p[0], p[1], p[2], p[3], 1.0 / 3), 0.7 * A + 0.3 * V, 1e-12);
    // V saturates for tets above the ideal volume
    EXPECT_DOUBLE_EQ(quality_volume_term(1.0, 0.5), 10.0);
}

TEST(TetQuality, Sliver) {
    // (+-1, 0, -e), (0, +-1, e): four points near a square, volume 4e/3
    const double e = 0.01;
    const Vec3 p[4] = {{1, 0, -e}, {-1, 0, -e}, {0, 1, e}, {0, -1, e}};
    EXPECT_NEAR(signed_volume(p[0], p[1], p[2], p[3]), -4 * e / 3, 1e-15);
    DihedralRange d = tet_dihedral_range(p[0], p[1], p[2], p[3]);
    // the edges (p0 p1) and (p2 p3) have cos = (4e^2 - 1) / (4e^2 + 1): nearly flat
    EXPECT_NEAR(d.max_deg, std::acos((4 * e * e - 1) / (4 * e * e + 1)) * 180 / M_PI, 1e-9);
    EXPECT_GT(d.max_deg, 177.0);
    // the four side edges: via the independent construction
    double side = dihedral_at(p[0], p[2], p[1], p[3]) * 180 / M_PI;
    EXPECT_NEAR(d.min_deg, side, 1e-9);
    EXPECT_LT(d.min_deg, 2.0);
    // circumcentre at the origin (symmetry), faces congruent
    const double rr = 3 * e / (std::sqrt(1 + 4 * e * e) * std::sqrt(1 + e * e));
    EXPECT_NEAR(tet_radius_ratio(p[0], p[1], p[2], p[3]), rr, 1e-12);
    double s[4];
    tet_solid_angles(p[0], p[1], p[2], p[3], s);
    EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 2 * sum_dihedrals(p) - 4 * M_PI, 1e-10);
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(s[i], s[0], 1e-12);  // all corners alike
    EXPECT_LT(quality_shape_term(tet_min_solid_angle(p[0], p[1], p[2], p[3])), 2.0);
}

TEST(TetQuality, SolidAnglesObeyGramEulerOnRandomTets) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int i = 0; i < 200; ++i) {
        Vec3 p[4];
        for (auto& x : p) x = {U(rng), U(rng), U(rng)};
        double s[4];
        tet_solid_angles(p[0], p[1], p[2], p[3], s);
        EXPECT_NEAR(s[0] + s[1] + s[2] + s[3], 2 * sum_dihedrals(p) - 4 * M_PI, 1e-8);
        EXPECT_NEAR(tet_min_solid_angle(p[0], p[1], p[2], p[3]), std::min({s[0], s[1], s[2], s[3]}), 1e-12);
    }
}

TEST(TetQuality, ModelQualitiesAndCounts) {
    TetModel m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    m.tets = {{0, 1, 2, 3}, {1, 2, 3, 4}};
    if (signed_volume(m.positions[1], m.positions[2], m.positions[3], m.positions[4]) < 0) std::swap(m.tets[1][2], m.tets[1][3]);
    m.tet_material = {0, 0};
    m.rebuild_adjacency();
    // the second tet is regular with edge sqrt 2 (volume 1/3), the first the corner tet (1/6)
    std::vector<double> q = model_tet_qualities(m);  // ideal = (1/6 + 1/3) / 2 = 1/4
    ASSERT_EQ(q.size(), 2u);
    EXPECT_NEAR(q[0], 0.7 * 10 * std::sqrt(2 * 0.339837) + 0.3 * 10 * std::sqrt((1.0 / 6) / 0.25), 1e-4);
    EXPECT_NEAR(q[1], 10.0, 1e-12);
    EXPECT_EQ(count_tets_below_dihedral(m, 60.0), 1u);  // the corner tet (54.7 degrees)
    EXPECT_EQ(count_tets_below_dihedral(m, 50.0), 0u);
}

TEST(TetQuality, SurveyOfBadTetsFindsTheWorstAndItsMaterials) {
    // A regular tet (material 0), the corner tet on its face (material 1,
    // angles 54.7..90) and a sliver (material 2) on another face of the
    // corner tet: with bounds 60..170 the corner tet and the sliver are bad,
    // and the sliver (min < 2 degrees) is the worst.
    TetModel m;
    const double e = 0.01;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}, {1, -e, 1}};
    m.tets = {{0, 1, 2, 3}, {1, 2, 3, 4}, {0, 1, 3, 5}};
    for (Tet& t : m.tets)
        if (signed_volume(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]) < 0)
            std::swap(t[2], t[3]);
    for (int i = 0; i < 3; ++i)
        m.materials.add(Material{.name = std::string(1, static_cast<char>('a' + i))});
    m.tet_material = {1, 0, 2};
    m.rebuild_adjacency();
    const Tet& k = m.tets[2];
    const DihedralRange sliver = tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]);
    ASSERT_LT(sliver.min_deg, 5.0);
    BadTetSurvey s = survey_bad_tets(m, 60, 170);
    EXPECT_EQ(s.count, 2u);
    EXPECT_EQ(s.worst, 2);
    EXPECT_DOUBLE_EQ(s.worst_min_deg, sliver.min_deg);
    EXPECT_DOUBLE_EQ(s.worst_max_deg, sliver.max_deg);
    EXPECT_NEAR(s.worst_centroid.x, (0 + 1 + 0 + 1) / 4.0, 1e-15);
    EXPECT_NEAR(s.worst_centroid.y, -e / 4.0, 1e-15);
    // the sliver's own material and the corner tet's, across their shared face
    EXPECT_EQ(s.materials_at_worst, (std::vector<MaterialId>{1, 2}));
    EXPECT_TRUE(s.on_boundary);
    // bounds every tet meets: nothing to report
    BadTetSurvey none = survey_bad_tets(m, 0.5, 179.9);
    EXPECT_EQ(none.count, 0u);
    EXPECT_EQ(none.worst, -1);
}

TEST(TetQuality, LatticeSpacingOfTheFiveTetLattice) {
    // corner tets of the five-tet cube have volume h^3 / 6, the middle one h^3 / 3
    SampledScene s;
    s.grid = test::cube_grid(1.0, 4);  // h = 0.5
    s.volumes.push_back(test::sample(s.grid, "all", [](const Vec3&) { return -1.0; }, {{-INFINITY, 0, test::mat(0)}}));
    LatticeOptions o;
    o.progress = false;
    o.kind = LatticeKind::Five;
    TetModel m = mesh_lattice(s, test::table({"stone"}), o);
    EXPECT_EQ(m.lattice_spacing, 0.5);  // the mesher says
    m.lattice_spacing = 0;              // as if read from a file: estimated
    EXPECT_NEAR(lattice_spacing_estimate(m), 0.5, 1e-12);
    EXPECT_EQ(lattice_spacing_estimate(TetModel()), 0.0);
    // BCC: known from the mesher, even though its tets (h^3 / 12) would
    // make the estimate 0.79 h; copies keep it
    o.kind = LatticeKind::Bcc;
    TetModel b = mesh_lattice(s, test::table({"stone"}), o);
    TetModel copy = b;
    EXPECT_EQ(lattice_spacing_estimate(copy), 0.5);
    b.lattice_spacing = 0;
    EXPECT_NEAR(lattice_spacing_estimate(b), 0.5 * std::cbrt(0.5), 1e-9);
}

}  // namespace
}  // namespace strata
