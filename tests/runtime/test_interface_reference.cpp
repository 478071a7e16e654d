// The repair's reference interfaces (runtime/interface_reference.h): nearest
// distances against a brute-force scan of the triangles, and the threshold
// test `within` against the distance it short-cuts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "runtime/interface_reference.h"
#include "runtime/point_triangle.h"

namespace strata::improve {
namespace {

TEST(InterfaceReference, DistanceAndWithinAgreeWithABruteForceScan) {
    // small triangles scattered in a unit box, two labels
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0), s(-0.06, 0.06);
    std::vector<Vec3> pos;
    std::vector<IFace> faces;
    for (int i = 0; i < 600; ++i) {
        const Vec3 c{u(rng), u(rng), u(rng)};
        const int32_t base = static_cast<int32_t>(pos.size());
        for (int k = 0; k < 3; ++k) pos.push_back(c + Vec3{s(rng), s(rng), s(rng)});
        faces.push_back({{base, base + 1, base + 2}, make_label(i % 2, kNoMaterial)});
    }
    const double h = 0.05, reach = 0.08;
    InterfaceReference ref;
    ref.build(pos, faces, h, reach);
    int near = 0, far = 0;
    for (int q = 0; q < 3000; ++q) {
        const Vec3 p{u(rng) * 1.2 - 0.1, u(rng) * 1.2 - 0.1, u(rng) * 1.2 - 0.1};
        const Label label = make_label(q % 2, kNoMaterial);
        double brute = INFINITY;
        for (const IFace& f : faces)
            if (f.label == label)
                brute = std::min(brute, length(closest_on_triangle(p, pos[f.v[0]], pos[f.v[1]], pos[f.v[2]]).point - p));
        const double d = ref.distance(p, label);
        if (brute <= reach) {
            EXPECT_DOUBLE_EQ(d, brute) << q;
            ++near;
        } else {
            EXPECT_EQ(d, INFINITY) << q << ": " << brute;
            ++far;
        }
        // within(d) is distance <= d, for thresholds below, at and beyond the reach
        for (double t : {0.005, 0.02, brute, reach, 2 * reach})
            EXPECT_EQ(ref.within(p, label, t), d <= t) << q << " at " << t << ": distance " << d;
    }
    // both cases occur
    EXPECT_GT(near, 300);
    EXPECT_GT(far, 300);
}

}  // namespace
}  // namespace strata::improve
