// improve_mesh on lattice models of analytic scenes: quality improves,
// simplification meets its target, and the models stay conforming, keep
// their material volumes, their interface topology (Euler characteristics
// of every material's boundary and every interface) and stay near the true
// interfaces.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <map>
#include <set>

#include "runtime/errors.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/mesh_work.h"
#include "runtime/model_check.h"
#include "runtime/tet_quality.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;

// The lattice without warping (LatticeOptions::warp = 0): full of slivers
// wherever an interface passes near a lattice vertex, the case the improve
// loop was written for and repair's stress case.
LatticeOptions unwarped() {
    LatticeOptions o = quiet_lattice();
    o.warp = 0;
    return o;
}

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
    TetModel m = mesh_lattice(nested_layers(12), table({"crust", "mantle", "core"}), unwarped());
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
    EXPECT_LT(count_tets_below_dihedral(m, 10), count_tets_below_dihedral(mesh_lattice(nested_layers(12), table({"a", "b", "c"}), unwarped()), 10) / 5);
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
    TetModel m = mesh_lattice(nested_layers(12), table({"crust", "mantle", "core"}), unwarped());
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
    const TetModel lattice = mesh_lattice(two_sphere_precedence(12), table({"a", "b"}), unwarped());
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
    TetModel lattice = mesh_lattice(nested_precedence(6), table({"crust", "mantle", "core"}), unwarped());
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

// --- repair mode ----------------------------------------------------------

ImproveOptions repair_options(double below = 12, double above = 162) {
    ImproveOptions o = quiet();
    o.repair_below_dihedral_deg = below;
    o.repair_above_dihedral_deg = above;
    return o;
}

// Tets with a dihedral angle outside [below, above], from model_check's angles.
std::size_t count_bad(const TetModel& m, double below = 12, double above = 162) {
    std::size_t n = 0;
    for (const Tet& k : m.tets) {
        double a[6];
        tet_dihedral_angles(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]], a);
        bool bad = false;
        for (double x : a) bad |= x * 180 / M_PI < below || x * 180 / M_PI > above;
        n += bad;
    }
    return n;
}

// max | |p| - r | over the vertices of the nested spheres' interface triangles
double nested_sphere_vertex_deviation(const TetModel& m) {
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        const double r = s.b == kNoMaterial ? 1.0 : (std::min(s.a, s.b) == 0 ? 0.8 : 0.5);
        for (const auto& t : s.mesh.triangles)
            for (int32_t v : t) worst = std::max(worst, std::abs(length(s.mesh.positions[v]) - r));
    }
    return worst;
}

const double kShellVolume[3] = {ball_volume(1.0) - ball_volume(0.8), ball_volume(0.8) - ball_volume(0.5), ball_volume(0.5)};

void expect_identical(const TetModel& a, const TetModel& b) {
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t i = 0; i < a.positions.size(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << "vertex " << i;
    ASSERT_EQ(a.tets, b.tets);
    ASSERT_EQ(a.tet_material, b.tet_material);
    ASSERT_EQ(a.neighbors, b.neighbors);
    ASSERT_EQ(a.colors, b.colors);
    ASSERT_EQ(a.boundary.size(), b.boundary.size());
    for (std::size_t i = 0; i < a.boundary.size(); ++i) {
        ASSERT_EQ(a.boundary[i].tet, b.boundary[i].tet);
        ASSERT_EQ(a.boundary[i].v, b.boundary[i].v);
    }
}

// The raw lattice (many slivers): repair removes almost all bad tets and
// keeps the model sound, its volumes and interfaces.
TEST(SliverRepair, NestedSpheresLattice) {
    const int cells = 16;
    const double h = 2.2 / cells;
    const TetModel lattice = mesh_lattice(nested_layers(cells), table({"crust", "mantle", "core"}), unwarped());
    const std::size_t bad0 = count_bad(lattice);
    ASSERT_GT(bad0, lattice.tets.size() / 20);  // the stress case: more than 5 % bad
    const auto v0 = material_volumes(lattice);
    const auto topo0 = topology(lattice);
    const double dev0 = nested_sphere_vertex_deviation(lattice);
    TetModel m = lattice;
    const ImproveOptions o = repair_options();
    const ImproveStats st = improve_mesh(m, o);
    expect_sound(m);
    EXPECT_EQ(topology(m), topo0);
    // Not every bad tet can be repaired: the worst that stay sit on thin
    // interface triangles (a flat tet on a sliver triangle cannot be fixed
    // without moving the interface beyond the tolerance), so the claim is a
    // large reduction, and the stats must agree with an independent count.
    const std::size_t bad1 = count_bad(m);
    EXPECT_LT(bad1, bad0 / 10) << bad0 << " -> " << bad1;
    EXPECT_EQ(st.bad_before, bad0);
    EXPECT_EQ(st.bad_after, bad1);
    EXPECT_EQ(st.tets_after, m.tets.size());
    EXPECT_GT(measure_quality(m).mean_radius_ratio, measure_quality(lattice).mean_radius_ratio);
    // volumes: within the budget of the lattice's, and so no further from
    // the analytic shells than the lattice was plus that budget
    const auto v1 = material_volumes(m);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(v1[k] / v0[k], 1.0, o.volume_tolerance) << "material " << k;
        EXPECT_LE(std::abs(v1[k] - kShellVolume[k]), std::abs(v0[k] - kShellVolume[k]) + o.volume_tolerance * v0[k]);
    }
    // interfaces: vertices move only along them, within tol * h
    EXPECT_LE(nested_sphere_vertex_deviation(m), dev0 + o.interface_tolerance * h * 1.01);
}

// max over the vertices of the two-sphere model's interface triangles of
// their distance to the true surface: a|air and a|b lie on sphere a (it has
// precedence), b|air on sphere b.
double two_sphere_vertex_deviation(const TetModel& m) {
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        const Vec3 c = s.a == 1 && s.b == kNoMaterial ? Vec3{0.3, 0, 0} : Vec3{-0.3, 0, 0};
        for (const auto& t : s.mesh.triangles)
            for (int32_t v : t) worst = std::max(worst, std::abs(length(s.mesh.positions[v] - c) - 0.6));
    }
    return worst;
}

