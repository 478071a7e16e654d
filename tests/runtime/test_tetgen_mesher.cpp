// The TetGen back end and its surface clean-up: conforming models with the
// lattice model's materials, volumes and interface topology, better shaped
// tets, enclosed air left empty; remesh_surfaces keeps surfaces near the
// original and raises their smallest angle.
#include <gtest/gtest.h>

#include <set>

#include "runtime/errors.h"
#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/surface_remesh.h"
#include "runtime/tet_quality.h"
#include "runtime/tetgen_mesher.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;

TetgenOptions quiet() {
    TetgenOptions o;
    o.progress = false;
    return o;
}

int euler_characteristic(const SurfaceMesh& m) {
    std::set<std::pair<int, int>> edges;
    for (const auto& t : m.triangles)
        for (int e = 0; e < 3; ++e) edges.insert(std::minmax(t[e], t[(e + 1) % 3]));
    return static_cast<int>(m.positions.size()) - static_cast<int>(edges.size()) + static_cast<int>(m.triangles.size());
}

void expect_sound(const TetModel& m) {
    ModelCheck c = check_model(m);
    EXPECT_TRUE(c.conforming()) << c.summary();
    EXPECT_EQ(conformity_problems(m), "");
    for (int k = 0; k < m.materials.size(); ++k)
        EXPECT_EQ(conformity_problems(m, [&](int t) { return m.tet_material[t] == k; }), "") << "material " << k;
}

TEST(TetgenMesher, NestedSpheresConformKeepVolumesAndBeatTheLattice) {
    // the five-tet lattice: TetGen's angles beat it (the BCC lattice's 18
    // degrees at this coarse resolution are as good as TetGen's)
    LatticeOptions five = quiet_lattice();
    five.kind = LatticeKind::Five;
    const TetModel lattice = mesh_lattice(nested_layers(12), table({"crust", "mantle", "core"}), five);
    const auto v0 = material_volumes(lattice);
    TetgenStats st;
    TetModel m = mesh_tetgen(lattice, quiet(), &st);
    expect_sound(m);
    EXPECT_EQ(m.materials.size(), 3);
    EXPECT_EQ(m.materials[2].name, "core");
    EXPECT_EQ(st.regions, 3u);
    EXPECT_TRUE(st.remeshed);
    EXPECT_GT(st.surface_min_angle_deg, st.surface_min_angle_before_deg);
    auto v = material_volumes(m);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[i] / v0[i], 1.0, 0.01) << "material " << i;
    const QualityStats q0 = measure_quality(lattice), q = measure_quality(m);
    EXPECT_GT(q.min_dihedral_deg, q0.min_dihedral_deg);
    EXPECT_GT(q.min_dihedral_deg, 10.0);
    EXPECT_GT(q.mean_radius_ratio, q0.mean_radius_ratio);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(euler_characteristic(m.material_boundary(k)), euler_characteristic(lattice.material_boundary(k)));
}

TEST(TetgenMesher, LatticeSurfacesAsIsGiveExactlyTheLatticeVolumes) {
    // without the clean-up TetGen keeps the lattice's surface triangles (-Y),
    // so every material region has exactly the same volume
    const TetModel lattice = mesh_lattice(nested_precedence(10), table({"crust", "mantle", "core"}), quiet_lattice());
    TetgenOptions o = quiet();
    o.remesh_surfaces = false;
    o.improve = false;
    TetgenStats st;
    TetModel m = mesh_tetgen(lattice, o, &st);
    expect_sound(m);
    EXPECT_FALSE(st.remeshed);
    EXPECT_EQ(st.tets, m.tets.size());
    EXPECT_EQ(st.dropped_tets, 0u);
    const auto v0 = material_volumes(lattice), v = material_volumes(m);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[i], v0[i], 1e-9 * v0[i]) << "material " << i;
    // the boundary triangles are the lattice's
    EXPECT_EQ(m.boundary.size(), lattice.boundary.size());
}

TEST(TetgenMesher, EnclosedAirStaysEmpty) {
    // a shell r in [0.6, 1] with air inside: TetGen meshes the cavity too,
    // but those tets are in no region and are dropped
    SampledScene s;
    s.grid = cube_grid(1.1, 12);
    s.volumes.push_back(sample(s.grid, "shell", sphere({0, 0, 0}, 1.0), {{-0.4, 0.0, mat(0)}}));
    const TetModel lattice = mesh_lattice(s, table({"shell"}), quiet_lattice());
    TetgenOptions o = quiet();
    o.improve = false;  // (tested elsewhere; the cavity is TetGen's business)
    TetgenStats st;
    TetModel m = mesh_tetgen(lattice, o, &st);
    expect_sound(m);
    EXPECT_GT(st.dropped_tets, 0u);
    for (int32_t t = 0; t < m.num_tets(); ++t) ASSERT_GT(length(m.tet_centroid(t)), 0.5) << "a tet in the cavity";
    EXPECT_NEAR(material_volumes(m)[0] / material_volumes(lattice)[0], 1.0, 0.01);
    // two boundary components: the outer sphere and the cavity wall
    EXPECT_EQ(euler_characteristic(m.boundary_surface()), 4);
}

