// Mesh signed distance (MeshField) against independent references: a brute
// force point-triangle distance (projection + segment distances, not the
// Voronoi walk used by the code) with a ray-parity inside test, and the
// analytic distance to a sphere.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "runtime/errors.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "support/test_support.h"

namespace strata {
namespace {

double segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
    Vec3 ab = b - a;
    double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
    return length(p - (a + ab * t));
}

// Distance to a triangle: to its plane if the projection falls inside
// (barycentric test), else to the nearest of its three edges.
double triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    Vec3 n = cross(b - a, c - a);
    double nn = dot(n, n);
    if (nn > 0) {
        Vec3 q = p - n * (dot(p - a, n) / nn);
        double u = dot(cross(c - b, q - b), n) / nn;
        double v = dot(cross(a - c, q - c), n) / nn;
        double w = 1 - u - v;
        if (u >= 0 && v >= 0 && w >= 0) return length(p - q);
    }
    return std::min({segment_distance(p, a, b), segment_distance(p, b, c), segment_distance(p, c, a)});
}

double brute_distance(const TriangleMesh& m, const Vec3& p) {
    double best = 1e300;
    for (const auto& t : m.triangles)
        best = std::min(best, triangle_distance(p, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]));
    return best;
}

// Ray parity along a fixed, irrational-looking direction (Moller-Trumbore).
bool brute_inside(const TriangleMesh& m, const Vec3& p) {
    const Vec3 dir = normalize(Vec3{0.5773, 0.6123, 0.5407});
    int hits = 0;
    for (const auto& t : m.triangles) {
        const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
        Vec3 e1 = b - a, e2 = c - a, pv = cross(dir, e2);
        double det = dot(e1, pv);
        if (std::fabs(det) < 1e-300) continue;
        Vec3 tv = p - a;
        double u = dot(tv, pv) / det;
        if (u < 0 || u > 1) continue;
        Vec3 qv = cross(tv, e1);
        double v = dot(dir, qv) / det;
        if (v < 0 || u + v > 1) continue;
        if (dot(e2, qv) / det > 0) ++hits;
    }
    return hits % 2 == 1;
}

double brute_signed(const TriangleMesh& m, const Vec3& p) {
    double d = brute_distance(m, p);
    return brute_inside(m, p) ? -d : d;
}

std::vector<std::string>& warnings() {
    static std::vector<std::string> w;
    return w;
}
void record_warning(const std::string& s) { warnings().push_back(s); }

Grid grid_around(const Box& b, int cells, double margin_cells) {
    Grid g = Grid::covering(b, cells);
    return Grid::covering(b.grown(margin_cells * g.h), cells);
}

TEST(MeshSdf, TetrahedronAndCubeEvalMatchAnalyticDistances) {
    TriangleMesh tet;
    tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    auto f = make_mesh_field(tet, "tet");
    EXPECT_FALSE(f->uses_winding_numbers());
    EXPECT_NEAR(f->eval({0.1, 0.1, 0.1}), -0.1, 1e-12);
    EXPECT_NEAR(f->eval({-1, 0.2, 0.2}), 1.0, 1e-12);
    EXPECT_NEAR(f->eval({-1, -1, -1}), std::sqrt(3.0), 1e-12);           // nearest: vertex 0
    EXPECT_NEAR(f->eval({0.5, -1, -1}), std::sqrt(2.0), 1e-12);          // nearest: edge 0-1
    EXPECT_NEAR(f->eval({1, 1, 1}), (3 - 1) / std::sqrt(3.0), 1e-12);    // slanted face

    // Inward-oriented input is flipped (with a warning) rather than turned inside out.
    warnings().clear();
    set_warning_sink(record_warning);
    TriangleMesh inv = tet;
    inv.flip_orientation();
    auto g = make_mesh_field(inv, "inverted.obj");
    set_warning_sink(nullptr);
    EXPECT_NEAR(g->eval({0.1, 0.1, 0.1}), -0.1, 1e-12);
    ASSERT_EQ(warnings().size(), 1u);
    EXPECT_EQ(warnings()[0], "inverted.obj: the surface is oriented inward (negative volume); flipping it");
}

