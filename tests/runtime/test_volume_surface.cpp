// from_volume_surface: the outermost material interface of an inner scene,
// re-distanced, against distances to the union of balls computed by brute
// force (dense samples of the union's boundary).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "runtime/errors.h"
#include "runtime/implicit_fields.h"
#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "runtime/scene.h"
#include "runtime/volume_surface_field.h"

namespace strata {
namespace {

constexpr double kPi = std::numbers::pi;

LayerSpec fill(MaterialId m) {
    LayerSpec l;
    l.substance.material = m;
    l.fill = true;
    return l;
}
LayerSpec layer(MaterialId m, double t) {
    LayerSpec l;
    l.substance.material = m;
    l.thickness = t;
    return l;
}

// Signed distance to the union of two balls by brute force over boundary samples.
struct TwoBalls {
    Vec3 c1, c2;
    double r;
    std::vector<Vec3> boundary;
    TwoBalls(Vec3 a, Vec3 b, double rad) : c1(a), c2(b), r(rad) {
        for (int i = 0; i <= 100; ++i)
            for (int j = 0; j < 200; ++j) {
                double th = kPi * i / 100, ph = 2 * kPi * j / 200;
                Vec3 d{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)};
                Vec3 p1 = c1 + d * r, p2 = c2 + d * r;
                if (length(p1 - c2) >= r) boundary.push_back(p1);
                if (length(p2 - c1) >= r) boundary.push_back(p2);
            }
    }
    bool inside(const Vec3& p) const { return length(p - c1) < r || length(p - c2) < r; }
    double distance(const Vec3& p) const {
        double best = 1e300;
        for (const Vec3& s : boundary) best = std::min(best, dot(p - s, p - s));
        return inside(p) ? -std::sqrt(best) : std::sqrt(best);
    }
};

Scene two_ball_scene(const TwoBalls& b, double exterior = 0) {
    Scene s;
    LayeredVolume a, c;
    a.field = make_sphere(b.c1, b.r);
    a.interior = {fill(0)};
    c.field = make_sphere(b.c2, b.r);
    c.interior = {fill(1)};
    if (exterior > 0) c.exterior = {layer(2, exterior)};
    s.precedence = {a, c};
    return s;
}

// A lattice of h = 0.05 around the two balls below.
Grid two_ball_grid() {
    Grid g;
    g.h = 0.05;
    g.nx = 41;
    g.ny = g.nz = 31;
    g.origin = {-1.0, -0.75, -0.75};
    return g;
}

TEST(VolumeSurface, RedistancedUnionOfBallsWithinOneCell) {
    TwoBalls balls({-0.25, 0, 0}, {0.3, 0.05, 0}, 0.45);
    FieldPtr f = make_volume_surface_field(two_ball_scene(balls));
    const Grid g = two_ball_grid();
    std::vector<float> v;
    f->sample(g, 1e30, v);
    double max_err = 0;
    for (int k = 0; k < g.nz; k += 2)
        for (int j = 0; j < g.ny; j += 2)
            for (int i = 0; i < g.nx; i += 3) {
                Vec3 p = g.point(i, j, k);
                double ref = balls.distance(p);
                max_err = std::max(max_err, std::fabs(v[g.index(i, j, k)] - ref));
                if (std::fabs(ref) > g.h) {
                    ASSERT_EQ(v[g.index(i, j, k)] < 0, ref < 0);
                }
            }
    EXPECT_LE(max_err, g.h);
    // The bounds cover both balls.
    Box b = f->bounds();
    EXPECT_LE(b.lo.x, -0.7 + 1e-12);
    EXPECT_GE(b.hi.x, 0.75 - 1e-12);
}

TEST(VolumeSurface, DistanceOutsideAUnionOfBallsHasNoBias) {
    // Outside the union its distance is the smaller ball distance. The band
    // starts from the inner fields' own values (distances here), not from
    // the axis crossings alone, which overestimate the distance to a curved
    // surface: a wrapping layer of 0.1 came out 4 % thin that way.
    TwoBalls balls({-0.25, 0, 0}, {0.3, 0.05, 0}, 0.45);
    FieldPtr f = make_volume_surface_field(two_ball_scene(balls));
    const Grid g = two_ball_grid();
    std::vector<float> v;
    f->sample(g, 1e30, v);
    double sum = 0, worst = 0;
    int n = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                Vec3 p = g.point(i, j, k);
                double exact = std::min(length(p - balls.c1), length(p - balls.c2)) - balls.r;
                if (exact < 0 || exact > 0.3) continue;
                double e = v[g.index(i, j, k)] - exact;
                sum += e, worst = std::max(worst, std::fabs(e)), ++n;
            }
    ASSERT_GT(n, 1000);
    EXPECT_LT(std::fabs(sum / n), 0.03 * g.h);
    EXPECT_LT(worst, 0.25 * g.h);
}

