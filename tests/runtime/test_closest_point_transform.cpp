// Closest-point propagation against closed-form distances: spheres whose
// band vertices know their exact nearest sphere point, so the propagated
// distance can be compared with |p - c| - r everywhere.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "runtime/closest_point_transform.h"
#include "runtime/grid.h"

namespace strata {
namespace {

Grid cube_grid(int n, double half) {
    Grid g;
    g.nx = g.ny = g.nz = n;
    g.h = 2 * half / (n - 1);
    g.origin = {-half, -half, -half};
    return g;
}

struct Sphere {
    Vec3 c;
    double r;
    double distance(const Vec3& p) const { return length(p - c) - r; }
    Vec3 nearest(const Vec3& p) const { return c + (p - c) * (r / length(p - c)); }
};

// The union of the spheres: band vertices within `band` of the nearest one,
// with that sphere's nearest point as their site.
struct Band {
    std::vector<float> values;
    std::vector<std::uint8_t> known;
    std::vector<std::int32_t> site;
    std::vector<SurfacePoint> points;
};

double union_distance(const std::vector<Sphere>& spheres, const Vec3& p, int* which = nullptr) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < spheres.size(); ++s) {
        double d = spheres[s].distance(p);
        if (d < best) {
            best = d;
            if (which) *which = static_cast<int>(s);
        }
    }
    return best;
}

Band make_band(const Grid& g, const std::vector<Sphere>& spheres, double band) {
    Band b;
    b.values.assign(g.size(), 0.f);
    b.known.assign(g.size(), 0);
    b.site.assign(g.size(), -1);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.point(i, j, k);
                int s = 0;
                const double d = union_distance(spheres, p, &s);
                if (std::fabs(d) > band) continue;
                const std::size_t idx = g.index(i, j, k);
                const Vec3 q = spheres[s].nearest(p) - g.origin;
                b.values[idx] = static_cast<float>(d);
                b.known[idx] = 1;
                b.site[idx] = static_cast<std::int32_t>(b.points.size());
                b.points.push_back({static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)});
            }
    return b;
}

TEST(ClosestPointTransform, SphereDistanceEverywhere) {
    const Grid g = cube_grid(49, 1.0);
    const std::vector<Sphere> spheres = {{{0.03, -0.02, 0.01}, 0.55}};
    Band b = make_band(g, spheres, 1.5 * g.h);
    std::vector<float> v = b.values;
    std::vector<std::int32_t> site = b.site;
    propagate_closest_points(g, v, b.known, site, b.points);
    double worst_outside = 0, worst_inside = 0, below = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const std::size_t idx = g.index(i, j, k);
                const Vec3 p = g.point(i, j, k);
                const double exact = spheres[0].distance(p);
                ASSERT_GE(site[idx], 0);
                if (b.known[idx]) {
                    ASSERT_EQ(v[idx], b.values[idx]);  // the band is kept
                    continue;
                }
                ASSERT_EQ(v[idx] < 0, exact < 0) << i << " " << j << " " << k;
                // The value is the distance to the site it names.
                const SurfacePoint& q = b.points[site[idx]];
                const double to_site = length(p - g.origin - Vec3{q.x, q.y, q.z});
                ASSERT_NEAR(std::fabs(v[idx]), to_site, 1e-5);
                const double err = std::fabs(v[idx] - exact);
                double& worst = exact > 0 ? worst_outside : worst_inside;
                worst = std::max(worst, err);
                // A distance to a sphere point is never below the distance to the sphere.
                below = std::max(below, std::fabs(exact) - std::fabs(v[idx]));
            }
    // The points are discrete (one per band vertex, about h apart), and a
    // vertex may end with a neighbour's point instead of its own nearest
    // one: a point a step s along the surface off costs about s^2 / (2 d) at
    // distance d, under h / 3 beyond a band of 1.5 h. Inside, the points
    // converge towards the centre, where any of them is nearly as good.
    EXPECT_LE(worst_outside, 0.35 * g.h);
    EXPECT_LE(worst_inside, 0.75 * g.h);
    EXPECT_LE(below, 1e-5);
}

TEST(ClosestPointTransform, NearerOfTwoSpheresAcrossTheMedialPlane) {
    const Grid g = cube_grid(41, 1.0);
    const std::vector<Sphere> spheres = {{{-0.45, 0.05, 0.0}, 0.3}, {{0.5, -0.03, 0.02}, 0.25}};
    Band b = make_band(g, spheres, 1.5 * g.h);
    std::vector<float> v = b.values;
    std::vector<std::int32_t> site = b.site;
    propagate_closest_points(g, v, b.known, site, b.points);
    double worst = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.point(i, j, k);
                const double exact = union_distance(spheres, p);
                if (exact > 0) worst = std::max(worst, std::fabs(v[g.index(i, j, k)] - exact));
                ASSERT_EQ(v[g.index(i, j, k)] < 0, exact < 0);
            }
    EXPECT_LE(worst, 0.35 * g.h);  // as for one sphere
}

TEST(ClosestPointTransform, IndependentOfThreadCount) {
    Grid g = cube_grid(45, 1.0);
    g.ny = 38;  // not a multiple of the brick size
    const std::vector<Sphere> spheres = {{{-0.3, 0.05, 0.1}, 0.35}, {{0.4, -0.1, 0.02}, 0.3}};
    Band b = make_band(g, spheres, 1.5 * g.h);
    std::vector<float> v1 = b.values, v2 = b.values;
    std::vector<std::int32_t> s1 = b.site, s2 = b.site;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        propagate_closest_points(g, v1, b.known, s1, b.points);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        propagate_closest_points(g, v2, b.known, s2, b.points);
    }
    EXPECT_TRUE(v1 == v2);
    EXPECT_TRUE(s1 == s2);
}

TEST(ClosestPointTransform, NoBandLeavesEverythingUnreached) {
    const Grid g = cube_grid(9, 1.0);
    std::vector<float> v(g.size(), 0.f);
    std::vector<std::uint8_t> known(g.size(), 0);
    std::vector<std::int32_t> site(g.size(), 0);
    propagate_closest_points(g, v, known, site, std::vector<SurfacePoint>{});
    for (std::size_t i = 0; i < g.size(); ++i) {
        ASSERT_EQ(v[i], std::numeric_limits<float>::infinity());
        ASSERT_EQ(site[i], -1);
    }
}

}  // namespace
}  // namespace strata
