// Fast marching against closed-form arrival times: distance from a sphere,
// uniform speed, and a speed varying along x with a plane source.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "runtime/fast_marching.h"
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

// Known band: exact signed distance to a sphere at vertices within `band`.
void sphere_band(const Grid& g, Vec3 c, double r, double band, std::vector<float>& v, std::vector<std::uint8_t>& known) {
    v.assign(g.size(), 0.f);
    known.assign(g.size(), 0);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                double d = length(g.point(i, j, k) - c) - r;
                if (std::fabs(d) <= band) {
                    v[g.index(i, j, k)] = static_cast<float>(d);
                    known[g.index(i, j, k)] = 1;
                }
            }
}

TEST(FastMarching, SphereDistanceWithinFirstOrderError) {
    Grid g = cube_grid(41, 1.0);
    const double r = 0.5;
    std::vector<float> v;
    std::vector<std::uint8_t> known;
    sphere_band(g, {0.03, -0.02, 0.01}, r, 1.01 * g.h, v, known);
    fast_march(g, v, known);
    double max_err = 0, max_err_outside = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                double exact = length(g.point(i, j, k) - Vec3{0.03, -0.02, 0.01}) - r;
                float got = v[g.index(i, j, k)];
                max_err = std::max(max_err, std::fabs(got - exact));
                if (exact > 0) max_err_outside = std::max(max_err_outside, std::fabs(got - exact));
                // Sign propagates from the band.
                if (std::fabs(exact) > g.h) {
                    ASSERT_EQ(got < 0, exact < 0) << i << " " << j << " " << k;
                }
            }
    // First order bounds the error by about h (largest near the centre, where
    // the distance has a kink); outside, where the front diverges and second
    // order applies, it is far smaller.
    EXPECT_LE(max_err, g.h) << "h = " << g.h;
    EXPECT_LE(max_err_outside, 0.1 * g.h) << "h = " << g.h;
    for (auto kn : known) ASSERT_EQ(kn, 1);
}

TEST(FastMarching, ErrorShrinksWithRefinement) {
    auto error_at = [](int n) {
        Grid g = cube_grid(n, 1.0);
        std::vector<float> v;
        std::vector<std::uint8_t> known;
        sphere_band(g, {0, 0, 0}, 0.4, 1.01 * g.h, v, known);
        fast_march(g, v, known);
        double e = 0;
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i)
                    e = std::max(e, std::fabs(v[g.index(i, j, k)] - (length(g.point(i, j, k)) - 0.4)));
        return e;
    };
    double coarse = error_at(21), fine = error_at(41);
    EXPECT_LT(fine, coarse * 0.8);
}

TEST(FastMarching, UniformSpeedTwoDoublesDistances) {
    Grid g = cube_grid(33, 1.0);
    std::vector<float> v, v2;
    std::vector<std::uint8_t> known, known2;
    sphere_band(g, {0, 0, 0}, 0.3, 1.01 * g.h, v, known);
    // With F = 2 the band holds arrival times d / 2.
    v2 = v;
    known2 = known;
    for (std::size_t i = 0; i < v2.size(); ++i) v2[i] *= 0.5f;
    std::vector<float> speed(g.size(), 2.0f);
    FastMarchingOptions opt;
    opt.speed = &speed;
    fast_march(g, v, known);
    fast_march(g, v2, known2, opt);
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_NEAR(2.0 * v2[i], v[i], 1e-5 * (1 + std::fabs(v[i])));
}

TEST(FastMarching, SpeedVaryingAlongXMatchesIntegralOfSlowness) {
    // Plane source x = 0, F(x) = 1 + x on x in [0, 1]: T(x) = ln(1 + x).
    Grid g;
    g.nx = 65;
    g.ny = g.nz = 5;
    g.h = 1.0 / 64;
    g.origin = {0, 0, 0};
    std::vector<float> v(g.size(), 0.f), speed(g.size());
    std::vector<std::uint8_t> known(g.size(), 0);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                speed[g.index(i, j, k)] = static_cast<float>(1.0 + g.point(i, j, k).x);
                if (i == 0) known[g.index(i, j, k)] = 1;
            }
    FastMarchingOptions opt;
    opt.speed = &speed;
    fast_march(g, v, known, opt);
    for (int i = 0; i < g.nx; ++i) {
        double x = i * g.h;
        double exact = std::log1p(x);
        for (int j = 0; j < g.ny; ++j) ASSERT_NEAR(v[g.index(i, j, 2)], exact, 2 * g.h) << "x = " << x;
    }
    // Farthest end: first-order quadrature error of the slowness integral.
    EXPECT_NEAR(v[g.index(g.nx - 1, 2, 2)], std::log(2.0), 0.02);
}

TEST(FastMarching, LimitClampsWithSign) {
    Grid g = cube_grid(33, 1.0);
    std::vector<float> v;
    std::vector<std::uint8_t> known;
    sphere_band(g, {0, 0, 0}, 0.5, 1.01 * g.h, v, known);
    FastMarchingOptions opt;
    opt.limit = 0.2;
    fast_march(g, v, known, opt);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                double exact = length(g.point(i, j, k)) - 0.5;
                float got = v[g.index(i, j, k)];
                if (std::fabs(exact) < 0.15) {
                    ASSERT_NEAR(got, exact, g.h);
                    ASSERT_EQ(known[g.index(i, j, k)], 1);
                }
                if (std::fabs(exact) > 0.25 + g.h) {
                    ASSERT_FLOAT_EQ(std::fabs(got), 0.2f);
                    ASSERT_EQ(got < 0, exact < 0);
                }
            }
}

TEST(FastMarching, ThinLatticesAndBothSidesOfAPlane) {
    // A single row: distance along it, exact.
    Grid row;
    row.nx = 50;
    row.ny = row.nz = 1;
    row.h = 0.1;
    std::vector<float> v(row.size(), 0.f);
    std::vector<std::uint8_t> known(row.size(), 0);
    known[0] = 1;
    fast_march(row, v, known);
    for (int i = 0; i < row.nx; ++i) ASSERT_NEAR(v[i], i * 0.1, 1e-5);
    // A slab 2 vertices thick, band on both sides of the plane z = 0.33:
    // the inside (below) marches negative, the outside positive.
    Grid g;
    g.nx = 7;
    g.ny = 2;
    g.nz = 30;
    g.h = 0.05;
    g.origin = {0, 0, 0};
    v.assign(g.size(), 0.f);
    known.assign(g.size(), 0);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                double d = g.point(i, j, k).z - 0.33;
                if (std::fabs(d) <= g.h) {
                    v[g.index(i, j, k)] = static_cast<float>(d);
                    known[g.index(i, j, k)] = 1;
                }
            }
    fast_march(g, v, known);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) ASSERT_NEAR(v[g.index(i, j, k)], g.point(i, j, k).z - 0.33, 1e-5);
}

TEST(FastMarching, DeterministicAndRejectsMismatchedArrays) {
    Grid g = cube_grid(17, 1.0);
    std::vector<float> a, b;
    std::vector<std::uint8_t> ka, kb;
    sphere_band(g, {0.1, 0, 0}, 0.5, 1.01 * g.h, a, ka);
    b = a;
    kb = ka;
    fast_march(g, a, ka);
    fast_march(g, b, kb);
    EXPECT_EQ(a, b);
    std::vector<float> bad(3);
    std::vector<std::uint8_t> kbad(3);
    EXPECT_THROW(fast_march(g, bad, kbad), std::exception);
}

}  // namespace
}  // namespace strata
