// Hidden procedural features (runtime/procedural_features.h) as the lattice
// mesher reports them: parallel slabs of a known width w across a box filled
// by one procedural layer, on a BCC lattice whose edges have known
// directions, so the narrowest chord any edge can have through a slab is
// w / max |n . d| over the edge directions d -- computed here from the
// geometry alone.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "runtime/lattice_mesher.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;
const double inf = INFINITY;

constexpr int kCells = 12;        // lattice cells per axis over [-1, 1]^3
constexpr double kHalf = 1.0;
constexpr MaterialId kMatrix = 0, kSlab = 1;

// The slabs' unit normal: tilted, so no lattice edge crosses them square on.
Vec3 slab_normal() { return normalize(Vec3{1.0, 0.3, 0.2}); }

// Material kSlab in slabs {x : frac((n . x - 0.013) / period) < w / period}.
Substance slabs(double w, double period) {
    Substance s;
    const Vec3 n = slab_normal();
    s.procedural = [n, w, period](const Vec3& p) {
        const double u = (dot(n, p) - 0.013) / period;
        return (u - std::floor(u)) * period < w ? kSlab : kMatrix;
    };
    s.procedural_name = "SLABS";
    return s;
}

// Meshes the box as one procedural layer (tagged origin 7) and returns the
// detector's record for it.
ProceduralFeatureStats scan(double w, double period, int threads = 0) {
    std::unique_ptr<tbb::global_control> gc;
    if (threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    SampledScene s;
    s.grid = cube_grid(kHalf, kCells);
    LayerRange r{-inf, 0.0, slabs(w, period)};
    r.origin = 7;
    s.volumes.push_back(sample(s.grid, "box", [](const Vec3&) { return -1.0; }, {r}));
    LatticeStats st;
    mesh_lattice(s, table({"matrix", "slab"}), quiet_lattice(), &st);
    EXPECT_EQ(st.procedural_features.size(), 1u);
    return st.procedural_features.empty() ? ProceduralFeatureStats{} : st.procedural_features[0];
}

// The narrowest chord through a slab of width w along a BCC lattice edge:
// the edges run along the axes (corner-corner, centre-centre), along the
// cube diagonals (corner-centre) and, on the lattice's boundary faces, along
// the face diagonals.
double narrowest_chord(double w) {
    const Vec3 n = slab_normal();
    double best = 0;
    for (Vec3 d : {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}})
        best = std::max(best, std::abs(dot(n, d)));
    for (int sy : {-1, 1})
        for (int sz : {-1, 1}) best = std::max(best, std::abs(dot(n, normalize(Vec3{1.0, double(sy), double(sz)}))));
    for (int s : {-1, 1})
        for (Vec3 d : {Vec3{1.0, double(s), 0}, Vec3{1.0, 0, double(s)}, Vec3{0, 1.0, double(s)}})
            best = std::max(best, std::abs(dot(n, normalize(d))));
    return w / best;
}