TEST(MeshSdf, SampledCubeMatchesAnalyticBoxDistance) {
    TriangleMesh cube;
    cube.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const int Q[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (auto& q : Q) {
        cube.triangles.push_back({q[0], q[1], q[2]});
        cube.triangles.push_back({q[0], q[2], q[3]});
    }
    auto f = make_mesh_field(cube, "cube");
    Grid g;
    g.nx = g.ny = g.nz = 25;
    g.h = 0.1;
    g.origin = {-0.7, -0.7, -0.7};
    std::vector<float> v;
    f->sample(g, 1e30, v);
    double worst_band = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                Vec3 p = g.point(i, j, k);
                Vec3 q = p - Vec3{0.5, 0.5, 0.5};
                Vec3 d{std::fabs(q.x) - 0.5, std::fabs(q.y) - 0.5, std::fabs(q.z) - 0.5};
                double outside = length(cwise_max(d, Vec3{0, 0, 0}));
                double inside = std::min(std::max({d.x, d.y, d.z}), 0.0);
                double exact = outside + inside;
                double got = v[g.index(i, j, k)];
                if (std::fabs(exact) <= 3 * g.h) {
                    worst_band = std::max(worst_band, std::fabs(got - exact));
                } else {
                    EXPECT_LE(std::fabs(got - exact), g.h) << "at " << p.x << " " << p.y << " " << p.z;
                }
                if (std::fabs(exact) > 1e-9) {
                    EXPECT_EQ(got < 0, exact < 0);
                }
            }
    EXPECT_LE(worst_band, 1e-6);
}

// At 36 cells the armadillo's triangles are far smaller than a cell and
// sample() rasterises patches of several; at 64, about one; at 128, one:
// every way must give the exact distance within the 3-cell band.
class MeshSdfArmadillo : public ::testing::TestWithParam<int> {};

TEST_P(MeshSdfArmadillo, AgainstBruteForce) {
    STRATA_SKIP_WITHOUT(path, "meshes/armadillo.obj");
    TriangleMesh mesh = read_mesh(path.string());
    auto f = make_mesh_field(mesh, path.string());
    EXPECT_FALSE(f->uses_winding_numbers());
    Grid g = grid_around(mesh.bounds(), GetParam(), 6);
    std::vector<float> v;
    f->sample(g, 1e30, v);
    ASSERT_EQ(v.size(), g.size());

    std::mt19937 rng(12345);
    std::uniform_int_distribution<std::size_t> pick(0, g.size() - 1);
    // Half the samples near the surface (where the band lives), half anywhere.
    int in_band = 0, beyond = 0;
    double worst_band = 0, worst_beyond = 0;
    for (int tries = 0; in_band < 200 || beyond < 200; ++tries) {
        ASSERT_LT(tries, 2000000);
        std::size_t idx = pick(rng);
        bool near = std::fabs(v[idx]) <= 3 * g.h;
        if ((near && in_band >= 200) || (!near && beyond >= 200)) continue;
        int i = static_cast<int>(idx % g.nx), j = static_cast<int>((idx / g.nx) % g.ny),
            k = static_cast<int>(idx / (static_cast<std::size_t>(g.nx) * g.ny));
        Vec3 p = g.point(i, j, k);
        double ref = brute_signed(mesh, p);
        double err = std::fabs(v[idx] - ref);
        if (std::fabs(ref) <= 3 * g.h) {
            ++in_band;
            worst_band = std::max(worst_band, err);
        } else {
            ++beyond;
            worst_beyond = std::max(worst_beyond, err);
        }
        if (tries % 7 == 0) {
            EXPECT_NEAR(f->eval(p), ref, 1e-9);
        }
    }
    // (float samples of distances about 0.1: a few ulps)
    EXPECT_LE(worst_band, 1e-6);
    EXPECT_LE(worst_beyond, 1.0 * g.h);
    RecordProperty("worst_band_over_h", std::to_string(worst_band / g.h));
    RecordProperty("worst_beyond_over_h", std::to_string(worst_beyond / g.h));
}

INSTANTIATE_TEST_SUITE_P(Cells, MeshSdfArmadillo, ::testing::Values(36, 64, 128));

