// Lattice mesher: conformity, analytic volumes and convergence, precedence,
// thin layers, procedural subdivision, determinism across thread counts.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>
#include <set>

#include "runtime/errors.h"

#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/tet_cutting.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;
const double inf = INFINITY;

TEST(CutTet, EveryClassPatternGivesPositivePiecesFillingTheTet) {
    // All 81 class patterns, all 24 vertex-id orders, random crossing
    // positions (planar or not): pieces must be positive and sum to the tet.
    const Vec3 P[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0.02, 0.98);
    int perms[24][4], np = 0;
    int p[4] = {0, 1, 2, 3};
    do std::copy(p, p + 4, perms[np++]);
    while (std::next_permutation(p, p + 4));
    for (int code = 0; code < 81; ++code) {
        int8_t s[4];
        for (int i = 0, c = code; i < 4; ++i, c /= 3) s[i] = static_cast<int8_t>(c % 3 - 1);
        for (int pi = 0; pi < 24; ++pi)
            for (int trial = 0; trial < 20; ++trial) {
                // global ids: a permutation of 0..3 for the corners, crossings 10+
                Tet t{perms[pi][0], perms[pi][1], perms[pi][2], perms[pi][3]};
                std::vector<Vec3> pos(32);
                for (int i = 0; i < 4; ++i) pos[t[i]] = P[i];
                std::map<std::pair<int, int>, int> xid;
                int next = 10;
                auto cross = [&](int32_t a, int32_t b) {
                    auto key = std::minmax(a, b);
                    auto it = xid.find(key);
                    if (it != xid.end()) return it->second;
                    double u = U(rng);
                    pos[next] = pos[a] + (pos[b] - pos[a]) * u;
                    return xid[key] = next++;
                };
                double total = 0;
                bool ok = true;
                detail::cut_tet(t, s, cross, [&](const Tet& q) {
                    double v = signed_volume(pos[q[0]], pos[q[1]], pos[q[2]], pos[q[3]]);
                    if (!(v > 0)) ok = false;
                    total += v;
                });
                ASSERT_TRUE(ok) << "pattern " << code << " perm " << pi;
                ASSERT_NEAR(total, 1.0 / 6.0, 1e-12);
            }
    }
}

TEST(LatticeMesher, FullBoxIsFiveTetsPerCell) {
    SampledScene s;
    s.grid = cube_grid(1.0, 6);
    s.volumes.push_back(sample(s.grid, "all", [](const Vec3&) { return -1.0; }, {{-inf, 0, mat(0)}}));
    LatticeOptions o = quiet_lattice();
    o.kind = LatticeKind::Five;
    TetModel m = mesh_lattice(s, table({"stone"}), o);
    EXPECT_EQ(m.num_tets(), 5 * 6 * 6 * 6);
    EXPECT_EQ(m.num_vertices(), 7 * 7 * 7);
    EXPECT_NEAR(material_volumes(m)[0], 8.0, 1e-12);
    EXPECT_EQ(conformity_problems(m), "");
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    EXPECT_EQ(m.boundary.size(), 6u * 6 * 6 * 2);
}

TEST(LatticeMesher, NestedLayersConformAndMatchAnalyticVolumes) {
    TetModel m = mesh_lattice(nested_layers(40), table({"crust", "mantle", "core"}), quiet_lattice());
    EXPECT_EQ(conformity_problems(m), "");
    ModelCheck c = check_model(m);
    EXPECT_TRUE(c.conforming()) << c.summary();
    auto v = material_volumes(m);
    const double want[3] = {ball_volume(1) - ball_volume(0.8), ball_volume(0.8) - ball_volume(0.5), ball_volume(0.5)};
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[i] / want[i], 1.0, 0.01) << "material " << i;
    // every material interface is a closed surface here (nested spheres)
    for (int mi = 0; mi < 3; ++mi)
        EXPECT_EQ(conformity_problems(m, [&](int t) { return m.tet_material[t] == mi; }), "") << "material " << mi;
}

