// Implicit primitives against brute-force distances (nearest of many points
// sampled on each surface, sign from the shape's membership predicate),
// composition as exact min/max, transforms against the transformed closed
// forms, and Perlin noise properties.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include "runtime/errors.h"
#include "runtime/field_ops.h"
#include "runtime/implicit_fields.h"
#include "runtime/noise.h"

namespace strata {
namespace {

constexpr double kPi = std::numbers::pi;

struct Rng {
    std::uint64_t s;
    explicit Rng(std::uint64_t seed) : s(seed) {}
    double uniform() {  // [0, 1)
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    Vec3 in_box(const Box& b) { return {uniform(b.lo.x, b.hi.x), uniform(b.lo.y, b.hi.y), uniform(b.lo.z, b.hi.z)}; }
};

// An orthonormal frame (u, v, a) around the unit vector a.
void frame(const Vec3& a, Vec3& u, Vec3& v) {
    Vec3 t = std::fabs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    u = normalize(cross(a, t));
    v = cross(a, u);
}

// Signed brute-force distance: nearest surface sample, negative where `inside`.
double brute(const std::vector<Vec3>& surface, const std::function<bool(const Vec3&)>& inside, const Vec3& p) {
    double best = 1e300;
    for (const Vec3& s : surface) best = std::min(best, dot(p - s, p - s));
    return inside(p) ? -std::sqrt(best) : std::sqrt(best);
}

void check_against_brute(const Field& f, const std::vector<Vec3>& surface,
                         const std::function<bool(const Vec3&)>& inside, double tol, int points = 300) {
    Box b = f.bounds().grown(0.3);
    Rng rng(12345);
    for (int n = 0; n < points; ++n) {
        Vec3 p = rng.in_box(b);
        double ref = brute(surface, inside, p);
        ASSERT_NEAR(f.eval(p), ref, tol) << "at " << p.x << " " << p.y << " " << p.z;
    }
    // Surface samples lie on the zero set and inside the bounds; the bounds are tight.
    Box hull;
    for (const Vec3& s : surface) {
        ASSERT_NEAR(f.eval(s), 0.0, 1e-9);
        hull.extend(s);
    }
    Box fb = f.bounds();
    for (int d = 0; d < 3; ++d) {
        EXPECT_LE(fb.lo[d], hull.lo[d] + 1e-9);
        EXPECT_GE(fb.hi[d], hull.hi[d] - 1e-9);
        EXPECT_NEAR(fb.lo[d], hull.lo[d], tol);
        EXPECT_NEAR(fb.hi[d], hull.hi[d], tol);
    }
}

TEST(ImplicitFields, SphereMatchesBruteForce) {
    Vec3 c{0.1, -0.2, 0.3};
    double r = 0.6;
    std::vector<Vec3> s;
    for (int i = 0; i <= 200; ++i)
        for (int j = 0; j < 400; ++j) {
            double th = kPi * i / 200, ph = 2 * kPi * j / 400;
            s.push_back(c + Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)} * r);
        }
    check_against_brute(*make_sphere(c, r), s, [&](const Vec3& p) { return length(p - c) < r; }, 0.01);
}

TEST(ImplicitFields, BoxMatchesBruteForce) {
    Vec3 c{0.2, 0, -0.1}, size{1.0, 0.6, 0.4};
    Vec3 half = size * 0.5;
    std::vector<Vec3> s;
    const int n = 100;
    for (int d = 0; d < 3; ++d)
        for (int side = -1; side <= 1; side += 2)
            for (int i = 0; i <= n; ++i)
                for (int j = 0; j <= n; ++j) {
                    Vec3 p;
                    int e1 = (d + 1) % 3, e2 = (d + 2) % 3;
                    p[d] = side * half[d];
                    p[e1] = -half[e1] + size[e1] * i / n;
                    p[e2] = -half[e2] + size[e2] * j / n;
                    s.push_back(c + p);
                }
    auto inside = [&](const Vec3& p) {
        return std::fabs(p.x - c.x) < half.x && std::fabs(p.y - c.y) < half.y && std::fabs(p.z - c.z) < half.z;
    };
    check_against_brute(*make_box(c, size), s, inside, 0.008);
}

TEST(ImplicitFields, CylinderMatchesBruteForce) {
    Vec3 c{0, 0.1, 0}, a = normalize(Vec3{1, 2, 0.5});
    double r = 0.4, hgt = 1.2;
    Vec3 u, v;
    frame(a, u, v);
    std::vector<Vec3> s;
    for (int i = 0; i <= 150; ++i)
        for (int j = 0; j < 300; ++j) {
            double ang = 2 * kPi * j / 300;
            Vec3 radial = u * std::cos(ang) + v * std::sin(ang);
            s.push_back(c + a * (-hgt / 2 + hgt * i / 150) + radial * r);  // side
            for (int side = -1; side <= 1; side += 2)
                s.push_back(c + a * (side * hgt / 2) + radial * (r * i / 150));  // caps
        }
    auto inside = [&](const Vec3& p) {
        Vec3 d = p - c;
        double along = dot(d, a);
        return std::fabs(along) < hgt / 2 && length(d - a * along) < r;
    };
    check_against_brute(*make_cylinder(c, a * 3.0, r, hgt), s, inside, 0.01);
}

TEST(ImplicitFields, TorusMatchesBruteForce) {
    Vec3 c{0.1, 0, 0}, a = normalize(Vec3{0, 1, 1});
    double R = 0.7, r = 0.2;
    Vec3 u, v;
    frame(a, u, v);
    std::vector<Vec3> s;
    for (int i = 0; i < 400; ++i)
        for (int j = 0; j < 120; ++j) {
            double t = 2 * kPi * i / 400, q = 2 * kPi * j / 120;
            Vec3 radial = u * std::cos(t) + v * std::sin(t);
            s.push_back(c + radial * (R + r * std::cos(q)) + a * (r * std::sin(q)));
        }
    auto inside = [&](const Vec3& p) {
        Vec3 d = p - c;
        double along = dot(d, a);
        return std::hypot(length(d - a * along) - R, along) < r;
    };
    check_against_brute(*make_torus(c, a, R, r), s, inside, 0.01);
}

TEST(ImplicitFields, CapsuleMatchesBruteForce) {
    Vec3 a{-0.3, 0, 0.1}, b{0.4, 0.3, -0.2};
    double r = 0.25;
    Vec3 axis = normalize(b - a), u, v;
    frame(axis, u, v);
    std::vector<Vec3> s;
    for (int i = 0; i <= 100; ++i)
        for (int j = 0; j < 200; ++j) {
            double ang = 2 * kPi * j / 200;
            Vec3 radial = u * std::cos(ang) + v * std::sin(ang);
            s.push_back(a + (b - a) * (i / 100.0) + radial * r);
            double th = 0.5 * kPi * i / 100;  // hemispheres
            s.push_back(a - axis * (r * std::sin(th)) + radial * (r * std::cos(th)));
            s.push_back(b + axis * (r * std::sin(th)) + radial * (r * std::cos(th)));
        }
    auto inside = [&](const Vec3& p) {
        double t = std::clamp(dot(p - a, b - a) / dot(b - a, b - a), 0.0, 1.0);
        return length(p - (a + (b - a) * t)) < r;
    };
    check_against_brute(*make_capsule(a, b, r), s, inside, 0.01);
}

TEST(ImplicitFields, PlaneIsSignedOffsetAlongNormal) {
    Vec3 pt{0.1, 0.2, 0.3}, n{0, 0, 2};
    FieldPtr f = make_plane(pt, n);
    EXPECT_FALSE(f->bounds().finite());
    Rng rng(7);
    for (int i = 0; i < 100; ++i) {
        Vec3 p = rng.in_box({{-2, -2, -2}, {2, 2, 2}});
        EXPECT_NEAR(f->eval(p), p.z - 0.3, 1e-12);  // negative below, opposite the normal
    }
}

TEST(ImplicitFields, SuperellipsoidIsSphereForExponentTwoAndDistanceLikeNearSurface) {
    FieldPtr ball = make_superellipsoid({0, 0, 0}, {0.5, 0.5, 0.5}, {2, 2, 2});
    Rng rng(3);
    for (int i = 0; i < 200; ++i) {
        Vec3 p = rng.in_box({{-1, -1, -1}, {1, 1, 1}});
        EXPECT_NEAR(ball->eval(p), length(p) - 0.5, 1e-9);
    }
    // A rounded box-like shape with unequal exponents and radii.
    Vec3 radii{0.8, 0.5, 0.4}, ex{4, 3, 2.5};
    FieldPtr f = make_superellipsoid({0, 0, 0}, radii, ex);
    auto g = [&](const Vec3& p) {
        return std::pow(std::fabs(p.x / radii.x), ex.x) + std::pow(std::fabs(p.y / radii.y), ex.y) +
               std::pow(std::fabs(p.z / radii.z), ex.z);
    };
    // Dense surface samples: points on rays from the centre scaled onto g = 1 by bisection.
    std::vector<Vec3> s;
    for (int i = 0; i <= 120; ++i)
        for (int j = 0; j < 240; ++j) {
            double th = kPi * i / 120, ph = 2 * kPi * j / 240;
            Vec3 d{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
            double lo = 0, hi = 2;
            for (int it = 0; it < 60; ++it) ((g(d * (0.5 * (lo + hi))) < 1) ? lo : hi) = 0.5 * (lo + hi);
            s.push_back(d * (0.5 * (lo + hi)));
        }
    for (const Vec3& q : s) ASSERT_NEAR(f->eval(q), 0.0, 1e-6);
    for (int i = 0; i < 150; ++i) {
        Vec3 p = rng.in_box({{-1, -1, -1}, {1, 1, 1}});
        double v = f->eval(p);
        ASSERT_EQ(v < 0, g(p) < 1);
        double ref = brute(s, [&](const Vec3& x) { return g(x) < 1; }, p);
        // Near the surface the approximation is distance-like (|grad| ~ 1).
        if (std::fabs(ref) < 0.05) {
            EXPECT_NEAR(v, ref, 0.2 * std::fabs(ref) + 0.01);
        }
    }
    Box b = f->bounds();
    EXPECT_NEAR(b.hi.x, 0.8, 1e-12);
    EXPECT_NEAR(b.lo.z, -0.4, 1e-12);
}

TEST(ImplicitFields, RejectsBadParameters) {
    EXPECT_THROW(make_sphere({0, 0, 0}, -1), RuntimeError);
    EXPECT_THROW(make_box({0, 0, 0}, {1, 0, 1}), RuntimeError);
    EXPECT_THROW(make_cylinder({0, 0, 0}, {0, 0, 0}, 1, 1), RuntimeError);
    EXPECT_THROW(make_plane({0, 0, 0}, {0, 0, 0}), RuntimeError);
    try {
        make_sphere({0, 0, 0}, 0);
        FAIL();
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadInput);
        EXPECT_STREQ(e.what(), "sphere: radius must be a positive number, got 0");
    }
}

TEST(FieldOps, UnionIntersectionDifferenceAreExactMinMax) {
    FieldPtr a = make_sphere({0, 0, 0}, 0.5), b = make_box({0.4, 0, 0}, {0.6, 0.6, 0.6}),
             c = make_torus({0, 0.2, 0}, {0, 1, 0}, 0.5, 0.1);
    FieldPtr u = make_union({a, b, c}), n = make_intersection({a, b}), d = make_difference(a, b);
    Rng rng(99);
    for (int i = 0; i < 500; ++i) {
        Vec3 p = rng.in_box({{-1, -1, -1}, {1, 1, 1}});
        double va = length(p) - 0.5;  // closed forms, not the fields under test
        ASSERT_EQ(u->eval(p), std::min({a->eval(p), b->eval(p), c->eval(p)}));
        ASSERT_EQ(n->eval(p), std::max(a->eval(p), b->eval(p)));
        ASSERT_EQ(d->eval(p), std::max(va, -b->eval(p)));
    }
    Box ub = u->bounds(), nb = n->bounds(), db = d->bounds();
    EXPECT_DOUBLE_EQ(ub.lo.x, -0.6);  // the torus reaches x = -0.6
    EXPECT_DOUBLE_EQ(ub.hi.x, 0.7);   // the box reaches x = 0.7
    EXPECT_DOUBLE_EQ(nb.lo.x, 0.1);
    EXPECT_DOUBLE_EQ(nb.hi.x, 0.5);
    EXPECT_DOUBLE_EQ(db.lo.x, -0.5);
    EXPECT_DOUBLE_EQ(db.hi.x, 0.5);
    // The lattice path gives the same values as pointwise evaluation.
    Grid g;
    g.nx = g.ny = g.nz = 9;
    g.h = 0.25;
    g.origin = {-1, -1, -1};
    std::vector<float> s;
    u->sample(g, 1e30, s);
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i) ASSERT_FLOAT_EQ(s[g.index(i, j, k)], static_cast<float>(u->eval(g.point(i, j, k))));
}