TEST(VolumeSurface, ExteriorLayersOfTheInnerVolumeAreMaterial) {
    // A ball with a 0.1 exterior layer: the outer surface is the r + 0.1 sphere.
    Scene s;
    LayeredVolume a;
    a.field = make_sphere({0, 0, 0}, 0.4);
    a.interior = {fill(0)};
    a.exterior = {layer(1, 0.1)};
    s.precedence = {a};
    FieldPtr f = make_volume_surface_field(s);
    Grid g;
    g.h = 0.05;
    g.nx = g.ny = g.nz = 33;
    g.origin = {-0.8, -0.8, -0.8};
    std::vector<float> v;
    f->sample(g, 1e30, v);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                ASSERT_NEAR(v[g.index(i, j, k)], length(g.point(i, j, k)) - 0.5, g.h);
}

TEST(VolumeSurface, CavitiesCountAsInside) {
    // A hollow shell (0.15 of material, then nothing): its outer surface is the
    // r = 0.5 sphere, and the empty core is inside it.
    Scene s;
    LayeredVolume a;
    a.field = make_sphere({0, 0, 0}, 0.5);
    a.interior = {layer(0, 0.15), fill(kNoMaterial)};
    s.precedence = {a};
    EXPECT_EQ(s.label({0, 0, 0}), kNoMaterial);
    FieldPtr f = make_volume_surface_field(s);
    EXPECT_NEAR(f->eval({0, 0, 0}), -0.5, 0.05);
    EXPECT_NEAR(f->eval({0.8, 0, 0}), 0.3, 0.05);
    EXPECT_NEAR(f->eval({0, 0.5, 0}), 0.0, 0.03);
}

TEST(VolumeSurface, WrappingLayerAroundProtrudingInnerVolume) {
    // Figure 2c: precedence { inner volumes..., a volume on this surface with a
    // 0.1 exterior layer }. The inner materials stay; the wrapper is the union
    // of the balls grown by 0.1 minus the balls (volume by the lens formula).
    TwoBalls balls({-0.25, 0, 0}, {0.3, 0.05, 0}, 0.45);
    Scene inner = two_ball_scene(balls);
    Scene scene = inner;
    LayeredVolume wrap;
    wrap.name = "wrap";
    VolumeSurfaceOptions opt;
    opt.resolution = 64;
    wrap.field = make_volume_surface_field(inner, opt);
    wrap.exterior = {layer(5, 0.1)};
    scene.precedence.push_back(wrap);
    double d = length(balls.c1 - balls.c2);
    auto ball = [](double r) { return 4.0 / 3.0 * kPi * r * r * r; };
    auto lens = [&](double r) { return kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0; };
    auto union_volume = [&](double r) { return 2 * ball(r) - lens(r); };
    std::uint64_t state = 77;
    auto uni = [&] {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
    };
    Box box{{-0.85, -0.6, -0.6}, {0.9, 0.65, 0.6}};
    Vec3 sz = box.size();
    const int n = 100000;
    int hits[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < n; ++i) {
        Vec3 p{box.lo.x + sz.x * uni(), box.lo.y + sz.y * uni(), box.lo.z + sz.z * uni()};
        MaterialId m = scene.label(p);
        if (m >= 0) ++hits[m];
    }
    double vol = sz.x * sz.y * sz.z;
    double got = hits[5] * vol / n, expect = union_volume(0.55) - union_volume(0.45);
    double sigma = std::sqrt(expect / vol * (1 - expect / vol) / n) * vol;
    // Monte Carlo error plus the lattice's interpolation error (a fraction of a cell over the area).
    EXPECT_NEAR(got, expect, 4 * sigma + 0.02 * expect);
    EXPECT_NEAR(hits[0] * vol / n, ball(0.45), 4 * std::sqrt(ball(0.45) / n * vol));
}