TEST(LatticeMesher, VolumesWithinHalfPercentAndConvergeQuadratically) {
    // The interfaces as cut converge as h^2; fitted to their levels
    // (the default, interface_fit.h) they are closer still at each step.
    const double want[3] = {ball_volume(1) - ball_volume(0.8), ball_volume(0.8) - ball_volume(0.5), ball_volume(0.5)};
    const int res[3] = {16, 32, 64};
    double err[3][3], fitted[3][3];
    LatticeOptions cut = quiet_lattice();
    cut.fit_interfaces = false;
    for (int r = 0; r < 3; ++r) {
        auto v = material_volumes(mesh_lattice(nested_layers(res[r]), table({"a", "b", "c"}), cut));
        auto f = material_volumes(mesh_lattice(nested_layers(res[r]), table({"a", "b", "c"}), quiet_lattice()));
        for (int i = 0; i < 3; ++i) err[r][i] = std::abs(v[i] - want[i]) / want[i], fitted[r][i] = std::abs(f[i] - want[i]) / want[i];
    }
    for (int i = 0; i < 3; ++i) {
        for (int r = 0; r < 3; ++r) EXPECT_LT(fitted[r][i], err[r][i]) << "material " << i << " resolution " << res[r];
        EXPECT_LT(fitted[2][i], 0.005) << "material " << i;
        EXPECT_LT(err[2][i], 0.005) << "material " << i;
        // halving h divides the error by about four: allow 2.5 .. 7
        for (int r = 0; r < 2; ++r) {
            double ratio = err[r][i] / err[r + 1][i];
            EXPECT_GT(ratio, 2.5) << "material " << i << " resolutions " << res[r] << "->" << res[r + 1];
            EXPECT_LT(ratio, 7.0) << "material " << i << " resolutions " << res[r] << "->" << res[r + 1];
        }
    }
}

TEST(LatticeMesher, PrecedenceOfNestedSpheresMatchesLayers) {
    TetModel m = mesh_lattice(nested_precedence(40), table({"crust", "mantle", "core"}), quiet_lattice());
    EXPECT_EQ(conformity_problems(m), "");
    EXPECT_TRUE(check_model(m).conforming());
    auto v = material_volumes(m);
    const double want[3] = {ball_volume(1) - ball_volume(0.8), ball_volume(0.8) - ball_volume(0.5), ball_volume(0.5)};
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[i] / want[i], 1.0, 0.01) << "material " << i;
}

double lens_volume(double r1, double r2, double d) {
    // volume of the intersection of two balls (radii r1, r2, centres d apart)
    return M_PI * std::pow(r1 + r2 - d, 2) * (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1) /
           (12 * d);
}

TEST(LatticeMesher, PrecedenceLensOfTwoSpheres) {
    for (bool skip : {true, false}) {
        SampledScene s;
        s.grid = cube_grid(1.2, 48);
        s.volumes.push_back(sample(s.grid, "left", sphere({-0.3, 0, 0}, 0.7), {{-inf, 0.0, mat(0)}}));
        s.volumes.push_back(sample(s.grid, "right", sphere({0.35, 0.05, 0}, 0.6), {{-inf, 0.0, mat(1)}}));
        LatticeOptions o = quiet_lattice();
        o.skip_claimed = skip;
        TetModel m = mesh_lattice(s, table({"left", "right"}), o);
        EXPECT_EQ(conformity_problems(m), "") << "skip_claimed " << skip;
        auto v = material_volumes(m);
        double d = length(Vec3{0.65, 0.05, 0});
        double lens = lens_volume(0.7, 0.6, d);
        EXPECT_NEAR(v[0] / ball_volume(0.7), 1.0, 0.01);
        EXPECT_NEAR(v[1] / (ball_volume(0.6) - lens), 1.0, 0.01) << "skip_claimed " << skip;
    }
}