// The warped lattice (the mesher's default) has bad tets only where its
// interfaces meet (the junction circle of the two spheres): repair fixes
// every one of them.
TEST(SliverRepair, WarpedLatticeIsFullyRepaired) {
    const int cells = 16;
    const double h = 2.0 / cells;
    const TetModel lattice = mesh_lattice(two_sphere_precedence(cells), table({"a", "b"}), quiet_lattice());
    const std::size_t bad0 = count_bad(lattice);
    ASSERT_GT(bad0, 0u);
    ASSERT_LT(bad0, lattice.tets.size() / 20);
    const auto v0 = material_volumes(lattice);
    const auto topo0 = topology(lattice);
    const double dev0 = two_sphere_vertex_deviation(lattice);
    TetModel m = lattice;
    const ImproveOptions o = repair_options();
    const ImproveStats st = improve_mesh(m, o);
    expect_sound(m);
    EXPECT_EQ(topology(m), topo0);
    EXPECT_EQ(st.bad_before, bad0);
    EXPECT_EQ(count_bad(m), 0u);
    EXPECT_EQ(st.bad_after, 0u);
    EXPECT_GE(measure_quality(m).min_dihedral_deg, 12.0 - 1e-9);
    EXPECT_LE(measure_quality(m).max_dihedral_deg, 162.0 + 1e-9);
    EXPECT_GE(st.min_dihedral_after, 12.0 - 1e-9);
    const auto v1 = material_volumes(m);
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(v1[k] / v0[k], 1.0, o.volume_tolerance) << "material " << k;
    EXPECT_LE(two_sphere_vertex_deviation(m), dev0 + o.interface_tolerance * h * 1.01);
    // no simplification: the count changes only around the bad tets (flips,
    // collapses of their short edges)
    EXPECT_LE(std::abs(static_cast<double>(m.tets.size()) - static_cast<double>(lattice.tets.size())), 2.0 * bad0)
        << bad0 << " bad tets";
}

TEST(SliverRepair, DeterministicForAnyThreadCount) {
    TetModel lattice = mesh_lattice(nested_precedence(12), table({"crust", "mantle", "core"}), unwarped());
    lattice.ensure_tet_params();
    TetModel a = lattice, b = lattice, c = lattice;
    improve_mesh(a, repair_options());
    improve_mesh(b, repair_options());
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        improve_mesh(c, repair_options());
    }
    expect_identical(a, b);
    expect_identical(a, c);
    ASSERT_NE(a.tets, lattice.tets);  // it did something
    // per-tet parameters follow their material
    ASSERT_EQ(a.tet_params.size(), a.tets.size());
    for (std::size_t t = 0; t < a.tets.size(); ++t)
        EXPECT_EQ(a.tet_params[t].density, static_cast<float>(a.materials[a.tet_material[t]].density));
}

TEST(SliverRepair, LeavesAModelWithoutBadTetsUntouched) {
    // every cell inside: the uncut five-tet lattice; its corner tets have
    // dihedral angles of 90 and acos(1/sqrt 3) = 54.7 degrees, the central
    // ones 70.5
    SampledScene s;
    s.grid = cube_grid(1.0, 6);
    s.volumes.push_back(sample(s.grid, "box", [](const Vec3&) { return -1.0; }, {{-INFINITY, 0.0, mat(0)}}));
    LatticeOptions five = quiet_lattice();
    five.kind = LatticeKind::Five;
    const TetModel lattice = mesh_lattice(s, table({"x"}), five);
    ASSERT_EQ(count_bad(lattice), 0u);
    TetModel m = lattice;
    const ImproveStats st = improve_mesh(m, repair_options());
    EXPECT_EQ(st.bad_before, 0u);
    EXPECT_EQ(st.bad_after, 0u);
    EXPECT_NEAR(st.min_dihedral_before, std::acos(1 / std::sqrt(3.0)) * 180 / M_PI, 1e-9);
    EXPECT_NEAR(st.max_dihedral_before, 90.0, 1e-9);
    expect_identical(m, lattice);
    // Asking for more than the corner tets have: whatever repair does, it
    // never lowers the worst score (every action raises the minimum of the
    // tets it touches).
    m = lattice;
    const ImproveStats st2 = improve_mesh(m, repair_options(60, 120));
    expect_sound(m);
    EXPECT_EQ(st2.bad_before, count_bad(lattice, 60, 120));
    EXPECT_EQ(st2.bad_after, count_bad(m, 60, 120));
    EXPECT_GE(st2.min_quality_after, st2.min_quality_before);
    EXPECT_GE(measure_quality(m).min_dihedral_deg, measure_quality(lattice).min_dihedral_deg - 1e-9);
}

TEST(SliverRepair, UnwarpedTwoSpherePrecedenceKeepsItsJunction) {
    const TetModel lattice = mesh_lattice(two_sphere_precedence(12), table({"a", "b"}), unwarped());
    const auto topo0 = topology(lattice);
    const auto v0 = material_volumes(lattice);
    TetModel m = lattice;
    const ImproveOptions o = repair_options();
    improve_mesh(m, o);
    expect_sound(m);
    EXPECT_EQ(topology(m), topo0);
    EXPECT_LT(count_bad(m), count_bad(lattice) / 4);
    const auto v1 = material_volumes(m);
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(v1[k] / v0[k], 1.0, o.volume_tolerance) << "material " << k;
}

