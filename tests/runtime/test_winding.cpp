// Generalized winding numbers: solid angles with known values, the fast
// (dipole) evaluation against the exact sum, and the inside test of open
// and self-intersecting meshes against closed references.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "runtime/errors.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/winding_number.h"
#include "support/test_support.h"

namespace strata {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<std::string>& warnings() {
    static std::vector<std::string> w;
    return w;
}
void record_warning(const std::string& s) { warnings().push_back(s); }

TEST(WindingNumber, SolidAngleOfAnOctantTriangle) {
    // The triangle (e_x, e_y, e_z) seen from the origin covers one octant: 4 pi / 8.
    EXPECT_NEAR(solid_angle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), kPi / 2, 1e-12);
    EXPECT_NEAR(solid_angle({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}), -kPi / 2, 1e-12);
    // Seen edge-on (q in the triangle's plane, outside it): zero.
    EXPECT_NEAR(solid_angle({2, 2, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 0.0, 1e-12);
}

TEST(WindingNumber, ClosedTetrahedronIsOneInsideZeroOutside) {
    TriangleMesh tet;
    tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    WindingNumber w(tet);
    EXPECT_NEAR(w({0.1, 0.2, 0.3}), 1.0, 1e-12);
    EXPECT_NEAR(w({1, 1, 1}), 0.0, 1e-12);
    EXPECT_NEAR(w({-0.5, 0.2, 0.2}), 0.0, 1e-12);
    // Fast and exact agree where the tree has to open every node.
    EXPECT_NEAR(w({0.25, 0.25, 0.25}), w.exact({0.25, 0.25, 0.25}), 1e-12);
}

TEST(WindingNumber, FastEvaluationTracksTheExactSum) {
    STRATA_SKIP_WITHOUT(path, "meshes/armadillo.obj");
    TriangleMesh mesh = read_mesh(path.string());
    WindingNumber w(mesh);
    Box b = mesh.bounds().grown(0.2);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    double worst = 0;
    for (int n = 0; n < 300; ++n) {
        Vec3 p{b.lo.x + u(rng) * b.size().x, b.lo.y + u(rng) * b.size().y, b.lo.z + u(rng) * b.size().z};
        double e = w.exact(p);
        worst = std::max(worst, std::fabs(w(p) - e));
        // Away from the surface the exact value is an integer for a closed mesh.
        EXPECT_TRUE(std::fabs(e) < 0.5 || std::fabs(e - 1) < 0.5);
    }
    EXPECT_LT(worst, 0.05);
}

// Fraction of grid points farther than 2h from both surfaces where the two
// fields agree in sign.
double sign_agreement(const std::vector<float>& a, const std::vector<float>& b, double h, std::size_t* counted) {
    std::size_t n = 0, same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::fabs(a[i]) <= 2 * h || std::fabs(b[i]) <= 2 * h) continue;
        ++n;
        if ((a[i] < 0) == (b[i] < 0)) ++same;
    }
    *counted = n;
    return n ? static_cast<double>(same) / n : 0.0;
}

TEST(WindingNumber, OpenZipperBunnyAgreesWithClosedBunny) {
    STRATA_SKIP_WITHOUT(open_path, "scans/bun_zipper.ply");
    STRATA_SKIP_WITHOUT(closed_path, "meshes/bunny_closed.off");
    warnings().clear();
    set_warning_sink(record_warning);
    auto open = make_mesh_field(open_path.string());
    set_warning_sink(nullptr);
    auto closed = make_mesh_field(closed_path.string());
    EXPECT_TRUE(open->uses_winding_numbers());
    EXPECT_FALSE(closed->uses_winding_numbers());
    ASSERT_EQ(warnings().size(), 1u);
    EXPECT_EQ(warnings()[0], open_path.string() +
                                 ": 223 boundary edges (holes); using generalized winding numbers for the inside test");

    Box box = closed->bounds();
    box.extend(open->bounds());
    Grid g = Grid::covering(box, 64);
    g = Grid::covering(box.grown(6 * g.h), 64);
    std::vector<float> a, b;
    open->sample(g, 1e30, a);
    closed->sample(g, 1e30, b);
    std::size_t n = 0;
    double agree = sign_agreement(a, b, g.h, &n);
    EXPECT_GT(n, g.size() / 2);
    EXPECT_GE(agree, 0.999) << n << " points compared";
    RecordProperty("sign_agreement", std::to_string(agree));
    std::size_t inside = 0;
    for (std::size_t i = 0; i < g.size(); ++i) inside += (a[i] < -2 * g.h && b[i] < -2 * g.h);
    EXPECT_GT(inside, 10000u);  // the comparison covers the inside, not just the air around
}

TEST(WindingNumber, PunchedSphereAgreesWithTheWholeSphere) {
    STRATA_SKIP_WITHOUT(path, "meshes/sphere.obj");
    TriangleMesh whole = read_mesh(path.string());
    // Punch a hole: remove every triangle with a vertex near the north pole.
    TriangleMesh punched = whole;
    punched.triangles.clear();
    std::size_t removed = 0;
    for (const auto& t : whole.triangles) {
        bool polar = false;
        for (int v : t) polar = polar || whole.vertices[v].y > 0.93;
        if (polar) ++removed;
        else punched.triangles.push_back(t);
    }
    ASSERT_GE(removed, 5u);
    warnings().clear();
    set_warning_sink(record_warning);
    auto open = make_mesh_field(punched, "punched.obj");
    set_warning_sink(nullptr);
    ASSERT_EQ(warnings().size(), 1u);
    EXPECT_NE(warnings()[0].find("punched.obj: "), std::string::npos);
    EXPECT_NE(warnings()[0].find("boundary edges (holes); using generalized winding numbers"), std::string::npos)
        << warnings()[0];
    auto closed = make_mesh_field(whole, "sphere.obj");
    Grid g;
    g.nx = g.ny = g.nz = 49;
    g.h = 3.0 / 48;
    g.origin = {-1.5, -1.5, -1.5};
    std::vector<float> a, b;
    open->sample(g, 1e30, a);
    closed->sample(g, 1e30, b);
    std::size_t n = 0;
    EXPECT_GE(sign_agreement(a, b, g.h, &n), 0.999);
    EXPECT_GT(n, g.size() / 2);
    // And the analytic sign straight above the hole, inside and outside.
    EXPECT_LT(open->eval({0, 0.8, 0}), 0);
    EXPECT_GT(open->eval({0, 1.2, 0}), 0);
}