TEST(FieldOps, TransformsMatchTransformedClosedForms) {
    FieldPtr s = make_sphere({0.2, 0, 0}, 0.3);
    FieldPtr scaled = make_scale(s, 2.0), moved = make_translate(s, {0, 1, 0}), grown = make_offset(s, 0.1);
    FieldPtr box = make_box({0, 0, 0}, {1.0, 0.4, 0.2});
    FieldPtr turned = make_rotate(box, {0, 0, 1}, 90);
    Rng rng(5);
    for (int i = 0; i < 300; ++i) {
        Vec3 p = rng.in_box({{-2, -2, -2}, {2, 2, 2}});
        ASSERT_NEAR(scaled->eval(p), length(p - Vec3{0.4, 0, 0}) - 0.6, 1e-12);
        ASSERT_NEAR(moved->eval(p), length(p - Vec3{0.2, 1, 0}) - 0.3, 1e-12);
        ASSERT_NEAR(grown->eval(p), length(p - Vec3{0.2, 0, 0}) - 0.4, 1e-12);
        // A quarter turn about z swaps the box's x and y sizes.
        Vec3 q{std::fabs(p.x) - 0.2, std::fabs(p.y) - 0.5, std::fabs(p.z) - 0.1};
        double ref = length(cwise_max(q, {0, 0, 0})) + std::min(std::max({q.x, q.y, q.z}), 0.0);
        ASSERT_NEAR(turned->eval(p), ref, 1e-12);
    }
    Box tb = turned->bounds();
    EXPECT_NEAR(tb.hi.x, 0.2, 1e-12);
    EXPECT_NEAR(tb.hi.y, 0.5, 1e-12);
    Box sb = scaled->bounds();
    EXPECT_NEAR(sb.lo.x, -0.2, 1e-12);
    EXPECT_NEAR(sb.hi.x, 1.0, 1e-12);
    EXPECT_NEAR(grown->bounds().hi.x, 0.6, 1e-12);
    // Rotating a vector counter-clockwise about z by 90 degrees.
    Vec3 r = rotate_vector({1, 0, 0}, {0, 0, 1}, kPi / 2);
    EXPECT_NEAR(r.y, 1.0, 1e-12);
    // Scale's lattice path equals pointwise evaluation.
    Grid g;
    g.nx = g.ny = g.nz = 7;
    g.h = 0.3;
    g.origin = {-0.9, -0.9, -0.9};
    std::vector<float> v;
    scaled->sample(g, 1e30, v);
    for (int k = 0; k < 7; ++k)
        for (int j = 0; j < 7; ++j)
            for (int i = 0; i < 7; ++i) ASSERT_NEAR(v[g.index(i, j, k)], scaled->eval(g.point(i, j, k)), 1e-6);
    // Identity transforms return the field itself.
    EXPECT_EQ(make_scale(s, 1.0), s);
    EXPECT_EQ(make_rotate(s, {1, 0, 0}, 0), s);
}