// The scan repair starts with (and `strata run` uses to skip repair): its
// count agrees with an independent one from tet_dihedral_angles, its
// extremes with measure_quality's, and a tet that is not positive counts.
TEST(SliverRepair, TheDihedralScanCountsWhatRepairWouldWorkOn) {
    const TetModel lattice = mesh_lattice(nested_layers(16), table({"crust", "mantle", "core"}), unwarped());
    const ImproveOptions o = repair_options();
    const DihedralScan scan = scan_dihedrals(lattice, o);
    EXPECT_EQ(scan.bad, count_bad(lattice));
    ASSERT_GT(scan.bad, 0u);
    const QualityStats q = measure_quality(lattice);
    EXPECT_NEAR(scan.min_deg, q.min_dihedral_deg, 1e-6);
    EXPECT_NEAR(scan.max_deg, q.max_dihedral_deg, 1e-6);
    // the warped lattice at 30 cells scans clean (an independent count says
    // so too), and repair then returns it as it was
    TetModel good = mesh_lattice(nested_layers(30), table({"crust", "mantle", "core"}), quiet_lattice());
    ASSERT_EQ(count_bad(good), 0u);
    EXPECT_EQ(scan_dihedrals(good, o).bad, 0u);
    const TetModel before = good;
    const ImproveStats st = improve_mesh(good, o);
    EXPECT_EQ(st.bad_before, 0u);
    EXPECT_EQ(st.bad_after, 0u);
    EXPECT_EQ(good.tets, before.tets);
    EXPECT_EQ(good.positions, before.positions);
    // an inverted tet is counted, even a well-shaped one
    TetModel inv;
    inv.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    inv.tets = {{0, 2, 1, 3}};
    inv.tet_material = {0};
    EXPECT_EQ(scan_dihedrals(inv, o).bad, 1u);
    // stopping at the first bad tet: some bad found on the lattice with
    // bad tets, and on the clean model the same full result as without
    EXPECT_GT(scan_dihedrals(lattice, o, /*stop_at_bad=*/true).bad, 0u);
    EXPECT_EQ(scan_dihedrals(inv, o, true).bad, 1u);
    const DihedralScan full = scan_dihedrals(good, o), stopping = scan_dihedrals(good, o, true);
    EXPECT_EQ(stopping.bad, 0u);
    EXPECT_EQ(stopping.min_deg, full.min_deg);
    EXPECT_EQ(stopping.max_deg, full.max_deg);
    EXPECT_EQ(stopping.min_score, full.min_score);
}

TEST(SliverRepair, RefusesInvertedTetsWithoutTouchingTheModel) {
    TetModel m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.tets = {{0, 2, 1, 3}};  // negative
    m.tet_material = {0};
    m.materials = table({"x"});
    m.rebuild_adjacency();
    const TetModel before = m;
    EXPECT_THROW(improve_mesh(m, repair_options()), RuntimeError);
    EXPECT_EQ(m.tets, before.tets);
    EXPECT_EQ(m.positions, before.positions);
    TetModel empty;
    EXPECT_EQ(improve_mesh(empty, repair_options()).tets_after, 0u);
}

// Volume-preserving placement: smoothing an interface vertex in repair
// mode keeps every material's volume (to rounding), while plain sliding
// along the curved interface does not.
TEST(SliverRepair, InterfaceSmoothingKeepsMaterialVolumes) {
    TetModel lattice = mesh_lattice(nested_layers(10), table({"crust", "mantle", "core"}), unwarped());
    for (bool preserve : {true, false}) {
        TetModel m = lattice;
        ImproveOptions o = repair_options();
        o.repair_preserve_volume = preserve;
        o.volume_tolerance = 1.0;  // no budget in the way: measure what sliding does
        improve::MeshWork w(m, o);
        auto volumes = [&] {
            std::vector<double> v(3, 0.0);
            for (std::size_t t = 0; t < w.tets.size(); ++t)
                if (w.alive[t]) v[w.mat[t]] += w.volume(w.tets[t]);
            return v;
        };
        ImproveStats st;
        double worst = 0;
        int moved = 0;
        std::vector<improve::Label> labels;
        for (int32_t v = 0; v < static_cast<int32_t>(w.pos.size()) && moved < 40; ++v) {
            w.labels_of(v, labels);
            if (labels.size() != 1) continue;  // one interface through v
            const auto before = volumes();
            if (!w.try_smooth(v, st)) continue;
            ++moved;
            const auto after = volumes();
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(after[k] - before[k]) / before[k]);
        }
        ASSERT_GE(moved, 10) << "preserve " << preserve;
        if (preserve) {
            EXPECT_LT(worst, 1e-12);
        } else {
            EXPECT_GT(worst, 1e-7);
        }
    }
}

// A block of n^3 unit cubes, six Kuhn tets each (the paths from corner 000
// to 111), material 0 below z = 1 and 1 above: the interface z = 1 meets
// the outer boundary along four straight junction lines.
TetModel kuhn_block(int n) {
    TetModel m;
    auto id = [n](int i, int j, int k) { return static_cast<int32_t>(i + (n + 1) * (j + (n + 1) * k)); };
    for (int k = 0; k <= n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) m.positions.push_back({double(i), double(j), double(k)});
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (const auto& p : perms) {
                    int c[3] = {i, j, k};
                    Tet t;
                    t[0] = id(c[0], c[1], c[2]);
                    for (int s = 0; s < 3; ++s) {
                        ++c[p[s]];
                        t[s + 1] = id(c[0], c[1], c[2]);
                    }
                    if (signed_volume(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]) < 0)
                        std::swap(t[2], t[3]);
                    m.tets.push_back(t);
                    m.tet_material.push_back(k < 1 ? 0 : 1);
                }
    m.materials = table({"below", "above"});
    m.lattice_spacing = 1;
    m.rebuild_adjacency();
    return m;
}

