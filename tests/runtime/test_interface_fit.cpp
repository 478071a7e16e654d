// The fit of the interface vertices to their level sets (runtime/interface_fit.h,
// LatticeOptions::fit_interfaces): measured against the analytic spheres and
// planes the scenes sample, independently of the runtime's own measures.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <set>

#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/tet_quality.h"
#include "tests/runtime/tet_test_util.h"

namespace strata::test {
namespace {

constexpr double inf = INFINITY;

LatticeOptions with_fit(bool fit) {
    LatticeOptions o = quiet_lattice();
    o.fit_interfaces = fit;
    return o;
}

// Distance from the nested spheres' interfaces to their spheres at the
// points of a barycentric grid on each interface triangle (corners, points
// on the edges and inside, 4 steps along each edge): the largest, and the
// root mean square weighted by area (the surface's L2 distance).
struct SphereError {
    double max = 0, rms = 0;
};
SphereError nested_sphere_error(const TetModel& m) {
    SphereError e;
    double sum2 = 0, area = 0;
    constexpr int kSteps = 4;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        const double r = s.b == kNoMaterial ? 1.0 : ((s.a == 2 || s.b == 2) ? 0.5 : 0.8);
        for (const auto& t : s.mesh.triangles) {
            const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
            const double A = 0.5 * length(cross(b - a, c - a));
            double tri2 = 0;
            int n = 0;
            for (int i = 0; i <= kSteps; ++i)
                for (int j = 0; i + j <= kSteps; ++j) {
                    const Vec3 p = a + (b - a) * (double(i) / kSteps) + (c - a) * (double(j) / kSteps);
                    const double d = std::abs(length(p) - r);
                    e.max = std::max(e.max, d);
                    tri2 += d * d;
                    ++n;
                }
            sum2 += A * tri2 / n;
            area += A;
        }
    }
    e.rms = std::sqrt(sum2 / area);
    return e;
}

// Dihedral extremes over the model, in degrees.
std::pair<double, double> dihedral_extremes(const TetModel& m) {
    double lo = 180, hi = 0;
    for (const Tet& t : m.tets) {
        const DihedralRange r = tet_dihedral_range(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]);
        lo = std::min(lo, r.min_deg), hi = std::max(hi, r.max_deg);
    }
    return {lo, hi};
}

// The pairs of materials (kNoMaterial: outside) whose faces meet at each vertex.
std::vector<std::set<std::pair<int, int>>> interfaces_at_vertices(const TetModel& m) {
    std::vector<std::set<std::pair<int, int>>> at(m.positions.size());
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) {
            const int32_t n = m.neighbors[t][f];
            const int a = m.tet_material[t], b = n == kNoNeighbor ? kNoMaterial : m.tet_material[n];
            if (a == b) continue;
            for (int i = 0; i < 4; ++i)
                if (i != f) at[m.tets[t][i]].insert({std::min(a, b), std::max(a, b)});
        }
    return at;
}

TEST(InterfaceFit, PutsTheSpheresTrianglesAcrossTheirSpheres) {
    for (int cells : {16, 24}) {
        SCOPED_TRACE(cells);
        const SampledScene s = nested_layers(cells);
        const MaterialTable mt = table({"crust", "mantle", "core"});
        const TetModel cut = mesh_lattice(s, mt, with_fit(false));
        LatticeStats st;
        const TetModel fit = mesh_lattice(s, mt, with_fit(true), &st);
        // the same tets and materials: only positions change
        ASSERT_EQ(fit.tets, cut.tets);
        ASSERT_EQ(fit.tet_material, cut.tet_material);
        EXPECT_EQ(conformity_problems(fit), "");
        EXPECT_GT(st.interface_fit_moved, st.interface_fit_candidates / 2);
        // closer to the spheres, by the largest distance and by the RMS, and
        // the material volumes closer to the analytic shells'
        const SphereError e0 = nested_sphere_error(cut), e1 = nested_sphere_error(fit);
        // (measured at 16 / 24 cells: max 0.79 / 0.72, RMS 0.62 / 0.56, volume 0.11 / 0.07 of the cut's)
        EXPECT_LT(e1.max, 0.85 * e0.max);
        EXPECT_LT(e1.rms, 0.7 * e0.rms);
        EXPECT_LT(nested_volume_error(fit), 0.2 * nested_volume_error(cut));
        // no dihedral angle pushed past 15 / 155 degrees, none outside worse
        const auto [lo0, hi0] = dihedral_extremes(cut);
        const auto [lo1, hi1] = dihedral_extremes(fit);
        EXPECT_GE(lo1, std::min(lo0, 15.0) - 1e-9);
        EXPECT_LE(hi1, std::max(hi0, 155.0) + 1e-9);
        // only vertices on an interface moved, each by at most a fifth of
        // the lattice spacing (a fifth of its fan's shortest edge)
        const double h = s.grid.h;
        const auto labels = interfaces_at_vertices(cut);
        std::size_t moved = 0;
        for (std::size_t v = 0; v < cut.positions.size(); ++v) {
            const double d = length(fit.positions[v] - cut.positions[v]);
            if (labels[v].empty()) {
                ASSERT_EQ(d, 0.0) << "vertex " << v << " on no interface moved";
            }
            EXPECT_LE(d, 0.2 * h * std::sqrt(3.0));
            moved += d > 0;
        }
        EXPECT_EQ(moved, st.interface_fit_moved);
    }
}

