// improve_mesh on lattice models of analytic scenes: quality improves,
// simplification meets its target, and the models stay conforming, keep
// their material volumes, their interface topology (Euler characteristics
// of every material's boundary and every interface) and stay near the true
// interfaces.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "runtime/errors.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/model_check.h"
#include "runtime/tet_quality.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;

ImproveOptions quiet(std::size_t target = 0) {
    ImproveOptions o;
    o.progress = false;
    o.target_tets = target;
    return o;
}

// Sphere A (material 0) over sphere B (material 1) in precedence: the
// interfaces meet along a circle (a junction of three surfaces).
SampledScene two_sphere_precedence(int cells) {
    SampledScene s;
    s.grid = cube_grid(1.0, cells);
    s.volumes.push_back(sample(s.grid, "a", sphere({-0.3, 0, 0}, 0.6), {{-INFINITY, 0.0, mat(0)}}));
    s.volumes.push_back(sample(s.grid, "b", sphere({0.3, 0, 0}, 0.6), {{-INFINITY, 0.0, mat(1)}}));
    return s;
}

int euler_characteristic(const SurfaceMesh& m) {
    std::set<std::pair<int, int>> edges;
    for (const auto& t : m.triangles)
        for (int e = 0; e < 3; ++e) edges.insert(std::minmax(t[e], t[(e + 1) % 3]));
    return static_cast<int>(m.positions.size()) - static_cast<int>(edges.size()) + static_cast<int>(m.triangles.size());
}

// Euler characteristic of every material's boundary and of every interface.
std::map<std::pair<int, int>, int> topology(const TetModel& m) {
    std::map<std::pair<int, int>, int> r;
    for (int k = 0; k < m.materials.size(); ++k) r[{k, -100}] = euler_characteristic(m.material_boundary(k));
    for (const InterfaceSurface& s : m.interface_surfaces()) r[{s.a, s.b}] = euler_characteristic(s.mesh);
    return r;
}

void expect_sound(const TetModel& m) {
    ModelCheck c = check_model(m);
    EXPECT_TRUE(c.conforming()) << c.summary();
    EXPECT_EQ(conformity_problems(m), "");
    for (int k = 0; k < m.materials.size(); ++k)
        EXPECT_EQ(conformity_problems(m, [&](int t) { return m.tet_material[t] == k; }), "") << "material " << k;
    EXPECT_EQ(m.neighbors.size(), m.tets.size());
    EXPECT_EQ(m.colors.size(), m.positions.size());
}

void expect_volumes_within(const std::vector<double>& before, const TetModel& m, double rel) {
    auto after = material_volumes(m);
    ASSERT_EQ(after.size(), before.size());
    for (std::size_t i = 0; i < before.size(); ++i) EXPECT_NEAR(after[i] / before[i], 1.0, rel) << "material " << i;
}

// max | |p| - r | over interface sample points of the nested spheres
// (0: r 0.8..1, 1: 0.5..0.8, 2: < 0.5; outer boundary r = 1)
double nested_sphere_deviation(const TetModel& m) {
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        double r = s.b == kNoMaterial ? 1.0 : (std::min(s.a, s.b) == 0 ? 0.8 : 0.5);
        for (const auto& t : s.mesh.triangles) {
            const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
            for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
                worst = std::max(worst, std::abs(length(p) - r));
        }
    }
    return worst;
}

TEST(MeshImprove, QualityOnlyImprovesNestedSpheres) {
    TetModel m = mesh_lattice(nested_layers(12), table({"crust", "mantle", "core"}), quiet_lattice());
    const double h = 2.2 / 12;
    const QualityStats q0 = measure_quality(m);
    const auto v0 = material_volumes(m);
    const auto topo0 = topology(m);
    const double dev0 = nested_sphere_deviation(m);
    const std::size_t n0 = m.tets.size();
    ImproveOptions o = quiet();
    ImproveStats st = improve_mesh(m, o);
    const QualityStats q1 = measure_quality(m);
    expect_sound(m);
    EXPECT_GT(q1.min_dihedral_deg, q0.min_dihedral_deg + 1.0);
    EXPECT_LT(q1.max_dihedral_deg, q0.max_dihedral_deg + 5.0);
    EXPECT_GT(q1.mean_radius_ratio, q0.mean_radius_ratio + 0.05);
    EXPECT_LT(count_tets_below_dihedral(m, 10), count_tets_below_dihedral(mesh_lattice(nested_layers(12), table({"a", "b", "c"}), quiet_lattice()), 10) / 5);
    EXPECT_LE(m.tets.size(), n0);
    EXPECT_EQ(st.tets_before, n0);
    EXPECT_EQ(st.tets_after, m.tets.size());
    EXPECT_GE(st.min_quality_after, st.min_quality_before);
    expect_volumes_within(v0, m, 0.01);
    EXPECT_EQ(topology(m), topo0);
    EXPECT_LE(nested_sphere_deviation(m), dev0 + o.max_interface_tolerance * h + 0.02 * h);
    EXPECT_EQ(m.materials.size(), 3);
    EXPECT_EQ(m.materials[1].name, "mantle");
}