TEST(LatticeMesher, SkippingClaimedRegionsSavesTets) {
    SampledScene s;
    s.grid = cube_grid(1.2, 32);
    s.volumes.push_back(sample(s.grid, "big", sphere({0, 0, 0}, 1.0), {{-inf, 0.0, mat(0)}}));
    s.volumes.push_back(sample(s.grid, "inner", sphere({0.2, 0, 0}, 0.5), {{-inf, 0.0, mat(1)}}));  // hidden
    LatticeOptions o = quiet_lattice();
    TetModel a = mesh_lattice(s, table({"a", "b"}), o);
    o.skip_claimed = false;
    TetModel b = mesh_lattice(s, table({"a", "b"}), o);
    EXPECT_EQ(conformity_problems(a), "");
    EXPECT_EQ(conformity_problems(b), "");
    EXPECT_LT(a.num_tets(), b.num_tets());
    EXPECT_NEAR(material_volumes(a)[0], material_volumes(b)[0], 1e-9);
    EXPECT_EQ(material_volumes(a)[1], 0.0);
}

class ThinLayer : public ::testing::TestWithParam<double> {};

TEST_P(ThinLayer, IsPresentAndClosed) {
    // with any snapping (even half a cell, capped by the layer thickness)
    const int cells = 40;
    SampledScene s;
    s.grid = cube_grid(1.0, cells);
    const double h = s.grid.h, t = 0.3 * h, r = 0.8;
    s.volumes.push_back(sample(s.grid, "ball", sphere({0.013, -0.007, 0.003}, r),
                               {{-inf, -t, mat(1)}, {-t, 0.0, mat(0)}}));
    LatticeOptions o = quiet_lattice();
    o.snap = GetParam();
    TetModel m = mesh_lattice(s, table({"skin", "flesh"}), o);
    EXPECT_EQ(conformity_problems(m), "");
    // the skin's own boundary is a closed 2-manifold: a shell with no holes
    EXPECT_EQ(conformity_problems(m, [&](int k) { return m.tet_material[k] == 0; }), "");
    SurfaceMesh skin = m.material_boundary(0);
    double want_area = 4 * M_PI * (r * r + (r - t) * (r - t));
    EXPECT_NEAR(skin.area() / want_area, 1.0, 0.02);
    double want_vol = ball_volume(r) - ball_volume(r - t);
    EXPECT_NEAR(material_volumes(m)[0] / want_vol, 1.0, 0.03);
    // two components: Euler characteristic of two spheres = 4
    std::set<std::pair<int, int>> edges;
    for (auto& tri : skin.triangles)
        for (int e = 0; e < 3; ++e) edges.insert(std::minmax(tri[e], tri[(e + 1) % 3]));
    long chi = static_cast<long>(skin.positions.size()) - static_cast<long>(edges.size()) +
               static_cast<long>(skin.triangles.size());
    EXPECT_EQ(chi, 4);
}

INSTANTIATE_TEST_SUITE_P(Snap, ThinLayer, ::testing::Values(1e-3, 0.5));

TEST(LatticeMesher, ExteriorLayersAndNothingRanges) {
    // a ball of 0 with an exterior coat of 1 (0..0.2) and a 'nothing' gap
    // inside (-0.3..-0.1): hollow shell.
    SampledScene s;
    s.grid = cube_grid(1.3, 40);
    Substance none;
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 0.9),
                               {{-inf, -0.3, mat(0)}, {-0.3, -0.1, none}, {-0.1, 0.0, mat(0)}, {0.0, 0.2, mat(1)}}));
    TetModel m = mesh_lattice(s, table({"a", "b"}), quiet_lattice());
    EXPECT_EQ(conformity_problems(m), "");
    auto v = material_volumes(m);
    EXPECT_NEAR(v[0] / (ball_volume(0.6) + ball_volume(0.9) - ball_volume(0.8)), 1.0, 0.01);
    EXPECT_NEAR(v[1] / (ball_volume(1.1) - ball_volume(0.9)), 1.0, 0.01);
}

