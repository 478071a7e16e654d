// Interface velocity (Figure 3): arrival times against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "runtime/errors.h"
#include "runtime/implicit_fields.h"
#include "runtime/scene.h"
#include "runtime/velocity_field.h"

namespace strata {
namespace {

// A speed given as a field, evaluated pointwise.
struct Speed : Field {
    std::function<double(const Vec3&)> f;
    explicit Speed(std::function<double(const Vec3&)> g) : f(std::move(g)) {}
    double eval(const Vec3& p) const override { return f(p); }
    Box bounds() const override { return Box::infinite(); }
};
FieldPtr speed(std::function<double(const Vec3&)> f) { return std::make_shared<Speed>(std::move(f)); }

Grid cube(int n, double half) {
    Grid g;
    g.nx = g.ny = g.nz = n;
    g.h = 2 * half / (n - 1);
    g.origin = {-half, -half, -half};
    return g;
}

TEST(Velocity, SpeedOneIsTheBaseFieldItself) {
    FieldPtr s = make_sphere({0, 0, 0}, 1);
    EXPECT_EQ(make_velocity_field(s, 1.0), s);
    EXPECT_THROW(make_velocity_field(s, 0.0), RuntimeError);
    EXPECT_THROW(make_velocity_field(s, -2.0), RuntimeError);
}

TEST(Velocity, ConstantSpeedTwoHalvesArrivalTimesAndDoublesLayers) {
    FieldPtr s = make_sphere({0, 0, 0}, 0.4);
    FieldPtr v = make_velocity_field(s, 2.0);
    for (Vec3 p : {Vec3{0.9, 0, 0}, Vec3{0.1, 0.2, 0}, Vec3{-0.3, 0.5, 0.5}})
        EXPECT_NEAR(v->eval(p), (length(p) - 0.4) / 2, 1e-12);
    // A 0.1 exterior layer under F = 2 is a shell from r = 0.4 to 0.6.
    LayeredVolume vol;
    vol.field = v;
    LayerSpec l;
    l.substance.material = 3;
    l.thickness = 0.1;
    vol.exterior = {l};
    EXPECT_NE(vol.substance_for_value(v->eval({0.55, 0, 0})), nullptr);
    EXPECT_EQ(vol.substance_for_value(v->eval({0.65, 0, 0})), nullptr);
    EXPECT_DOUBLE_EQ(static_cast<const VelocityField&>(*v).max_speed(), 2.0);
}

TEST(Velocity, SpeedFieldTwoMatchesHalfDistanceByFastMarching) {
    // The same speed given as a field goes through the band + fast marching path.
    FieldPtr s = make_sphere({0.02, 0, -0.01}, 0.4);
    FieldPtr v = make_velocity_field(s, speed([](const Vec3&) { return 2.0; }));
    Grid g = cube(33, 1.0);
    std::vector<float> t;
    v->sample(g, 1e30, t);
    double max_err = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                double exact = (length(g.point(i, j, k) - Vec3{0.02, 0, -0.01}) - 0.4) / 2;
                max_err = std::max(max_err, std::fabs(t[g.index(i, j, k)] - exact));
            }
    EXPECT_LE(max_err, g.h / 2);  // first-order error h in distance, h/F in time
}

TEST(Velocity, SpeedVaryingAlongXGivesIntegralOfSlowness) {
    // Source plane x = 0; F(x) = 1 + x, so T(x) = integral_0^x dx/F = ln(1 + x).
    FieldPtr plane = make_plane({0, 0, 0}, {1, 0, 0});
    FieldPtr v = make_velocity_field(plane, speed([](const Vec3& p) { return 1.0 + p.x; }));
    Grid g;
    g.nx = 61;
    g.ny = g.nz = 6;
    g.h = 1.2 / 60;
    g.origin = {-0.2, -0.05, -0.05};
    std::vector<float> t;
    v->sample(g, 1e30, t);
    for (int i = 0; i < g.nx; ++i) {
        double x = g.point(i, 0, 0).x;
        for (int j = 0; j < g.ny; ++j) ASSERT_NEAR(t[g.index(i, j, 3)], std::log1p(x), 1.5 * g.h) << "x = " << x;
    }
    EXPECT_NEAR(t[g.index(g.nx - 1, 2, 2)], std::log(2.0), 0.02);
}

TEST(Velocity, EvalUsesInternalLatticeAndKeepsZeroSetAndSign) {
    FieldPtr s = make_sphere({0, 0, 0}, 0.5);
    // Faster towards +x: layers there are thicker.
    VelocityOptions opt;
    opt.resolution = 48;
    FieldPtr v = make_velocity_field(s, speed([](const Vec3& p) { return 1.5 + p.x; }), opt);
    EXPECT_EQ(v->bounds().lo.x, -0.5);
    double h = (1.0 * 1.5) / 48;  // internal lattice spacing: bounds grown by 25%
    // On the zero set T ~ 0; along the x axis T = integral of 1/(1.5 + x).
    EXPECT_NEAR(v->eval({0.5, 0, 0}), 0.0, h);
    EXPECT_NEAR(v->eval({0.7, 0, 0}), std::log(2.2 / 2.0), 1.5 * h);
    EXPECT_NEAR(v->eval({-0.7, 0, 0}), std::log(1.0 / 0.8), 1.5 * h);  // slower side: same distance, longer time
    EXPECT_LT(v->eval({0.2, 0, 0}), 0);
    EXPECT_GT(static_cast<const VelocityField&>(*v).max_speed(), 1.9);
    // Beyond the internal lattice the value stays positive and grows.
    EXPECT_GT(v->eval({5, 0, 0}), v->eval({1, 0, 0}));
}

}  // namespace
}  // namespace strata