TEST(MeshImprove, SimplifiesNestedSpheresToHalf) {
    TetModel m = mesh_lattice(nested_layers(12), table({"crust", "mantle", "core"}), quiet_lattice());
    const double h = 2.2 / 12;
    const auto v0 = material_volumes(m);
    const auto topo0 = topology(m);
    const double dev0 = nested_sphere_deviation(m);
    const QualityStats q0 = measure_quality(m);
    const std::size_t target = m.tets.size() / 2;
    ImproveOptions o = quiet(target);
    ImproveStats st = improve_mesh(m, o);
    EXPECT_TRUE(st.target_met);
    EXPECT_NEAR(static_cast<double>(m.tets.size()), static_cast<double>(target), 0.05 * target);
    expect_sound(m);
    expect_volumes_within(v0, m, 0.01);
    EXPECT_EQ(topology(m), topo0);
    EXPECT_LE(nested_sphere_deviation(m), dev0 + o.max_interface_tolerance * h + 0.02 * h);
    // fewer tets, and still better shaped than the lattice
    const QualityStats q1 = measure_quality(m);
    EXPECT_GT(q1.min_dihedral_deg, q0.min_dihedral_deg);
    EXPECT_GT(q1.mean_radius_ratio, q0.mean_radius_ratio);
}

TEST(MeshImprove, TwoSpherePrecedenceKeepsItsJunction) {
    const TetModel lattice = mesh_lattice(two_sphere_precedence(12), table({"a", "b"}), quiet_lattice());
    const auto v0 = material_volumes(lattice);
    const auto topo0 = topology(lattice);
    // three interfaces: a|b, a|air, b|air, each a disk (Euler characteristic 1)
    EXPECT_EQ(topo0.at({0, 1}), 1);
    EXPECT_EQ(topo0.at({0, kNoMaterial}), 1);
    EXPECT_EQ(topo0.at({1, kNoMaterial}), 1);
    const QualityStats q0 = measure_quality(lattice);
    {
        TetModel m = lattice;
        improve_mesh(m, quiet());
        expect_sound(m);
        expect_volumes_within(v0, m, 0.01);
        EXPECT_EQ(topology(m), topo0);
        const QualityStats q1 = measure_quality(m);
        EXPECT_GT(q1.min_dihedral_deg, q0.min_dihedral_deg);
        EXPECT_GT(q1.mean_radius_ratio, q0.mean_radius_ratio);
    }
    {
        TetModel m = lattice;
        const std::size_t target = lattice.tets.size() / 2;
        ImproveStats st = improve_mesh(m, quiet(target));
        EXPECT_TRUE(st.target_met);
        EXPECT_NEAR(static_cast<double>(m.tets.size()), static_cast<double>(target), 0.05 * target);
        expect_sound(m);
        expect_volumes_within(v0, m, 0.01);
        EXPECT_EQ(topology(m), topo0);
    }
}

TEST(MeshImprove, IsDeterministicAndKeepsTetParameters) {
    TetModel lattice = mesh_lattice(nested_precedence(6), table({"crust", "mantle", "core"}), quiet_lattice());
    lattice.ensure_tet_params();
    TetModel a = lattice, b = lattice;
    improve_mesh(a, quiet(lattice.tets.size() * 2 / 3));
    improve_mesh(b, quiet(lattice.tets.size() * 2 / 3));
    ASSERT_EQ(a.tets, b.tets);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]);
    EXPECT_EQ(a.tet_material, b.tet_material);
    // per-tet parameters follow their material
    ASSERT_EQ(a.tet_params.size(), a.tets.size());
    for (std::size_t t = 0; t < a.tets.size(); ++t)
        EXPECT_EQ(a.tet_params[t].density, static_cast<float>(a.materials[a.tet_material[t]].density));
}

TEST(MeshImprove, RefusesInvertedTetsAndLeavesTinyModelsSound) {
    TetModel m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.tets = {{0, 2, 1, 3}};  // negative
    m.tet_material = {0};
    m.materials = table({"x"});
    m.rebuild_adjacency();
    EXPECT_THROW(improve_mesh(m, quiet()), RuntimeError);
    m.tets = {{0, 1, 2, 3}};
    m.rebuild_adjacency();
    m.set_default_colors();
    ImproveStats st = improve_mesh(m, quiet());
    EXPECT_EQ(m.tets.size(), 1u);
    EXPECT_EQ(st.tets_after, 1u);
    expect_sound(m);
    TetModel empty;
    EXPECT_EQ(improve_mesh(empty, quiet()).tets_after, 0u);
}

}  // namespace
}  // namespace strata