// The lattice model of `scene` at `resolution` cells (h: its spacing).
TetModel mesh_scene(const Scene& scene, int resolution, double* h = nullptr) {
    SamplingOptions so;
    so.resolution = resolution;
    LatticeOptions lo;
    lo.progress = false;
    SampledScene sampled = sample_scene(scene, so);
    if (h) *h = sampled.grid.h;
    return mesh_lattice(sampled, scene.materials, lo);
}

// Figure 2c meshed: the balls, then a wrapper of 0.1 on their union's
// surface. The wrapper's level 0 and the balls' surfaces come from different
// samples; as two cuts they left slivers of air between them (thousands of
// faces of "boundary" inside the model on almond_candy_2) and needle tets.
TetModel mesh_wrapped_balls(const TwoBalls& balls, bool wraps_inner) {
    Scene scene = two_ball_scene(balls);
    LayeredVolume wrap;
    wrap.name = "wrap";
    wrap.field = make_volume_surface_field(scene);
    wrap.exterior = {layer(2, 0.1)};
    wrap.wraps_inner = wraps_inner;
    scene.precedence.push_back(wrap);
    scene.materials.add(Material{"a"});
    scene.materials.add(Material{"b"});
    scene.materials.add(Material{"wrap"});
    return mesh_scene(scene, 36);
}

TEST(VolumeSurface, WrapperMeetsTheInnerVolumesWithoutAGap) {
    TwoBalls balls({-0.25, 0, 0}, {0.3, 0.05, 0}, 0.45);
    const TetModel m = mesh_wrapped_balls(balls, true);
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    // Outside the union its signed distance is the smaller of the balls':
    // every face of the visible boundary lies on the wrapper's outside,
    // 0.1 from the balls (none inside: no air between balls and wrapper).
    const double h = 1.8 / 36;
    double worst = 0;
    int inner_faces = 0;
    for (const BoundaryTriangle& b : m.boundary) {
        Vec3 c = (m.positions[b.v[0]] + m.positions[b.v[1]] + m.positions[b.v[2]]) * (1.0 / 3);
        double d = std::min(length(c - balls.c1), length(c - balls.c2)) - balls.r;
        worst = std::max(worst, std::fabs(d - 0.1));
        if (d < 0.05) ++inner_faces;
    }
    EXPECT_EQ(inner_faces, 0);
    EXPECT_LT(worst, 0.25 * h);
    // Volumes: each ball keeps its own (a has precedence), the wrapper is the
    // grown union minus the union.
    double vol[3] = {0, 0, 0};
    for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
    double d = length(balls.c1 - balls.c2);
    auto ball = [](double r) { return 4.0 / 3.0 * kPi * r * r * r; };
    auto lens = [&](double r) { return kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0; };
    auto union_volume = [&](double r) { return 2 * ball(r) - lens(r); };
    EXPECT_NEAR(vol[0] / ball(0.45), 1.0, 0.01);
    EXPECT_NEAR(vol[2] / (union_volume(0.55) - union_volume(0.45)), 1.0, 0.015);
    // Without the rule (two cuts a hair apart) the same scene has air inside.
    const TetModel apart = mesh_wrapped_balls(balls, false);
    int apart_inner = 0;
    for (const BoundaryTriangle& b : apart.boundary) {
        Vec3 c = (apart.positions[b.v[0]] + apart.positions[b.v[1]] + apart.positions[b.v[2]]) * (1.0 / 3);
        if (std::min(length(c - balls.c1), length(c - balls.c2)) - balls.r < 0.05) ++apart_inner;
    }
    EXPECT_GT(apart_inner, 0);
    EXPECT_GT(measure_quality(m).min_dihedral_deg, measure_quality(apart).min_dihedral_deg);
}

