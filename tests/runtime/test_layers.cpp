// Layer ranges and the reference labelling (Scene::label): material volumes
// by Monte Carlo (fixed seed) against analytic shell, lens and union volumes.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>

#include "runtime/errors.h"
#include "runtime/field_ops.h"
#include "runtime/implicit_fields.h"
#include "runtime/procedural_substances.h"
#include "runtime/sampled_scene.h"
#include "runtime/scene.h"
#include "runtime/velocity_field.h"
#include "runtime/volume_surface_field.h"

namespace strata {
namespace {

constexpr double kPi = std::numbers::pi;
const double kInf = std::numeric_limits<double>::infinity();

struct Rng {
    std::uint64_t s;
    explicit Rng(std::uint64_t seed) : s(seed) {}
    double uniform() {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
    }
};

double ball(double r) { return 4.0 / 3.0 * kPi * r * r * r; }
// Volume of the intersection of two balls of radius r whose centres are d apart.
double lens(double r, double d) { return d >= 2 * r ? 0.0 : kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0; }

Substance mat(MaterialId id) {
    Substance s;
    s.material = id;
    return s;
}
LayerSpec layer(MaterialId id, double t) {
    LayerSpec l;
    l.substance = mat(id);
    l.thickness = t;
    return l;
}
LayerSpec fill(MaterialId id) {
    LayerSpec l;
    l.substance = mat(id);
    l.fill = true;
    return l;
}

// Monte Carlo volume of each material over `box`, with the standard error of each estimate.
struct Estimate {
    std::map<MaterialId, double> volume, sigma;
};
Estimate monte_carlo(const Scene& scene, const Box& box, int n, std::uint64_t seed) {
    Rng rng(seed);
    std::map<MaterialId, long> hits;
    Vec3 s = box.size();
    for (int i = 0; i < n; ++i) {
        Vec3 p{box.lo.x + s.x * rng.uniform(), box.lo.y + s.y * rng.uniform(), box.lo.z + s.z * rng.uniform()};
        ++hits[scene.label(p)];
    }
    double vol = s.x * s.y * s.z;
    Estimate e;
    for (auto [m, c] : hits) {
        double f = static_cast<double>(c) / n;
        e.volume[m] = f * vol;
        e.sigma[m] = std::sqrt(f * (1 - f) / n) * vol;
    }
    return e;
}

TEST(Layers, RangesStackInwardAndOutward) {
    LayeredVolume v;
    v.name = "v";
    v.field = make_sphere({0, 0, 0}, 1);
    v.interior = {layer(0, 0.1), layer(1, 0.2), fill(2), layer(3, 0.5)};  // the last is unreachable
    v.exterior = {layer(4, 0.1), layer(5, 0.05)};
    auto r = v.ranges();
    ASSERT_EQ(r.size(), 5u);
    EXPECT_EQ(r[0].lo, -kInf);
    EXPECT_NEAR(r[0].hi, -0.3, 1e-12);
    EXPECT_EQ(r[0].substance.material, 2);
    EXPECT_NEAR(r[1].lo, -0.3, 1e-12);
    EXPECT_NEAR(r[1].hi, -0.1, 1e-12);
    EXPECT_EQ(r[2].hi, 0.0);
    EXPECT_EQ(r[2].substance.material, 0);
    EXPECT_EQ(r[3].lo, 0.0);
    EXPECT_NEAR(r[3].hi, 0.1, 1e-12);
    EXPECT_NEAR(r[4].hi, 0.15, 1e-12);
    for (std::size_t i = 1; i < r.size(); ++i) EXPECT_LE(r[i - 1].lo, r[i].lo);
    EXPECT_NEAR(v.exterior_thickness(), 0.15, 1e-12);
    // (lo, hi]: the zero set belongs to the outermost interior layer.
    EXPECT_EQ(v.substance_for_value(0.0)->material, 0);
    EXPECT_EQ(v.substance_for_value(-0.0999999)->material, 0);
    EXPECT_EQ(v.substance_for_value(-0.1)->material, 1);  // a shared bound goes to the deeper layer
    EXPECT_EQ(v.substance_for_value(-100)->material, 2);
    EXPECT_EQ(v.substance_for_value(0.12)->material, 5);
    EXPECT_EQ(v.substance_for_value(0.16), nullptr);
    EXPECT_EQ(v.substance_for_value(std::nan("")), nullptr);
    LayeredVolume bad = v;
    bad.exterior = {layer(4, -1)};
    EXPECT_THROW(bad.ranges(), RuntimeError);
}

TEST(Layers, LayeredSphereShellVolumes) {
    Scene scene;
    LayeredVolume v;
    v.name = "candy";
    v.field = make_sphere({0.05, 0, -0.02}, 0.5);
    v.interior = {layer(0, 0.2), fill(1)};
    v.exterior = {layer(2, 0.1)};
    scene.precedence.push_back(v);
    Box box = Box{{0.05, 0, -0.02}, {0.05, 0, -0.02}}.grown(0.65);
    Estimate e = monte_carlo(scene, box, 200000, 42);
    const double expect[3] = {ball(0.5) - ball(0.3), ball(0.3), ball(0.6) - ball(0.5)};
    for (int m = 0; m < 3; ++m)
        EXPECT_NEAR(e.volume[m], expect[m], 4 * e.sigma[m] + 1e-4) << "material " << m;
}

TEST(Layers, NothingLayerFallsThroughToLaterVolumes) {
    Scene scene;
    LayeredVolume a;
    a.field = make_sphere({0, 0, 0}, 0.5);
    a.interior = {layer(0, 0.1), fill(kNoMaterial)};  // a hollow shell
    LayeredVolume b;
    b.field = make_sphere({0, 0, 0}, 0.45);
    b.interior = {fill(1)};
    scene.precedence = {a, b};
    EXPECT_EQ(scene.label({0, 0, 0}), 1);       // the nothing core lets b show through
    EXPECT_EQ(scene.label({0.42, 0, 0}), 0);    // a's shell
    EXPECT_EQ(scene.label({0.7, 0, 0}), kNoMaterial);
}

TEST(Layers, PrecedenceOfOverlappingSpheresGivesLens) {
    // Two unit spheres, centres 1 apart: the first keeps its whole ball, the
    // second gets its ball minus the lens.
    Scene scene;
    LayeredVolume a, b;
    a.field = make_sphere({0, 0, 0}, 1);
    a.interior = {fill(0)};
    b.field = make_sphere({1, 0, 0}, 1);
    b.interior = {fill(1)};
    scene.precedence = {a, b};
    Estimate e = monte_carlo(scene, {{-1, -1, -1}, {2, 1, 1}}, 200000, 7);
    EXPECT_NEAR(e.volume[0], ball(1), 4 * e.sigma[0]);
    EXPECT_NEAR(e.volume[1], ball(1) - lens(1, 1), 4 * e.sigma[1]);
}

TEST(Layers, UnionOfSpheresWithInteriorLayer) {
    // The paper's union (min, not re-distanced) with a 0.15 interior layer:
    // the layer is the union of the r-balls minus the union of the
    // (r - 0.15)-balls, whose volumes follow from the lens formula.
    const double r = 0.5, d = 0.6, t = 0.15, ext = 0.1;
    Scene scene;
    LayeredVolume v;
    v.field = make_union({make_sphere({0, 0, 0}, r), make_sphere({d, 0, 0}, r)});
    v.interior = {layer(0, t), fill(1)};
    v.exterior = {layer(2, ext)};
    scene.precedence = {v};
    auto union_volume = [&](double rad) { return 2 * ball(rad) - lens(rad, d); };
    Estimate e = monte_carlo(scene, {{-0.7, -0.65, -0.65}, {1.3, 0.65, 0.65}}, 300000, 99);
    EXPECT_NEAR(e.volume[0], union_volume(r) - union_volume(r - t), 4 * e.sigma[0]);
    EXPECT_NEAR(e.volume[1], union_volume(r - t), 4 * e.sigma[1]);
    // Outside a union min() is the exact distance, so the exterior layer is the offset union.
    EXPECT_NEAR(e.volume[2], union_volume(r + ext) - union_volume(r), 4 * e.sigma[2]);
}

TEST(Layers, StripesAndNoiseThreshold) {
    Substance s = make_stripes({0, 2, 0}, 0.25, 0.1, {7, 8, 9});
    EXPECT_EQ(s.at({0, 0.11, 0}), 7);
    EXPECT_EQ(s.at({0, 0.36, 0}), 8);
    EXPECT_EQ(s.at({0, 0.61, 0}), 9);
    EXPECT_EQ(s.at({0, 0.86, 0}), 7);
    EXPECT_EQ(s.at({5, 0.09, -3}), 9);  // floor(-0.04) = -1 -> index 2
    // The stripe fraction of a layer: three equal slabs share a sphere's shell about equally.
    Scene scene;
    LayeredVolume v;
    v.field = make_sphere({0, 0, 0}, 0.5);
    v.interior = {LayerSpec{s, 1.0, true}};
    scene.precedence = {v};
    Estimate e = monte_carlo(scene, {{-0.5, -0.5, -0.5}, {0.5, 0.5, 0.5}}, 60000, 3);
    for (MaterialId m : {7, 8, 9}) EXPECT_NEAR(e.volume[m], ball(0.5) / 3, 0.05 * ball(0.5));
    Substance n = make_noise_threshold({1, 2}, 0.0, 0.3, 5);
    int ones = 0;
    Rng rng(1);
    for (int i = 0; i < 4000; ++i) ones += n.at({rng.uniform() * 5, rng.uniform() * 5, rng.uniform() * 5}) == 1;
    EXPECT_GT(ones, 1000);  // noise is centred on 0: both materials are common
    EXPECT_LT(ones, 3000);
    EXPECT_THROW(make_noise_threshold({1}, 0, 1, 0), RuntimeError);
    EXPECT_THROW(make_stripes({0, 0, 0}, 1, 0, {1}), RuntimeError);
}

// --- sample_scene ---------------------------------------------------------

Scene two_sphere_scene() {
    Scene scene;
    LayeredVolume a, b;
    a.name = "a";
    a.field = make_sphere({0, 0, 0}, 0.5);
    a.interior = {layer(0, 0.1), fill(1)};
    a.exterior = {layer(2, 0.2)};
    b.name = "b";
    b.field = make_box({0.6, 0, 0}, {0.5, 0.5, 0.5});
    b.interior = {fill(3)};
    scene.precedence = {a, b};
    return scene;
}

TEST(SampleScene, LatticeCoversBoundsExteriorAndMargin) {
    Scene scene = two_sphere_scene();
    LayeredVolume plane;
    plane.name = "floor";
    plane.field = make_plane({0, -0.3, 0}, {0, 1, 0});
    plane.interior = {fill(4)};
    scene.precedence.push_back(plane);  // unbounded: clipped to the others
    SamplingOptions opt;
    opt.resolution = 20;
    SampledScene s = sample_scene(scene, opt);
    Box need{{-0.7, -0.7, -0.7}, {0.85, 0.7, 0.7}};  // sphere + its 0.2 exterior, and the box
    double h = 1.55 / 20;
    EXPECT_NEAR(s.grid.h, h, 1e-12);
    Box gb = s.grid.bounds();
    for (int d = 0; d < 3; ++d) {
        EXPECT_LE(gb.lo[d], need.lo[d] - 3 * h + 1e-9);
        EXPECT_GE(gb.hi[d], need.hi[d] + 3 * h - 1e-9);
        EXPECT_LE(gb.lo[d], need.lo[d] - 3 * h + 1e-9 + h);  // at most a cell of slack
    }
    ASSERT_EQ(s.volumes.size(), 3u);
    EXPECT_EQ(s.volumes[2].name, "floor");
    for (const auto& v : s.volumes) ASSERT_EQ(v.values.size(), s.grid.size());
    // Samples are the field values at the vertices.
    std::size_t i = s.grid.index(3, 5, 7);
    EXPECT_NEAR(s.volumes[0].values[i], length(s.grid.point(3, 5, 7)) - 0.5, 1e-6);
    EXPECT_EQ(s.volumes[0].ranges.size(), scene.precedence[0].ranges().size());
    // A volume's own resolution wins over the option.
    scene.precedence[1].resolution = 30;
    EXPECT_NEAR(sample_scene(scene, opt).grid.h, 1.55 / 30, 1e-12);
}

TEST(SampleScene, RefusesOverMemoryWithActionableMessage) {
    Scene scene = two_sphere_scene();
    SamplingOptions opt;
    opt.resolution = 1000;
    opt.max_memory = std::size_t(2) << 30;
    try {
        sample_scene(scene, opt);
        FAIL() << "expected a resource error";
    } catch (const RuntimeError& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Resource);
        std::string m = e.what();
        EXPECT_NE(m.find("more than --max-memory 2 GB; lower --resolution or raise --max-memory"), std::string::npos) << m;
        EXPECT_NE(m.find("needs about "), std::string::npos) << m;
    }
    Scene only_plane;
    LayeredVolume p;
    p.field = make_plane({0, 0, 0}, {0, 0, 1});
    p.interior = {fill(0)};
    only_plane.precedence = {p};
    EXPECT_THROW(sample_scene(only_plane, {}), RuntimeError);
}

TEST(SampleScene, DeterministicForAnyThreadCount) {
    Scene scene = two_sphere_scene();
    // Fields with their own lattice paths: a velocity field and a re-distanced surface.
    LayeredVolume warped;
    warped.name = "warped";
    struct Ramp : Field {
        double eval(const Vec3& p) const override { return 1.0 + 0.5 * p.x; }
        Box bounds() const override { return Box::infinite(); }
    };
    warped.field = make_velocity_field(make_sphere({0, 0.3, 0}, 0.3), std::make_shared<Ramp>());
    warped.exterior = {layer(5, 0.1)};
    LayeredVolume wrap;
    wrap.name = "wrap";
    Scene inner;
    inner.precedence = {scene.precedence[0], scene.precedence[1]};
    wrap.field = make_volume_surface_field(inner);
    wrap.exterior = {layer(6, 0.05)};
    scene.precedence.push_back(warped);
    scene.precedence.push_back(wrap);
    SamplingOptions opt;
    opt.resolution = 24;
    SampledScene one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = sample_scene(scene, opt);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = sample_scene(scene, opt);
    }
    ASSERT_EQ(one.volumes.size(), two.volumes.size());
    for (std::size_t v = 0; v < one.volumes.size(); ++v) EXPECT_EQ(one.volumes[v].values, two.volumes[v].values) << v;
}

}  // namespace
}  // namespace strata