// A vertex on a junction line (interface z = 1 meeting the boundary y = 0)
// pushed along the line squeezes its tets; smoothing moves it back along
// the line -- exactly on both planes, so no material volume changes --
// where Laplacian smoothing would leave it (interfaces meet there).
TEST(SliverRepair, JunctionVerticesSlideAlongTheirCurve) {
    TetModel m = kuhn_block(3);
    const int32_t v = 1 + 4 * (0 + 4 * 1);  // (1, 0, 1)
    ASSERT_EQ(m.positions[v], (Vec3{1, 0, 1}));
    m.positions[v].x = 1.8;
    improve::MeshWork w(m, repair_options());
    auto star_min = [&] {
        double q = INFINITY;
        for (int32_t t : w.star(v)) q = std::min(q, w.quality_at(t));
        return q;
    };
    auto volumes = [&] {
        std::vector<double> vol(2, 0.0);
        for (std::size_t t = 0; t < w.tets.size(); ++t)
            if (w.alive[t]) vol[w.mat[t]] += w.volume(w.tets[t]);
        return vol;
    };
    std::vector<improve::Label> labels;
    w.labels_of(v, labels);
    ASSERT_GE(labels.size(), 2u);  // on the junction: the boundary below, above, and the interface
    const double q0 = star_min();
    const auto vol0 = volumes();
    ImproveStats st;
    ASSERT_TRUE(w.try_smooth(v, st));
    EXPECT_EQ(w.pos[v].y, 0.0);
    EXPECT_EQ(w.pos[v].z, 1.0);
    EXPECT_LT(w.pos[v].x, 1.8);
    EXPECT_GT(star_min(), q0);
    const auto vol1 = volumes();
    EXPECT_NEAR(vol1[0], vol0[0], 1e-12);
    EXPECT_NEAR(vol1[1], vol0[1], 1e-12);
    // the block's corner on the junction (boundaries x = 0, y = 0 and the
    // interface) has nowhere to go
    const int32_t corner = 0 + 4 * (0 + 4 * 1);
    const Vec3 c0 = w.pos[corner];
    w.try_smooth(corner, st);
    EXPECT_EQ(w.pos[corner], c0);
}

// Thin layers of varying thickness (like the lumpy candy's frosting and
// foil: levels of a field far from a distance) leave bad tets where
// warping is refused, next to two interfaces at once. (The lumpy candy
// itself, 48 cells, is where collapses onto a face inside another material
// showed up, which the per-material link conditions let through; the
// whole-mesh link condition now refuses them. bench_repair MODEL.vtu
// checks such saved models.)
// A lumpy candy in two thin layers (0.06 and 0.03 of field value, with a
// gradient of 1..1.8): frosting and foil, the foil about a quarter of the
// lattice spacing at 16 cells (up to 0.24 h).
SampledScene wavy_candy(int cells) {
    SampledScene s;
    s.grid = cube_grid(1.0, cells);
    const auto field = [](const Vec3& p) {
        return (length(p) - 0.6) * (1 + 0.8 * (0.5 + 0.5 * std::sin(25 * (p.x + p.y + p.z)))) +
               0.04 * std::sin(11 * p.x) * std::sin(13 * p.y) * std::sin(9 * p.z);
    };
    s.volumes.push_back(sample(s.grid, "candy", field, {{-INFINITY, 0.0, mat(0)}, {0.0, 0.06, mat(1)}, {0.06, 0.09, mat(2)}}));
    return s;
}

TEST(SliverRepair, WavyThinLayersStayConforming) {
    for (int cells : {16, 20, 24, 28}) {
        const SampledScene s = wavy_candy(cells);
        const TetModel lattice = mesh_lattice(s, table({"candy", "frosting", "foil"}), quiet_lattice());
        const auto topo0 = topology(lattice);
        const auto v0 = material_volumes(lattice);
        TetModel m = lattice;
        const ImproveOptions o = repair_options();
        const ImproveStats st = improve_mesh(m, o);
        SCOPED_TRACE(cells);
        expect_sound(m);
        EXPECT_EQ(topology(m), topo0);
        EXPECT_LT(st.bad_after, st.bad_before);
        const auto v1 = material_volumes(m);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(v1[k] / v0[k], 1.0, o.volume_tolerance) << "material " << k;
    }
}

// Relabelling keeps every material boundary manifold: on the wavy candy's
// foil (up to 0.24 h thick), repairs with 0.1-0.3 h of room relabelled foil
// tets with one face against the frosting and the opposite vertex on the
// foil's other side, and the foil's boundary went from two spheres (Euler
// characteristic 4) to 0. Topology is measured on the written model,
// independently of the repair's own tests.
TEST(SliverRepair, RelabellingKeepsThinLayersManifold) {
    for (int cells : {16, 20}) {
        const TetModel lattice = mesh_lattice(wavy_candy(cells), table({"candy", "frosting", "foil"}), quiet_lattice());
        const auto topo0 = topology(lattice);
        for (double t : {0.1, 0.2, 0.3}) {
            SCOPED_TRACE(testing::Message() << cells << " cells, tolerance " << t);
            TetModel m = lattice;
            ImproveOptions o = repair_options(16, 150);
            o.interface_tolerance = t;
            o.max_interface_tolerance = std::max(o.max_interface_tolerance, t);
            improve_mesh(m, o);
            expect_sound(m);
            EXPECT_EQ(topology(m), topo0);
        }
    }
}