// Brute-force generalized winding number: the solid angle of each triangle
// by L'Huilier's theorem on the spherical triangle its corners project to.
double brute_winding(const TriangleMesh& m, const Vec3& q) {
    double sum = 0;
    for (const auto& t : m.triangles) {
        Vec3 a = normalize(m.vertices[t[0]] - q), b = normalize(m.vertices[t[1]] - q), c = normalize(m.vertices[t[2]] - q);
        auto arc = [](const Vec3& u, const Vec3& v) { return std::acos(std::clamp(dot(u, v), -1.0, 1.0)); };
        double x = arc(b, c), y = arc(c, a), z = arc(a, b), sp = 0.5 * (x + y + z);
        double e = 4 * std::atan(std::sqrt(std::max(0.0, std::tan(sp / 2) * std::tan((sp - x) / 2) *
                                                           std::tan((sp - y) / 2) * std::tan((sp - z) / 2))));
        sum += dot(a, cross(b, c)) >= 0 ? e : -e;
    }
    return sum / (4 * kPi);
}

TEST(WindingNumber, WideHoleSignsFollowTheWindingNumberEverywhere) {
    STRATA_SKIP_WITHOUT(path, "meshes/sphere.obj");
    TriangleMesh bowl = read_mesh(path.string());
    // Cut the sphere open above y = 0.3: a hole about 1.9 across, so fast
    // marching alone would carry the inside sign out through it.
    std::vector<std::array<int, 3>> kept;
    for (const auto& t : bowl.triangles) {
        bool top = false;
        for (int v : t) top = top || bowl.vertices[v].y > 0.3;
        if (!top) kept.push_back(t);
    }
    bowl.triangles = kept;
    MeshFieldOptions quiet;
    quiet.warn = false;
    auto f = make_mesh_field(bowl, "bowl.obj", quiet);
    ASSERT_TRUE(f->uses_winding_numbers());
    Grid g;
    g.nx = g.ny = g.nz = 33;
    g.h = 3.2 / 32;
    g.origin = {-1.6, -1.6, -1.6};
    std::vector<float> v;
    f->sample(g, 1e30, v);
    std::size_t checked = 0, wrong = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                float value = v[g.index(i, j, k)];
                if (std::fabs(value) <= 2 * g.h) continue;
                double w = brute_winding(bowl, g.point(i, j, k));
                if (std::fabs(std::fabs(w) - 0.5) < 0.05) continue;  // on the virtual cap
                ++checked;
                wrong += (std::fabs(w) > 0.5) != (value < 0);
            }
    EXPECT_GT(checked, g.size() / 2);
    EXPECT_EQ(wrong, 0u) << "of " << checked;
}

TEST(WindingNumber, SelfIntersectingHumanGetsASaneSign) {
    STRATA_SKIP_WITHOUT(path, "meshes/human_man.obj");
    warnings().clear();
    set_warning_sink(record_warning);
    auto f = make_mesh_field(path.string());
    set_warning_sink(nullptr);
    EXPECT_TRUE(f->uses_winding_numbers());
    ASSERT_EQ(warnings().size(), 1u);
    EXPECT_NE(warnings()[0].find("self-intersecting triangle pairs; using generalized winding numbers"),
              std::string::npos)
        << warnings()[0];
    EXPECT_GT(f->defects().self_intersecting_pairs, 0u);

    Box b = f->bounds();
    // The torso: on the body's vertical axis, at chest height, between front and back.
    Vec3 chest{0.5 * (b.lo.x + b.hi.x), b.lo.y + 0.7 * (b.hi.y - b.lo.y), 0.5 * (b.lo.z + b.hi.z)};
    EXPECT_LT(f->eval(chest), 0);
    Grid g = Grid::covering(b, 48);
    g = Grid::covering(b.grown(5 * g.h), 48);
    std::vector<float> v;
    f->sample(g, 1e30, v);
    // Grid corners are far outside.
    for (int k : {0, g.nz - 1})
        for (int j : {0, g.ny - 1})
            for (int i : {0, g.nx - 1}) EXPECT_GT(v[g.index(i, j, k)], 4 * g.h);
    // The sampled field agrees with the point evaluation at the chest vertex.
    int ci = static_cast<int>(std::lround((chest.x - g.origin.x) / g.h));
    int cj = static_cast<int>(std::lround((chest.y - g.origin.y) / g.h));
    int ck = static_cast<int>(std::lround((chest.z - g.origin.z) / g.h));
    EXPECT_LT(v[g.index(ci, cj, ck)], 0);
    // Everything outside the body box is outside.
    std::size_t wrong = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                if (!b.contains(g.point(i, j, k)) && v[g.index(i, j, k)] < 0) ++wrong;
    EXPECT_EQ(wrong, 0u);
}

}  // namespace
}  // namespace strata