TEST(ProceduralFeatures, SlabsThinnerThanTheSpacingAreFoundWithTheirWidth) {
    const double h = 2 * kHalf / kCells, w = 0.2 * h;
    const ProceduralFeatureStats f = scan(w, 2.7 * h);
    EXPECT_EQ(f.origin, 7);
    EXPECT_EQ(f.function, "SLABS");
    EXPECT_GT(f.edges, 0u);
    EXPECT_GT(f.edges_checked, 0u);
    EXPECT_LE(f.edges_checked, f.edges);
    // a slab 0.2 h wide in a period of 2.7 h: some edges straddle one
    EXPECT_GT(f.edges_hidden, f.edges / 100);
    EXPECT_LT(f.edges_hidden, f.edges_checked);
    EXPECT_EQ(f.outer, kMatrix);
    EXPECT_EQ(f.hidden, kSlab);
    // no chord can be narrower than the slab's narrowest chord along an
    // edge direction; many x edges straddle a slab, so that one is found
    // (to the bisection's 2^-20 of an edge)
    const double expect = narrowest_chord(w);
    EXPECT_GT(expect, w);
    EXPECT_GE(f.narrowest, expect - 1e-5 * h);
    EXPECT_LE(f.narrowest, expect + 1e-5 * h);
    // and so is the feature's width (a low quantile of its chords): plane
    // slabs have no corners to clip
    EXPECT_EQ(f.pair_edges, f.edges_hidden);
    EXPECT_GE(f.width, expect - 1e-5 * h);
    EXPECT_LE(f.width, expect + 1e-5 * h);
    // an edge hiding a slab is longer than its chord, and its length /
    // chord is its extent across the slabs over w: at most that of the
    // boundary faces' diagonals, (n_x + n_y) h; the x edges (h n_x) are
    // far more numerous, and no other interior edge reaches across as far,
    // so the high quantile is theirs
    const Vec3 nn = slab_normal();
    EXPECT_GT(f.finer, 1.0);
    EXPECT_LE(f.finer, (nn.x + nn.y) * h / w * (1 + 1e-5));
    EXPECT_NEAR(f.finer, nn.x * h / w, 1e-4 * nn.x * h / w);
    // the chord's midpoint lies inside a slab
    const Vec3 n = slab_normal();
    const double u = (dot(n, f.where) - 0.013) / (2.7 * h);
    EXPECT_LT((u - std::floor(u)) * 2.7 * h, w);
    EXPECT_TRUE(f.where.x >= -kHalf && f.where.x <= kHalf && f.where.y >= -kHalf && f.where.y <= kHalf);
    // the BCC lattice's longest edges are the diagonals of its boundary
    // faces (bcc_lattice.h), sqrt(2) h long; the layer fills the box
    EXPECT_NEAR(f.longest_edge, std::sqrt(2.0) * h, 1e-12);
    EXPECT_GT(f.seconds, 0.0);
}

TEST(ProceduralFeatures, SlabsWiderThanTheLongestEdgeAreNeverHidden) {
    // an edge with both ends outside a slab on opposite sides is longer than
    // the slab is wide: with slabs, and the gaps between them, wider than
    // every edge (sqrt(2) h, see above), nothing is lost
    const double h = 2 * kHalf / kCells, longest = std::sqrt(2.0) * h;
    for (double w : {2.0 * h, 1.05 * longest}) {
        const ProceduralFeatureStats f = scan(w, 2 * w + 0.1 * h);
        EXPECT_NEAR(f.longest_edge, longest, 1e-12);
        EXPECT_GT(f.edges_checked, 0u);
        EXPECT_EQ(f.edges_hidden, 0u) << "w = " << w / h << " h, at (" << f.where.x << ", " << f.where.y << ", "
                                      << f.where.z << ")";
        EXPECT_EQ(f.width, 0.0);
        EXPECT_EQ(f.narrowest, 0.0);
        EXPECT_EQ(f.pair_edges, 0u);
    }
}

TEST(ProceduralFeatures, SameResultForAnyThreadCount) {
    const double h = 2 * kHalf / kCells;
    const ProceduralFeatureStats a = scan(0.15 * h, 1.9 * h, 1), b = scan(0.15 * h, 1.9 * h, 2);
    ASSERT_GT(a.edges_hidden, 0u);
    EXPECT_EQ(a.edges, b.edges);
    EXPECT_EQ(a.edges_checked, b.edges_checked);
    EXPECT_EQ(a.edges_hidden, b.edges_hidden);
    EXPECT_EQ(a.width, b.width);
    EXPECT_TRUE(a.where == b.where);
    EXPECT_EQ(a.outer, b.outer);
    EXPECT_EQ(a.hidden, b.hidden);
    EXPECT_EQ(a.longest_edge, b.longest_edge);
    EXPECT_EQ(a.narrowest, b.narrowest);
    EXPECT_EQ(a.pair_edges, b.pair_edges);
    EXPECT_EQ(a.finer, b.finer);
}

}  // namespace
}  // namespace strata