// The tolerance ladder: with no room above the first tolerance it is the
// plain repair, model for model; with room it keeps the best of the rungs
// (each repaired from the original) that keep the plain repair's topology:
// the first without bad tets, else the fewest bad, then the largest
// minimum angle; never worse than the plain repair, and still a sound model
// with the lattice's topology and volumes.
TEST(SliverRepair, TheToleranceLadderKeepsTheBestRung) {
    for (int cells : {16, 20}) {
        SCOPED_TRACE(cells);
        const SampledScene s = wavy_candy(cells);
        const TetModel lattice = mesh_lattice(s, table({"candy", "frosting", "foil"}), quiet_lattice());
        // bounds stricter than the default leave bad tets for the ladder
        // (whose second pass TheSecondPassStartsFromTheKeptRung tests)
        ImproveOptions o = repair_options(16, 150);
        o.repair_second_pass_tolerance = 0;
        TetModel plain = lattice;
        const ImproveStats ps = improve_mesh(plain, o);
        TetModel same = lattice;
        repair_with_tolerance_ladder(same, o, o.interface_tolerance);
        EXPECT_EQ(same.tets, plain.tets);
        EXPECT_EQ(same.positions, plain.positions);
        ASSERT_GT(ps.bad_after, 0u);  // room for the ladder to work
        // the rungs, one by one
        std::size_t want_bad = ps.bad_after;
        double want_min = ps.min_dihedral_after, want_tol = o.interface_tolerance;
        for (double t : {0.1, 0.2, 0.3}) {
            if (want_bad == 0) break;
            TetModel m = lattice;
            ImproveOptions r = o;
            r.interface_tolerance = t;
            r.max_interface_tolerance = std::max(o.max_interface_tolerance, t);
            const ImproveStats st = improve_mesh(m, r);
            if (topology(m) != topology(plain)) continue;  // refused by the ladder
            if (st.bad_after < want_bad || (st.bad_after == want_bad && st.min_dihedral_after > want_min))
                want_bad = st.bad_after, want_min = st.min_dihedral_after, want_tol = t;
        }
        TetModel m = lattice;
        const ImproveStats ls = repair_with_tolerance_ladder(m, o, 0.3);
        EXPECT_EQ(ls.bad_after, want_bad);
        EXPECT_EQ(ls.min_dihedral_after, want_min);
        EXPECT_EQ(ls.final_interface_tolerance, want_tol);
        EXPECT_LE(ls.bad_after, ps.bad_after);
        EXPECT_EQ(count_bad(m, 16, 150), ls.bad_after);
        expect_sound(m);
        EXPECT_EQ(topology(m), topology(lattice));
        const auto v0 = material_volumes(lattice), v1 = material_volumes(m);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(v1[k] / v0[k], 1.0, o.volume_tolerance) << "material " << k;
    }
}

// The ladder's second pass: where the kept rung leaves a few bad tets, the
// kept model is repaired once more at min(its tolerance, 0.1 h) and that is kept
// if it leaves fewer bad tets with the same topology; the result is the
// model that two plain repairs in a row give, its stats the sum of both.
TEST(SliverRepair, TheSecondPassStartsFromTheKeptRung) {
    int second_passes = 0;
    std::size_t plain_splits = 0;
    for (int cells : {16, 20, 24}) {
        SCOPED_TRACE(cells);
        // (the interfaces as cut, not fitted: the case arises on those)
        LatticeOptions cut = quiet_lattice();
        cut.fit_interfaces = false;
        const TetModel lattice = mesh_lattice(wavy_candy(cells), table({"candy", "frosting", "foil"}), cut);
        ImproveOptions o = repair_options(16, 150);
        o.repair_crowded_fraction = 1;  // (strict bounds: no input counts as crowded)
        ImproveOptions one = o;
        one.repair_second_pass_tolerance = 0;
        TetModel first = lattice;
        const ImproveStats fs = repair_with_tolerance_ladder(first, one, 0.3);
        // the ladder's first repair and its rungs do not split edges (the
        // second pass may), where a plain repair of the same model does
        EXPECT_EQ(fs.edge_splits, 0u);
        {
            TetModel plain = lattice;
            plain_splits += improve_mesh(plain, o).edge_splits;
        }
        TetModel want = first;
        std::size_t want_bad = fs.bad_after;
        double want_tol = 0;
        if (fs.bad_after > 0 && fs.bad_after <= o.repair_second_pass_max_fraction * fs.tets_after) {
            TetModel again = first;
            ImproveOptions r = o;
            r.interface_tolerance = std::min(fs.final_interface_tolerance, 0.1);
            const ImproveStats as = improve_mesh(again, r);
            if (as.bad_after < fs.bad_after && topology(again) == topology(first))
                want = again, want_bad = as.bad_after, want_tol = r.interface_tolerance;
        }
        TetModel m = lattice;
        const ImproveStats st = repair_with_tolerance_ladder(m, o, 0.3);
        EXPECT_EQ(m.tets, want.tets);
        EXPECT_EQ(m.positions, want.positions);
        EXPECT_EQ(st.bad_before, fs.bad_before);
        EXPECT_EQ(st.bad_after, want_bad);
        EXPECT_EQ(count_bad(m, 16, 150), want_bad);
        EXPECT_EQ(st.second_pass_tolerance, want_tol);
        EXPECT_EQ(st.final_interface_tolerance, fs.final_interface_tolerance);
        if (want_tol > 0) {
            ++second_passes;
            EXPECT_GT(st.repair_tries, fs.repair_tries);
            EXPECT_LT(st.bad_after, fs.bad_after);
        }
        expect_sound(m);
        EXPECT_EQ(topology(m), topology(lattice));
        const auto v0 = material_volumes(lattice), v1 = material_volumes(m);
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(v1[k] / v0[k], 1.0, 2 * o.volume_tolerance) << "material " << k;
        // the form that repairs into a second model: the same result, and
        // the input as it was
        const TetModel input = lattice;
        TetModel out;
        const ImproveStats cs = repair_with_tolerance_ladder(input, out, o, 0.3);
        EXPECT_EQ(out.tets, m.tets);
        EXPECT_EQ(out.positions, m.positions);
        EXPECT_EQ(out.tet_material, m.tet_material);
        EXPECT_EQ(cs.bad_after, st.bad_after);
        EXPECT_EQ(cs.second_pass_tolerance, st.second_pass_tolerance);
        EXPECT_EQ(input.tets, lattice.tets);
        EXPECT_EQ(input.positions, lattice.positions);
    }
    EXPECT_GE(second_passes, 1);  // the case this tests arose
    EXPECT_GT(plain_splits, 0u);  // and splits would have been made
}