TEST(LatticeMesher, ProceduralBoundariesFollowTheFunction) {
    // material by a plane x = 0.137 inside a ball: with bisection on edges the
    // interface is the plane, so volumes match the spherical caps closely,
    // far better than a staircase at this resolution would.
    TetModel m = mesh_lattice(ball_halved_by_plane(24), table({"left", "right"}), quiet_lattice());
    EXPECT_EQ(conformity_problems(m), "");
    auto v = material_volumes(m);
    double total = v[0] + v[1];
    // cap of height hc = r - a: pi hc^2 (3r - hc) / 3
    double r = 0.8, hc = r - 0.137, cap = M_PI * hc * hc * (3 * r - hc) / 3;
    double frac = cap / ball_volume(r);
    EXPECT_NEAR(v[1] / total, frac, 0.002);
    // the interface lies on the plane: every interface vertex has x ~ 0.137
    for (auto& srf : m.interface_surfaces()) {
        if (srf.b != 1 || srf.a != 0) continue;
        for (auto& p : srf.mesh.positions) EXPECT_NEAR(p.x, 0.137, 1e-4);
    }
}

TEST(LatticeMesher, ProceduralThreeMaterialsConform) {
    SampledScene s;
    s.grid = cube_grid(1.0, 20);
    Substance proc;
    proc.procedural = [](const Vec3& p) {
        double a = std::atan2(p.y, p.x) + 0.1 * std::sin(7 * p.z);
        return a < -1.0 ? 0 : (a < 1.2 ? 1 : 2);
    };
    Substance sol = mat(3);
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 0.8), {{-inf, -0.2, proc}, {-0.2, 0.0, sol}}));
    TetModel m = mesh_lattice(s, table({"a", "b", "c", "shell"}), quiet_lattice());
    EXPECT_EQ(conformity_problems(m), "");
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    auto v = material_volumes(m);
    for (int i = 0; i < 4; ++i) EXPECT_GT(v[i], 0.0);
    EXPECT_NEAR((v[0] + v[1] + v[2]) / ball_volume(0.6), 1.0, 0.02);
}

TEST(LatticeMesher, SameOutputForAnyThreadCount) {
    auto run = [](int threads) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        SampledScene s = nested_precedence(30);
        Substance proc;
        proc.procedural = [](const Vec3& p) { return p.z > 0.05 * std::sin(9 * p.x) ? 1 : 2; };
        s.volumes[0].ranges[0].substance = proc;
        return mesh_lattice(s, table({"a", "b", "c"}), quiet_lattice());
    };
    TetModel a = run(1), b = run(2);
    ASSERT_EQ(a.num_tets(), b.num_tets());
    ASSERT_EQ(a.num_vertices(), b.num_vertices());
    EXPECT_TRUE(a.tets == b.tets);
    EXPECT_TRUE(a.positions == b.positions);
    EXPECT_TRUE(a.tet_material == b.tet_material);
    EXPECT_TRUE(a.neighbors == b.neighbors);
}

TEST(LatticeMesher, EmptySceneAndMismatchedSamples) {
    SampledScene s;
    s.grid = cube_grid(1.0, 4);
    EXPECT_EQ(mesh_lattice(s, table({"a"}), quiet_lattice()).num_tets(), 0);
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 0.5), {{-inf, 0.0, mat(0)}}));
    s.volumes[0].values.pop_back();
    try {
        mesh_lattice(s, table({"a"}), quiet_lattice());
        FAIL() << "expected an error";
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_NE(std::string(e.what()).find("'ball'"), std::string::npos);
    }
}


TEST(LatticeMesher, InfiniteFarFieldSamplesStillGiveAProperMesh) {
    // samplers may leave +-inf beyond their narrow band
    SampledScene s;
    s.grid = cube_grid(1.0, 20);
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 0.6), {{-inf, 0.0, mat(0)}, {0.0, 0.1, mat(1)}}));
    for (float& v : s.volumes[0].values)
        if (v > 0.04f) v = INFINITY;
        else if (v < -0.2f) v = -INFINITY;
    TetModel m = mesh_lattice(s, table({"in", "coat"}), quiet_lattice());
    EXPECT_EQ(conformity_problems(m), "");
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    for (const Vec3& p : m.positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
}

}  // namespace
}  // namespace strata