TEST(Noise, DeterministicSmoothAndBounded) {
    PerlinNoise a(1), b(1), c(2);
    Rng rng(11);
    double max_abs = 0, diff = 0;
    for (int i = 0; i < 2000; ++i) {
        Vec3 p = rng.in_box({{-10, -10, -10}, {10, 10, 10}});
        ASSERT_EQ(a(p), b(p));
        diff = std::max(diff, std::fabs(a(p) - c(p)));
        max_abs = std::max(max_abs, std::fabs(a(p)));
        // Lipschitz-continuous: a small step changes the value a little.
        ASSERT_LT(std::fabs(a(p + Vec3{1e-4, 0, 0}) - a(p)), 1e-3);
    }
    EXPECT_LE(max_abs, 1.1);
    EXPECT_GT(max_abs, 0.5);  // not degenerate
    EXPECT_GT(diff, 0.1);     // seeds matter
    // Gradient noise vanishes at the integer lattice.
    EXPECT_EQ(a({3, -2, 7}), 0.0);
    // Turbulence is the octave sum of |noise| (computed through the public noise).
    Vec3 p{0.37, 1.21, -2.5};
    double ref = 0;
    for (int o = 0; o < 5; ++o) ref += std::fabs(perlin_noise(p * std::pow(2.0, o))) / std::pow(2.0, o);
    EXPECT_NEAR(turbulence(p, 5), ref, 1e-12);
    FieldPtr nf = make_noise_field(0.5, 0.3, 1.0, 4);
    PerlinNoise n4(4);
    EXPECT_NEAR(nf->eval(p), 1.0 + 0.3 * n4(p / 0.5), 1e-12);
    EXPECT_THROW(make_turbulence_field(1, 1, 0, 0, 0), RuntimeError);
}

}  // namespace
}  // namespace strata