// Interface edges of a model (both ends on the same single interface),
// from the vertices in id order until about 400 are found, sorted.
std::vector<std::pair<int32_t, int32_t>> single_interface_edges(TetModel& model) {
    std::vector<std::pair<int32_t, int32_t>> edges;
    improve::MeshWork w(model, repair_options());  // copies the model's arrays
    std::vector<improve::Label> lv, lw;
    for (int32_t v = 0; v < static_cast<int32_t>(w.pos.size()) && edges.size() < 400; ++v) {
        w.labels_of(v, lv);
        if (lv.size() != 1) continue;
        for (int32_t t : w.star(v))
            for (int32_t x : w.tets[t]) {
                if (x == v) continue;
                w.labels_of(x, lw);
                if (lw == lv) edges.push_back({v, x});
            }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

// Volume-preserving collapses: collapsing v -> w along an interface moves
// w so that every material keeps its volume (to rounding), unless the moved
// w fails a check, when w stays and the collapse is the plain one.
TEST(SliverRepair, InterfaceCollapsesKeepMaterialVolumes) {
    TetModel lattice = mesh_lattice(nested_layers(10), table({"crust", "mantle", "core"}), unwarped());
    const auto edges = single_interface_edges(lattice);
    int kept = 0, plain = 0;
    for (const auto& [v, x] : edges) {
        std::vector<double> change[2];
        Vec3 moved_to[2];
        for (int preserve = 0; preserve < 2; ++preserve) {
            TetModel m = lattice;
            ImproveOptions o = repair_options();
            o.collapse_preserve_volume = preserve;
            o.volume_tolerance = 1.0;  // no budget in the way: measure what collapsing does
            improve::MeshWork w(m, o);
            auto volumes = [&] {
                std::vector<double> vol(3, 0.0);
                for (std::size_t t = 0; t < w.tets.size(); ++t)
                    if (w.alive[t]) vol[w.mat[t]] += w.volume(w.tets[t]);
                return vol;
            };
            const auto before = volumes();
            ImproveStats st;
            if (!w.try_collapse(v, x, st)) break;
            const auto after = volumes();
            for (int k = 0; k < 3; ++k) change[preserve].push_back((after[k] - before[k]) / before[k]);
            moved_to[preserve] = w.pos[x];
        }
        if (change[1].empty()) continue;
        ASSERT_EQ(change[0].size(), 3u);  // the plain collapse is allowed whenever the preserving one is
        if (moved_to[1] != moved_to[0]) {
            ++kept;
            for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(change[1][k]), 1e-12) << "material " << k;
        } else {
            ++plain;
            for (int k = 0; k < 3; ++k) EXPECT_EQ(change[1][k], change[0][k]);
        }
    }
    EXPECT_GE(kept, 5) << plain << " plain collapses";
}


// A collapse on one interface whose plain volume change is over budget
// passes when w can be placed to give the volume back (with
// collapse_preserve_volume), and only then: the budget used to be checked
// on the plain change first, so such collapses were never placed.
TEST(SliverRepair, OverBudgetCollapsesPassWhenPlacementGivesTheVolumeBack) {
    TetModel lattice = mesh_lattice(nested_layers(10), table({"crust", "mantle", "core"}), unwarped());
    const auto edges = single_interface_edges(lattice);
    auto volumes = [](const improve::MeshWork& w) {
        std::vector<double> vol(3, 0.0);
        for (std::size_t t = 0; t < w.tets.size(); ++t)
            if (w.alive[t]) vol[w.mat[t]] += w.volume(w.tets[t]);
        return vol;
    };
    int placed = 0;
    for (const auto& [v, x] : edges) {
        // the plain collapse's relative change, with no budget in the way
        double change = 0;
        {
            TetModel m = lattice;
            ImproveOptions o = repair_options();
            o.volume_tolerance = o.max_volume_tolerance = 1.0;
            improve::MeshWork w(m, o);
            const auto before = volumes(w);
            ImproveStats st;
            if (!w.try_collapse(v, x, st)) continue;
            const auto after = volumes(w);
            for (int k = 0; k < 3; ++k) change = std::max(change, std::abs(after[k] - before[k]) / before[k]);
        }
        if (!(change > 1e-9)) continue;
        ImproveOptions o = repair_options();
        o.volume_tolerance = o.max_volume_tolerance = 0.5 * change;  // the plain collapse is over budget
        bool ok[2] = {false, false};
        for (int preserve = 0; preserve < 2; ++preserve) {
            TetModel m = lattice;
            o.collapse_preserve_volume = preserve;
            improve::MeshWork w(m, o);
            const auto before = volumes(w);
            ImproveStats st;
            ok[preserve] = w.try_collapse(v, x, st);
            if (ok[preserve]) {
                const auto after = volumes(w);
                for (int k = 0; k < 3; ++k)
                    EXPECT_LE(std::abs(after[k] - before[k]), 0.5 * change * before[k] + 1e-15) << "material " << k;
            }
        }
        EXPECT_FALSE(ok[0]) << "a collapse over budget passed without placement";
        placed += ok[1];
    }
    EXPECT_GE(placed, 5);
}

// An interface folded through a sliver: a unit square a b c d with d
// raised by delta, a sliver (a, b, c, d) of material 1 between the cone
// from P above (material 0, over the square's upper triangulation a b d,
// b c d) and the cone from Q below (material 1, over a b c, a c d). The
// sliver's four vertices are all on the 0 | 1 interface (its upper faces)
// and its flat dihedral angles are atan(delta) = 8.5 degrees; the flip that
// would remove it hands it to material 0 and moves the interface onto the
// lower triangulation, delta / 2 (0.075 h) away at the square's centre:
// beyond the repair's 0.05 h, within the 0.2 h that relabelling allows.
TetModel folded_sliver(double delta, Vec3 Q = {0.5, 0.5, -0.8}) {
    TetModel m;
    m.materials = table({"upper", "lower"});
    const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{1, 1, 0}, d{0, 1, delta}, P{0.5, 0.5, 0.8};
    m.positions = {a, b, c, d, P, Q};
    auto add = [&](Tet t, MaterialId mat) {
        if (signed_volume(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]) < 0)
            std::swap(t[2], t[3]);
        m.tets.push_back(t);
        m.tet_material.push_back(mat);
    };
    add({4, 0, 1, 3}, 0);
    add({4, 1, 2, 3}, 0);
    add({0, 1, 2, 3}, 1);  // the sliver
    add({5, 0, 1, 2}, 1);
    add({5, 0, 2, 3}, 1);
    m.rebuild_adjacency();
    m.set_default_colors();
    return m;
}