TEST(InterfaceFit, FitsTheOctreeLatticesCoarsenedInterfacesToo) {
    // mesher = adaptive with accuracy: interfaces across coarse BCC cells,
    // whose chords are longer and lie further under the spheres
    const SampledScene s = nested_layers(48);
    const MaterialTable mt = table({"crust", "mantle", "core"});
    LatticeOptions o = with_fit(false);
    o.adaptive = true;
    o.adaptive_accuracy = 0.2 * s.grid.h;
    const TetModel cut = mesh_lattice(s, mt, o);
    o.fit_interfaces = true;
    LatticeStats st;
    const TetModel fit = mesh_lattice(s, mt, o, &st);
    ASSERT_EQ(st.adaptive_lattice, AdaptiveLattice::Octree);
    ASSERT_EQ(fit.tets, cut.tets);
    EXPECT_EQ(conformity_problems(fit), "");
    const SphereError e0 = nested_sphere_error(cut), e1 = nested_sphere_error(fit);
    // (measured: max 0.70, RMS 0.56, volume error 0.08 of the cut's: 4.1 % -> 0.33 %)
    EXPECT_LT(e1.max, 0.85 * e0.max);
    EXPECT_LT(e1.rms, 0.7 * e0.rms);
    EXPECT_LT(nested_volume_error(fit), 0.2 * nested_volume_error(cut));
}

TEST(InterfaceFit, LeavesAPlaneWhereTheCutPutIt) {
    // chords of a plane are the plane: the fit's residuals vanish
    SampledScene s;
    s.grid = cube_grid(1.0, 16);
    s.volumes.push_back(sample(s.grid, "slab", [](const Vec3& p) { return p.z - 0.123; }, {{-inf, 0.0, mat(0)}}));
    const TetModel cut = mesh_lattice(s, table({"below"}), with_fit(false));
    const TetModel fit = mesh_lattice(s, table({"below"}), with_fit(true));
    ASSERT_EQ(fit.tets, cut.tets);
    for (std::size_t v = 0; v < cut.positions.size(); ++v) EXPECT_NEAR(length(fit.positions[v] - cut.positions[v]), 0, 1e-9);
}

TEST(InterfaceFit, KeepsProceduralBoundariesAndJunctions) {
    // a ball split by the procedural plane x = 0.137: the plane is no level
    // of the field, and the vertices on both the plane and the sphere lie on
    // a junction curve; both stay where the cut put them, and the sphere's
    // other vertices move
    const SampledScene s = ball_halved_by_plane(20);
    const MaterialTable mt = table({"left", "right"});
    const TetModel cut = mesh_lattice(s, mt, with_fit(false));
    const TetModel fit = mesh_lattice(s, mt, with_fit(true));
    ASSERT_EQ(fit.tets, cut.tets);
    EXPECT_EQ(conformity_problems(fit), "");
    const auto labels = interfaces_at_vertices(cut);
    const std::pair<int, int> plane{0, 1};
    std::size_t on_plane = 0, on_sphere = 0, sphere_moved = 0;
    for (std::size_t v = 0; v < cut.positions.size(); ++v) {
        if (labels[v].count(plane)) {
            ++on_plane;
            EXPECT_EQ(fit.positions[v], cut.positions[v]) << "vertex " << v << " on the procedural plane moved";
            EXPECT_NEAR(fit.positions[v].x, 0.137, 1e-4);
        } else if (!labels[v].empty()) {
            ++on_sphere;
            sphere_moved += !(fit.positions[v] == cut.positions[v]);
        }
    }
    EXPECT_GT(on_plane, 50u);
    EXPECT_GT(sphere_moved, on_sphere / 2);
}

TEST(InterfaceFit, IsTheSameForAnyThreadCount) {
    const SampledScene s = nested_precedence(20);
    const MaterialTable mt = table({"crust", "mantle", "core"});
    TetModel one;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = mesh_lattice(s, mt, with_fit(true));
    }
    const TetModel all = mesh_lattice(s, mt, with_fit(true));
    ASSERT_EQ(one.tets, all.tets);
    ASSERT_EQ(one.positions.size(), all.positions.size());
    for (std::size_t v = 0; v < one.positions.size(); ++v) ASSERT_EQ(one.positions[v], all.positions[v]) << v;
    // and precedence's interfaces (each volume's own level 0) are fitted too
    EXPECT_LT(nested_volume_error(all), 0.5 * nested_volume_error(mesh_lattice(s, mt, with_fit(false))));
}

// The boundary triangles' shading normals are the fitted surface's: each
// corner's normal lies within the 60-degree crease bound of its face as the
// model stands (the outer sphere has no crease, so none is split), and the
// normals are what update_render_data() gives for the final positions
// (before session 15 they were the cut's, computed before the fit moved
// the outer boundary's vertices).
TEST(InterfaceFit, TheBoundarysNormalsAreTheFittedSurfaces) {
    const TetModel m = mesh_lattice(nested_layers(16), table({"crust", "mantle", "core"}), with_fit(true));
    ASSERT_FALSE(m.boundary.empty());
    TetModel fresh = m;
    fresh.update_render_data();
    std::size_t differ = 0;
    for (std::size_t i = 0; i < m.boundary.size(); ++i) {
        const BoundaryTriangle& b = m.boundary[i];
        const Vec3 &p0 = m.positions[b.v[0]], &p1 = m.positions[b.v[1]], &p2 = m.positions[b.v[2]];
        const Vec3 face = normalize(cross(p1 - p0, p2 - p0));
        for (int k = 0; k < 3; ++k) {
            const Vec3 n{b.normal[k][0], b.normal[k][1], b.normal[k][2]};
            EXPECT_GT(dot(n, face), 0.5) << "triangle " << i << " corner " << k;
            for (int c = 0; c < 3; ++c) differ += b.normal[k][c] != fresh.boundary[i].normal[k][c];
        }
    }
    EXPECT_EQ(differ, 0u);
}

}  // namespace
}  // namespace strata::test
