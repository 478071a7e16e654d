// Convex hulls (CGAL) checked against hand-known hulls and containment,
// and the OpenVDB level-set export read back through OpenVDB.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "runtime/convex_hull.h"
#include "runtime/errors.h"
#include "runtime/field_export.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "support/test_support.h"

namespace strata {
namespace {

TEST(ConvexHull, CubeCornersWithInteriorPoints) {
    std::vector<Vec3> pts;
    for (int c = 0; c < 8; ++c) pts.push_back({double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1)});
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    for (int i = 0; i < 100; ++i) pts.push_back({u(rng), u(rng), u(rng)});
    TriangleMesh hull = convex_hull(pts);
    EXPECT_EQ(hull.num_vertices(), 8u);
    EXPECT_EQ(hull.num_triangles(), 12u);
    EXPECT_NEAR(hull.signed_volume(), 1.0, 1e-12);
    EXPECT_TRUE(analyze_defects(hull).closed_manifold());
}

// convex_hull_3 orders its output by CGAL's process-wide random sequence,
// so a hull used to come out in a different order whenever other CGAL work
// ran first (the bronze cat's model differed from run to run). The output
// is canonical: the same mesh, vertex for vertex, for any order of the
// points, and still closed, outward and exact.
TEST(ConvexHull, TheSameMeshForAnyOrderOfThePoints) {
    std::mt19937 rng(7);
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<Vec3> pts;
    for (int i = 0; i < 400; ++i) {
        Vec3 p{g(rng), g(rng), g(rng)};
        pts.push_back(p * (1.0 / length(p)) * (i % 3 == 0 ? 0.8 : 1.0));  // on and inside a unit sphere
    }
    const TriangleMesh first = convex_hull(pts);
    EXPECT_TRUE(analyze_defects(first).closed_manifold());
    EXPECT_GT(first.signed_volume(), 0.0);
    for (int round = 0; round < 4; ++round) {
        std::shuffle(pts.begin(), pts.end(), rng);
        const TriangleMesh again = convex_hull(pts);
        ASSERT_EQ(again.vertices.size(), first.vertices.size());
        for (std::size_t i = 0; i < first.vertices.size(); ++i) EXPECT_EQ(again.vertices[i], first.vertices[i]) << i;
        EXPECT_EQ(again.triangles, first.triangles) << "round " << round;
    }
}

TEST(ConvexHull, DegenerateInputIsBadInput) {
    std::vector<Vec3> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.2, 0}};
    try {
        convex_hull(flat, "flat.obj");
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_EQ(std::string(e.what()), "flat.obj: the points are coplanar or collinear; their convex hull has no volume");
    }
    EXPECT_THROW(convex_hull(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), RuntimeError);
}

TEST(ConvexHull, ArmadilloHullContainsTheMesh) {
    STRATA_SKIP_WITHOUT(path, "meshes/armadillo.obj");
    TriangleMesh mesh = read_mesh(path.string());
    TriangleMesh hull = convex_hull(mesh, path.string());
    EXPECT_TRUE(analyze_defects(hull).closed_manifold());
    EXPECT_GT(hull.signed_volume(), mesh.signed_volume());
    // Every hull vertex is a mesh vertex, and every mesh vertex is inside or on the hull.
    auto f = make_mesh_field(hull, "hull");
    for (std::size_t i = 0; i < mesh.vertices.size(); i += 7) ASSERT_LE(f->eval(mesh.vertices[i]), 1e-9);
    EXPECT_EQ(hull.bounds().lo, mesh.bounds().lo);
    EXPECT_EQ(hull.bounds().hi, mesh.bounds().hi);
}

TEST(FieldExportVdb, SphereLevelSetRoundTrips) {
    auto dir = test::temp_dir("vdb_export");
    Grid g;
    g.nx = g.ny = g.nz = 21;
    g.h = 0.1;
    g.origin = {-1, -1, -1};
    std::vector<float> v(g.size());
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) v[g.index(i, j, k)] = static_cast<float>(length(g.point(i, j, k)) - 0.6);
    const std::string path = (dir / "sphere.vdb").string();
    write_field_vdb(path, g, v, 3.0, "sphere");  // half width in voxels
    std::vector<float> r = read_field_vdb(path, g, "sphere");
    const float bg = static_cast<float>(3 * g.h);
    for (std::size_t i = 0; i < g.size(); ++i) {
        if (std::fabs(v[i]) < bg) {
            ASSERT_EQ(r[i], v[i]) << i;
        } else {
            ASSERT_EQ(r[i], v[i] < 0 ? -bg : bg) << i;  // inactive: background with the right sign
        }
    }
    // Only the file itself is left (the temporary was renamed).
    int files = 0;
    for (auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1);
    try {
        write_field_vdb("/nonexistent_strata_dir/x.vdb", g, v);
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::CannotCreate);
    }
    EXPECT_THROW(read_field_vdb((dir / "missing.vdb").string(), g), RuntimeError);
}

}  // namespace
}  // namespace strata