TEST(MeshSdf, SphereMatchesAnalyticWithinChordError) {
    STRATA_SKIP_WITHOUT(path, "meshes/sphere.obj");
    TriangleMesh mesh = read_mesh(path.string());
    // Chord error: how far the flat facets sag inside the unit sphere.
    double sag = 0;
    for (const auto& t : mesh.triangles) {
        const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        Vec3 n = normalize(cross(b - a, c - a));
        sag = std::max(sag, 1 - std::fabs(dot(a, n)));
    }
    for (const auto& p : mesh.vertices) ASSERT_NEAR(length(p), 1.0, 1e-4);
    ASSERT_LT(sag, 0.05);
    auto f = make_mesh_field(mesh, path.string());
    Grid g;
    g.nx = g.ny = g.nz = 41;
    g.h = 0.075;
    g.origin = {-1.5, -1.5, -1.5};
    std::vector<float> v;
    f->sample(g, 1e30, v);
    double worst_band = 0, worst_beyond = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                Vec3 p = g.point(i, j, k);
                double exact = length(p) - 1;
                // The mesh lies between radius 1 - sag and 1; beyond the
                // exact band fast marching adds its own error.
                double err = std::max(0.0, std::fabs(v[g.index(i, j, k)] - exact) - sag);
                if (std::fabs(exact) <= 3 * g.h - sag) worst_band = std::max(worst_band, err);
                else worst_beyond = std::max(worst_beyond, err);
            }
    EXPECT_LE(worst_band, 1e-5);
    // The centre, where the fronts from all sides meet, is fast marching's
    // worst case (about one cell); allow a little more than that.
    EXPECT_LE(worst_beyond, 1.25 * g.h);
    RecordProperty("worst_beyond_over_h", std::to_string(worst_beyond / g.h));
}

TEST(MeshSdf, SamplingIsIndependentOfThreadCount) {
    STRATA_SKIP_WITHOUT(path, "meshes/bunny_closed.off");
    auto f = make_mesh_field(path.string());
    Grid g = grid_around(f->bounds(), 40, 4);
    std::vector<float> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        f->sample(g, 1e30, one);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        f->sample(g, 1e30, two);
    }
    EXPECT_TRUE(one == two);

    // The winding-number path too: a sphere with a hole.
    STRATA_SKIP_WITHOUT(sphere, "meshes/sphere.obj");
    TriangleMesh open = read_mesh(sphere.string());
    open.triangles.resize(open.triangles.size() - 40);
    MeshFieldOptions quiet;
    quiet.warn = false;
    auto w = make_mesh_field(open, "open", quiet);
    ASSERT_TRUE(w->uses_winding_numbers());
    Grid gs = grid_around(w->bounds(), 40, 4);
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        w->sample(gs, 1e30, one);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        w->sample(gs, 1e30, two);
    }
    EXPECT_TRUE(one == two);
}

TEST(MeshSdf, LimitedBandClampsBeyond) {
    STRATA_SKIP_WITHOUT(path, "meshes/bunny_closed.off");
    auto f = make_mesh_field(path.string());
    Grid g = grid_around(f->bounds(), 40, 8);
    std::vector<float> full, limited;
    f->sample(g, 1e30, full);
    // 2h: inside the exact band (signs only beyond); 5h: fast marching to the limit.
    for (double band : {2 * g.h, 5 * g.h}) {
        f->sample(g, band, limited);
        for (std::size_t i = 0; i < g.size(); ++i) {
            if (std::fabs(full[i]) <= band) {
                ASSERT_EQ(full[i], limited[i]) << band / g.h;
            } else {
                ASSERT_GE(std::fabs(limited[i]), band * (1 - 1e-6)) << band / g.h;
                ASSERT_EQ(full[i] < 0, limited[i] < 0) << band / g.h;
            }
        }
    }
}

TEST(MeshSdf, MissingAndEmptyMeshesAreErrors) {
    try {
        make_mesh_field("/no/such/candy.obj");
        FAIL() << "no error";
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::MissingInput);
        EXPECT_NE(std::string(e.what()).find("/no/such/candy.obj"), std::string::npos);
    }
    try {
        make_mesh_field(TriangleMesh{}, "empty.obj");
        FAIL() << "no error";
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(std::string(e.what()), "empty.obj: the mesh has no triangles (empty mesh)");
    }
}

}  // namespace
}  // namespace strata