TEST(SliverRepair, AFoldedInterfaceSliverTakesItsNeighboursMaterial) {
    // (Here the sliver's own side could also remove it, by the 3-2 flip
    // around a-c; on the armadillo's folds that flip is blocked. So this
    // drives the relabelling directly, the way repair_tet does.)
    const double delta = 0.15;
    const Vec3 P{0.5, 0.5, 0.8}, Q{0.5, 0.5, -0.8}, a{0, 0, 0}, b{1, 0, 0}, c{1, 1, 0}, d{0, 1, delta};
    ImproveOptions o = repair_options();
    o.length_scale = 1.0;
    o.volume_tolerance = o.max_volume_tolerance = 0.2;  // the sliver is 9 % of material 0: no budget in the way
    TetModel m = folded_sliver(delta);
    ASSERT_EQ(conformity_problems(m), "");
    ASSERT_EQ(count_bad(m), 1u);
    const int32_t sliver = 2;
    {
        improve::MeshWork w(m, o);
        EXPECT_FALSE(w.relabel_ok(sliver, 1));  // its own material
        EXPECT_FALSE(w.relabel_ok(sliver, kNoMaterial));
        ASSERT_TRUE(w.relabel_ok(sliver, 0));
        // P's tet (a, b, d, P) against the sliver: its outer faces would
        // become 1 | outside, where material 1 never met the outside
        EXPECT_FALSE(w.relabel_ok(0, 1));
    }
    {
        // allowed no more than the repair's own 0.05 h, the interface may not move 0.075 h
        ImproveOptions strict = o;
        strict.max_interface_tolerance = strict.interface_tolerance;
        improve::MeshWork w(m, strict);
        EXPECT_FALSE(w.relabel_ok(sliver, 0));
    }
    improve::MeshWork w(m, o);
    const double sv = w.volume(w.tets[sliver]);
    w.set_material(sliver, 0, nullptr);
    EXPECT_EQ(w.mat[sliver], 0);
    EXPECT_NEAR(w.material_drift[0], sv, 1e-15);
    EXPECT_NEAR(w.material_drift[1], -sv, 1e-15);
    // now one material around b-d: the 3-2 flip there removes the sliver
    int e = -1;
    for (int k = 0; k < 6; ++k) {
        const int32_t x = w.tets[sliver][kTetEdges[k][0]], y = w.tets[sliver][kTetEdges[k][1]];
        if (std::minmax(x, y) == std::minmax(int32_t(1), int32_t(3))) e = k;
    }
    ASSERT_GE(e, 0);
    ImproveStats st;
    ASSERT_TRUE(w.try_edge_flip(sliver, e, st));
    EXPECT_EQ(st.flips_32, 1u);
    TetModel out;
    w.write(out, m);
    out.rebuild_adjacency();
    EXPECT_EQ(count_bad(out), 0u);
    expect_sound(out);
    // material 0 is P's cone over the lower triangulation, material 1 Q's
    const auto vol = material_volumes(out);
    EXPECT_NEAR(vol[0], std::abs(signed_volume(P, a, b, c)) + std::abs(signed_volume(P, a, c, d)), 1e-12);
    EXPECT_NEAR(vol[1], std::abs(signed_volume(Q, a, b, c)) + std::abs(signed_volume(Q, a, c, d)), 1e-12);
    std::set<int32_t> iv;  // the 0 | 1 interface: a b c d only
    for (const InterfaceSurface& s : out.interface_surfaces())
        if (s.a != kNoMaterial && s.b != kNoMaterial)
            for (const auto& t : s.mesh.triangles)
                for (int32_t v : t) iv.insert(v);
    EXPECT_EQ(iv.size(), 4u);
}

// An edge a-b along z with a ring of five vertices round it, one of them
// (r0) almost on it: the ring's tets beside r0 are flat. All of material 0,
// or with two_materials the first two tets of material 1 (the edge then
// lies on their interface).
TetModel long_edge_ring(bool two_materials = false) {
    TetModel m;
    m.materials = table({"inside", "other"});
    const double L = 1.0;
    m.positions = {{0, 0, -L}, {0, 0, L}, {0.08, 0, 0}};
    for (int i = 1; i < 5; ++i) m.positions.push_back({std::cos(2 * M_PI * i / 5), std::sin(2 * M_PI * i / 5), 0});
    for (int i = 0; i < 5; ++i) {
        Tet t{0, 1, 2 + i, 2 + (i + 1) % 5};
        if (signed_volume(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]) < 0)
            std::swap(t[2], t[3]);
        m.tets.push_back(t);
        m.tet_material.push_back(two_materials && i < 2 ? 1 : 0);
    }
    m.rebuild_adjacency();
    m.set_default_colors();
    return m;
}