TEST(TetgenMesher, TwoSpherePrecedenceAndSeparateRegions) {
    // sphere a over sphere b (a junction circle), plus a separate ball of a
    SampledScene s;
    s.grid = cube_grid(1.2, 14);
    auto two = [](const Vec3& p) { return std::min(length(p - Vec3{-0.3, 0.3, 0}) - 0.5, length(p - Vec3{0.6, -0.7, 0}) - 0.3); };
    s.volumes.push_back(sample(s.grid, "a", two, {{-INFINITY, 0.0, mat(0)}}));
    s.volumes.push_back(sample(s.grid, "b", sphere({0.2, 0.3, 0}, 0.5), {{-INFINITY, 0.0, mat(1)}}));
    const TetModel lattice = mesh_lattice(s, table({"a", "b"}), quiet_lattice());
    TetgenStats st;
    TetModel m = mesh_tetgen(lattice, quiet(), &st);
    expect_sound(m);
    EXPECT_EQ(st.regions, 3u);  // two regions of a, one of b
    const auto v0 = material_volumes(lattice), v = material_volumes(m);
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(v[i] / v0[i], 1.0, 0.01) << "material " << i;
    for (int k = 0; k < 2; ++k) EXPECT_EQ(euler_characteristic(m.material_boundary(k)), euler_characteristic(lattice.material_boundary(k)));
    EXPECT_GT(measure_quality(m).min_dihedral_deg, measure_quality(lattice).min_dihedral_deg);
}

TEST(TetgenMesher, EmptyModelIsAnError) {
    EXPECT_THROW(mesh_tetgen(TetModel(), quiet()), RuntimeError);
}

TEST(SurfaceRemesh, RaisesTheSmallestAngleAndStaysNearTheSurface) {
    // the hard case: cut surfaces without warping, full of needles
    LatticeOptions lo = quiet_lattice();
    lo.warp = 0;
    const TetModel lattice = mesh_lattice(nested_layers(12), table({"a", "b", "c"}), lo);
    const double h = 2.2 / 12;
    // the outer boundary only: one closed surface near the unit sphere
    SurfaceMesh b = lattice.boundary_surface();
    LabeledSurface s;
    s.positions = b.positions;
    s.triangles = b.triangles;
    s.labels.assign(b.triangles.size(), 7);
    double dev0 = 0, angle0 = 180;
    for (const auto& t : s.triangles) {
        angle0 = std::min(angle0, triangle_min_angle_deg(s.positions[t[0]], s.positions[t[1]], s.positions[t[2]]));
        for (int i = 0; i < 3; ++i) dev0 = std::max(dev0, std::abs(length(s.positions[t[i]]) - 1.0));
    }
    SurfaceRemeshOptions o;
    o.h = h;
    o.tolerance = 0.05;
    SurfaceRemeshStats st = remesh_surfaces(s, o);
    EXPECT_NEAR(st.min_angle_before_deg, angle0, 1e-9);
    double angle = 180, dev = 0;
    std::set<std::pair<int, int>> directed;
    for (const auto& t : s.triangles) {
        angle = std::min(angle, triangle_min_angle_deg(s.positions[t[0]], s.positions[t[1]], s.positions[t[2]]));
        for (int i = 0; i < 3; ++i) {
            dev = std::max(dev, std::abs(length(s.positions[t[i]]) - 1.0));
            EXPECT_TRUE(directed.insert({t[i], t[(i + 1) % 3]}).second) << "an edge traversed twice the same way";
        }
    }
    EXPECT_NEAR(st.min_angle_after_deg, angle, 1e-9);
    EXPECT_GT(angle, 15.0);
    EXPECT_GT(angle, angle0);
    EXPECT_LE(dev, dev0 + o.tolerance * h + 1e-12);
    // still a closed, consistently oriented sphere: every directed edge has its reverse
    for (const auto& [a, c] : directed) EXPECT_TRUE(directed.count({c, a}));
    SurfaceMesh out;
    out.positions = s.positions;
    out.triangles = s.triangles;
    EXPECT_EQ(euler_characteristic(out), 2);
    EXPECT_LT(s.triangles.size(), b.triangles.size());
    EXPECT_EQ(s.labels.size(), s.triangles.size());
}

}  // namespace
}  // namespace strata