// A hollow shell wrapped: the shell (0.5 .. 0.54, thinner than the
// wrapper's 2 h reach below its level 0) keeps its hollow, which is a
// cavity of the inner volume, inside the surface the wrapper wraps. Before
// the wrapper skipped cavities it lined the hollow with its material (the
// lumpy candy's foil covered 92 % of the candy's inner surface).
TetModel mesh_wrapped_shell(bool skip_cavities, double* h_out) {
    Scene scene;
    LayeredVolume shell;
    shell.name = "shell";
    shell.field = make_sphere({0, 0, 0}, 0.5);
    shell.exterior = {layer(0, 0.04)};
    scene.precedence = {shell};
    LayeredVolume wrap;
    wrap.name = "wrap";
    wrap.field = make_volume_surface_field(scene);
    wrap.exterior = {layer(1, 0.15)};
    wrap.wraps_inner = true;
    wrap.wrapped = skip_cavities ? 1 : 0;
    scene.precedence.push_back(wrap);
    scene.materials.add(Material{"shell"});
    scene.materials.add(Material{"wrap"});
    return mesh_scene(scene, 36, h_out);
}

TEST(VolumeSurface, WrapperLeavesTheInnerVolumesCavitiesEmpty) {
    double h = 0;
    const TetModel m = mesh_wrapped_shell(true, &h);
    ASSERT_GT(2 * h, 0.04);  // the case: the shell is thinner than the gap range
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    auto ball = [](double r) { return 4.0 / 3.0 * kPi * r * r * r; };
    double vol[2] = {0, 0};
    double deepest_wrap = 1e300;
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        vol[m.tet_material[t]] += m.tet_volume(t);
        const Tet& q = m.tets[t];
        Vec3 c = (m.positions[q[0]] + m.positions[q[1]] + m.positions[q[2]] + m.positions[q[3]]) * 0.25;
        if (m.tet_material[t] == 1) deepest_wrap = std::min(deepest_wrap, length(c));
    }
    // no wrapper inside the shell's outer surface (0.54), up to the lattice's interpolation
    EXPECT_GT(deepest_wrap, 0.54 - 0.5 * h);
    EXPECT_NEAR(vol[0] / (ball(0.54) - ball(0.5)), 1.0, 0.03);
    // (0.3 % measured; 2.1 % when the band started from the axis crossings
    // alone, which overestimate distances to the curved shell)
    EXPECT_NEAR(vol[1] / (ball(0.69) - ball(0.54)), 1.0, 0.01);
    // the hollow is a hole: every boundary face inside r = 0.52 is the shell's
    int inner_faces = 0, inner_wrap_faces = 0;
    for (const BoundaryTriangle& b : m.boundary) {
        Vec3 c = (m.positions[b.v[0]] + m.positions[b.v[1]] + m.positions[b.v[2]]) * (1.0 / 3);
        if (length(c) < 0.52) {
            ++inner_faces;
            if (m.tet_material[b.tet] == 1) ++inner_wrap_faces;
        }
    }
    EXPECT_GT(inner_faces, 1000);
    EXPECT_EQ(inner_wrap_faces, 0);
    // Without the cavity rule the wrapper lines the hollow.
    const TetModel lined = mesh_wrapped_shell(false, &h);
    double lining = 0;
    for (int32_t t = 0; t < lined.num_tets(); ++t) {
        const Tet& q = lined.tets[t];
        Vec3 c = (lined.positions[q[0]] + lined.positions[q[1]] + lined.positions[q[2]] + lined.positions[q[3]]) * 0.25;
        if (lined.tet_material[t] == 1 && length(c) < 0.5) lining += lined.tet_volume(t);
    }
    EXPECT_GT(lining, 0.1 * (ball(0.5) - ball(0.5 - 2 * h + 0.04)));
}

TEST(VolumeSurface, RejectsEmptyOrUnboundedInner) {
    EXPECT_THROW(make_volume_surface_field(Scene{}), RuntimeError);
    Scene s;
    LayeredVolume p;
    p.field = make_plane({0, 0, 0}, {0, 1, 0});
    p.interior = {fill(0)};
    s.precedence = {p};
    EXPECT_THROW(make_volume_surface_field(s), RuntimeError);
}

}  // namespace
}  // namespace strata