// The edge split (runtime/edge_split.cpp), driven directly: the five flat
// tets round the long edge become ten with every angle within 12..162; the
// outer boundary, the volume and the other vertices stay exactly as they
// were; the new vertex lies inside and gets its material's colour. Round an
// edge between two materials it refuses and changes nothing.
TEST(SliverRepair, AnEdgeSplitMendsTheRingRoundALongEdge) {
    TetModel m = long_edge_ring();
    ASSERT_EQ(conformity_problems(m), "");
    ASSERT_GE(count_bad(m), 2u);
    ImproveOptions o = repair_options();
    o.length_scale = 1.0;
    improve::MeshWork w(m, o);
    int e = -1;
    for (int k = 0; k < 6; ++k)
        if (std::minmax(w.tets[0][kTetEdges[k][0]], w.tets[0][kTetEdges[k][1]]) == std::minmax(int32_t(0), int32_t(1))) e = k;
    ASSERT_GE(e, 0);
    ImproveStats st;
    ASSERT_TRUE(w.try_edge_split(0, e, st));
    EXPECT_EQ(st.edge_splits, 1u);
    TetModel out;
    w.write(out, m);
    expect_sound(out);
    EXPECT_EQ(out.tets.size(), 10u);
    ASSERT_EQ(out.positions.size(), 8u);
    EXPECT_EQ(count_bad(out), 0u);
    for (std::size_t v = 0; v < m.positions.size(); ++v) EXPECT_EQ(out.positions[v], m.positions[v]) << v;
    // the new vertex: strictly inside the ring, in its material's colour
    const Vec3 p = out.positions[7];
    EXPECT_LT(std::abs(p.z), 1.0);
    EXPECT_LT(std::hypot(p.x, p.y), 1.0);
    const Vec3 c = m.materials[0].color;
    EXPECT_EQ(out.colors[7], (Color3{static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)}));
    // the same volume and the same outer boundary (as sorted position triples)
    EXPECT_NEAR(material_volumes(out)[0], material_volumes(m)[0], 1e-12);
    auto faces = [](const TetModel& x) {
        std::vector<std::array<std::array<double, 3>, 3>> f;
        for (const BoundaryTriangle& b : x.boundary) {
            std::array<std::array<double, 3>, 3> t;
            for (int k = 0; k < 3; ++k) t[k] = {x.positions[b.v[k]].x, x.positions[b.v[k]].y, x.positions[b.v[k]].z};
            std::sort(t.begin(), t.end());
            f.push_back(t);
        }
        std::sort(f.begin(), f.end());
        return f;
    };
    out.rebuild_adjacency();
    EXPECT_EQ(faces(out), faces(m));

    // round an edge between two materials: refused, nothing changed
    TetModel two = long_edge_ring(true);
    improve::MeshWork w2(two, o);
    ImproveStats st2;
    EXPECT_FALSE(w2.try_edge_split(0, e, st2));
    EXPECT_EQ(st2.edge_splits, 0u);
    TetModel out2;
    w2.write(out2, two);
    EXPECT_EQ(out2.positions.size(), two.positions.size());
    EXPECT_EQ(out2.tets, two.tets);
}

// Through repair the split is the last resort: here removing the edge (the
// best triangulation of the five-vertex ring) mends the ring first, and no
// vertex is added.
TEST(SliverRepair, TheEdgeSplitComesAfterTheFlips) {
    TetModel m = long_edge_ring();
    ImproveOptions o = repair_options();
    o.length_scale = 1.0;
    const ImproveStats st = improve_mesh(m, o);
    expect_sound(m);
    EXPECT_EQ(count_bad(m), 0u);
    EXPECT_EQ(st.edge_removals, 1u);
    EXPECT_EQ(st.edge_splits, 0u);
    EXPECT_EQ(m.positions.size(), 7u);
}

// The repair tolerance for coarsened interfaces: 1.5 x the accuracy in
// units of h, never below the default (0.05) nor above 0.3; the default
// where some interface is fine (min_accuracy 0).
TEST(CoarsenedRepairTolerance, FollowsTheAccuracyWithinItsBounds) {
    const double h = 0.02, dflt = ImproveOptions{}.interface_tolerance;
    EXPECT_EQ(coarsened_repair_tolerance(0, h), dflt);
    EXPECT_DOUBLE_EQ(coarsened_repair_tolerance(0.1 * h, h), 0.15);
    EXPECT_EQ(coarsened_repair_tolerance(0.01 * h, h), dflt);
    EXPECT_EQ(coarsened_repair_tolerance(0.2 * h, h), 0.3);
    EXPECT_EQ(coarsened_repair_tolerance(5 * h, h), 0.3);
}

// The answers improve_mesh keeps between questions (ImproveOptions::
// reuse_answers: interface faces, collapse candidates, failed edge
// removals, cached qualities) must be the answers asked afresh: the same
// model, bit for bit: improving and simplifying (where a stale collapse
// candidate or edge failure would change a decision) the two spheres in
// precedence, with their three interfaces and junction, and repairing the
// nested layers as cut.
TEST(MeshImprove, KeptAnswersGiveTheModelFreshOnesGive) {
    const TetModel junction = mesh_lattice(two_sphere_precedence(6), table({"a", "b"}), unwarped());
    const TetModel slivers = mesh_lattice(nested_layers(10), table({"crust", "mantle", "core"}), unwarped());
    struct Case {
        const char* name;
        const TetModel* lattice;
        ImproveOptions options;
    };
    const Case cases[] = {
        {"improve, junction", &junction, quiet()},
        {"simplify, junction", &junction, quiet(junction.tets.size() / 2)},
        {"repair", &slivers, repair_options()},
    };
    for (const Case& c : cases) {
        TetModel kept = *c.lattice, fresh = *c.lattice;
        ImproveOptions again = c.options;
        again.reuse_answers = false;
        const ImproveStats a = improve_mesh(kept, c.options), b = improve_mesh(fresh, again);
        EXPECT_GT(a.smooths + a.collapses + a.flips_23 + a.flips_32, 0u) << c.name;
        EXPECT_EQ(a.collapses, b.collapses) << c.name;
        EXPECT_EQ(a.smooths, b.smooths) << c.name;
        ASSERT_EQ(kept.tets, fresh.tets) << c.name;
        EXPECT_EQ(kept.tet_material, fresh.tet_material) << c.name;
        ASSERT_EQ(kept.positions.size(), fresh.positions.size()) << c.name;
        for (std::size_t i = 0; i < kept.positions.size(); ++i) ASSERT_EQ(kept.positions[i], fresh.positions[i]) << c.name;
    }
}

}  // namespace
}  // namespace strata
