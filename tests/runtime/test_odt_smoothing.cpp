// smooth_interior_vertices: on the warped lattice of the nested spheres the
// vertices on no interface move, the interfaces, the boundary, the tets and
// every material's volume stay exactly as they were, no extreme of the
// shape measures gets worse and the mean radius ratio rises; the result is
// the same on one thread as on two; the moves are those the rule in
// odt_smoothing.h defines, with every star measured afresh; and a
// displaced centre vertex of a symmetric star moves back towards the centre. Which vertices may move is
// worked out here from the faces, independently of the runtime.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/model_check.h"
#include "runtime/odt_smoothing.h"
#include "runtime/smoothing_tet_shape.h"
#include "runtime/tet_quality.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;

// Vertices of a face that is on the boundary or between two materials,
// found by matching sorted faces (no use of the model's neighbours).
std::set<int32_t> interface_vertices(const TetModel& m) {
    std::map<std::array<int32_t, 3>, std::vector<MaterialId>> faces;
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) faces[sorted_face(m.tets[t], f)].push_back(m.tet_material[t]);
    std::set<int32_t> out;
    for (const auto& [key, mats] : faces)
        if (mats.size() == 1 || mats[0] != mats[1]) out.insert(key.begin(), key.end());
    return out;
}

TEST(OdtSmoothing, MovesOnlyVerticesOnNoInterfaceAndNeverWorsensTheExtremes) {
    const TetModel before = mesh_lattice(nested_layers(20), table({"crust", "mantle", "core"}), quiet_lattice());
    TetModel m = before;
    const std::set<int32_t> fixed = interface_vertices(before);
    std::set<int32_t> used;
    for (const Tet& t : before.tets) used.insert(t.begin(), t.end());

    const OdtSmoothingStats st = smooth_interior_vertices(m);
    EXPECT_EQ(st.candidates, used.size() - fixed.size());
    EXPECT_GT(st.moves, st.candidates / 10);

    // the tets, their materials and every vertex on an interface or the
    // boundary are exactly as before; only the others moved
    EXPECT_EQ(m.tets, before.tets);
    EXPECT_EQ(m.tet_material, before.tet_material);
    ASSERT_EQ(m.positions.size(), before.positions.size());
    std::size_t moved = 0;
    for (int32_t v = 0; v < m.num_vertices(); ++v) {
        const bool same = m.positions[v].x == before.positions[v].x && m.positions[v].y == before.positions[v].y &&
                          m.positions[v].z == before.positions[v].z;
        if (fixed.count(v)) {
            EXPECT_TRUE(same) << "interface vertex " << v << " moved";
        }
        moved += !same;
    }
    EXPECT_GT(moved, 0u);
    EXPECT_LE(moved, st.moves);

    // volumes: the union of a moved vertex's tets is unchanged
    const std::vector<double> v0 = material_volumes(before), v1 = material_volumes(m);
    for (std::size_t i = 0; i < v0.size(); ++i) EXPECT_NEAR(v1[i], v0[i], 1e-12 * v0[i]) << "material " << i;

    const ModelCheck check = check_model(m);
    EXPECT_TRUE(check.conforming());
    EXPECT_EQ(check.nonpositive_tets, 0u);
    const QualityStats q0 = measure_quality(before), q1 = measure_quality(m);
    EXPECT_GE(q1.min_dihedral_deg, q0.min_dihedral_deg);
    EXPECT_LE(q1.max_dihedral_deg, q0.max_dihedral_deg);
    EXPECT_GE(q1.min_radius_ratio, q0.min_radius_ratio);
    EXPECT_GT(q1.mean_radius_ratio, q0.mean_radius_ratio + 0.003);
    EXPECT_NEAR(st.mean_radius_ratio_before, q0.mean_radius_ratio, 1e-9);
    EXPECT_NEAR(st.mean_radius_ratio_after, q1.mean_radius_ratio, 1e-9);
    // no tet turned bad
    EXPECT_LE(survey_bad_tets(m, 12, 162).count, survey_bad_tets(before, 12, 162).count);
}

TEST(OdtSmoothing, GivesTheSameModelOnOneThreadAsOnTwo) {
    const TetModel lattice = mesh_lattice(nested_layers(16), table({"crust", "mantle", "core"}), quiet_lattice());
    TetModel one = lattice, two = lattice;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        smooth_interior_vertices(one);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        smooth_interior_vertices(two);
    }
    ASSERT_EQ(one.positions.size(), two.positions.size());
    for (std::size_t v = 0; v < one.positions.size(); ++v) {
        ASSERT_EQ(one.positions[v].x, two.positions[v].x) << v;
        ASSERT_EQ(one.positions[v].y, two.positions[v].y) << v;
        ASSERT_EQ(one.positions[v].z, two.positions[v].z) << v;
    }
}

// One sweep of the rule in odt_smoothing.h, written plainly: greedy colours
// in vertex order, classes one after another, and every star measured
// afresh from the current positions at every try, with no shortcut. It
// shares only the per-tet measure with the runtime, which keeps its tets'
// shapes between tries and stops a try at its first worse tet: those
// shortcuts must not change a single decision.
struct ReferenceSweep {
    TetModel model;
    std::size_t moves = 0;
};

ReferenceSweep reference_sweep(TetModel m, double settled_rr, double below_deg = 12, double above_deg = 162) {
    const int32_t nv = m.num_vertices();
    std::vector<std::vector<int32_t>> star(static_cast<std::size_t>(nv));
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int32_t x : m.tets[t]) star[x].push_back(t);
    const std::set<int32_t> fixed = interface_vertices(m);
    const double cos_below = std::cos(below_deg * M_PI / 180), cos_above = std::cos(above_deg * M_PI / 180);
    struct Measure {
        bool valid = true;
        double cos_smallest = -INFINITY, cos_largest = INFINITY, min_rr = INFINITY, sum_rr = 0, vol6 = 0;
        int outside = 0;
        Vec3 odt{0, 0, 0};
    };
    auto measure = [&](int32_t v, const Vec3& at) {
        Measure s;
        Vec3 sum{0, 0, 0};
        for (int32_t t : star[v]) {
            Vec3 p[4];
            for (int i = 0; i < 4; ++i) p[i] = m.tets[t][i] == v ? at : m.positions[m.tets[t][i]];
            const detail::TetShape k = detail::tet_shape(p[0], p[1], p[2], p[3]);
            if (!k.ok) {
                s.valid = false;
                return s;
            }
            s.vol6 += k.vol6;
            sum = sum + k.odt;
            s.min_rr = std::min(s.min_rr, k.rr);
            s.cos_smallest = std::max(s.cos_smallest, k.cos_small);
            s.cos_largest = std::min(s.cos_largest, k.cos_large);
            s.sum_rr += k.rr;
            s.outside += k.cos_small > cos_below || k.cos_large < cos_above;
        }
        if (s.vol6 > 0) s.odt = sum / s.vol6;
        return s;
    };
    std::vector<int> colour(static_cast<std::size_t>(nv), -1);
    int classes = 0;
    for (int32_t v = 0; v < nv; ++v) {
        if (star[v].empty() || fixed.count(v)) continue;
        // a star settled as the sweep starts, or not valid, is not tried
        const Measure start = measure(v, m.positions[v]);
        if (!start.valid || start.min_rr >= settled_rr) continue;
        std::set<int> taken;
        for (int32_t t : star[v])
            for (int32_t x : m.tets[t])
                if (x != v && colour[x] >= 0) taken.insert(colour[x]);
        int c = 0;
        while (taken.count(c)) ++c;
        colour[v] = c;
        classes = std::max(classes, c + 1);
    }
    ReferenceSweep out;
    for (int c = 0; c < classes; ++c)
        for (int32_t v = 0; v < nv; ++v) {
            if (colour[v] != c) continue;
            const Vec3 from = m.positions[v];
            const Measure was = measure(v, from);
            const double volume = was.vol6 / 6;
            if (!was.valid || !(volume > 0) || was.min_rr >= settled_rr ||
                !(length(was.odt - from) > 1e-6 * std::cbrt(volume)))
                continue;
            for (double step : {1.0, 0.5, 0.25}) {
                const Vec3 p = from + (was.odt - from) * step;
                const Measure now = measure(v, p);
                if (now.valid && now.min_rr >= was.min_rr && now.sum_rr > was.sum_rr + 1e-12 * (1 + was.sum_rr) &&
                    now.cos_smallest <= was.cos_smallest && now.cos_largest >= was.cos_largest &&
                    now.outside <= was.outside) {
                    m.positions[v] = p;
                    ++out.moves;
                    break;
                }
            }
        }
    out.model = std::move(m);
    return out;
}

TEST(OdtSmoothing, MakesTheMovesItsRuleDefinesWithEveryStarMeasuredAfresh) {
    // at the default threshold for settled stars, and with every star tried
    // (1: no star's worst radius ratio reaches it)
    for (const double settled : {OdtSmoothingOptions{}.settled_radius_ratio, 1.0}) {
        for (int cells : {16, 20}) {
            const TetModel lattice =
                mesh_lattice(nested_layers(cells), table({"crust", "mantle", "core"}), quiet_lattice());
            const ReferenceSweep ref = reference_sweep(lattice, settled);
            TetModel m = lattice;
            OdtSmoothingOptions o;
            o.settled_radius_ratio = settled;
            const OdtSmoothingStats st = smooth_interior_vertices(m, o);
            const std::string at = std::to_string(cells) + " cells, settled at " + std::to_string(settled);
            ASSERT_GT(ref.moves, 100u) << at;
            EXPECT_EQ(st.moves, ref.moves) << at;
            ASSERT_EQ(m.positions.size(), ref.model.positions.size());
            std::size_t differ = 0;
            for (std::size_t v = 0; v < m.positions.size(); ++v)
                differ += m.positions[v].x != ref.model.positions[v].x ||
                          m.positions[v].y != ref.model.positions[v].y || m.positions[v].z != ref.model.positions[v].z;
            EXPECT_EQ(differ, 0u) << at;
        }
    }
}

// The model's spatial index, built before the smoothing, answers for the
// moved positions after it (the smoothing drops the stale grids).
TEST(OdtSmoothing, SpatialQueriesSeeTheMovedVertices) {
    TetModel m = mesh_lattice(nested_layers(16), table({"crust", "mantle", "core"}), quiet_lattice());
    const TetModel before = m;
    (void)m.vertices_in_sphere({0, 0, 0}, 0.1);  // builds the grids
    ASSERT_GT(smooth_interior_vertices(m).moves, 0u);
    std::size_t checked = 0;
    for (int32_t v = 0; v < m.num_vertices() && checked < 200; ++v) {
        if (length(m.positions[v] - before.positions[v]) < 1e-3) continue;
        ++checked;
        const std::vector<int32_t> near = m.vertices_in_sphere(m.positions[v], 1e-9);
        EXPECT_EQ(near, std::vector<int32_t>{v}) << "vertex " << v;
    }
    EXPECT_GT(checked, 20u);
}

// A regular octahedron around one vertex: the optimal Delaunay position of
// the centre is the octahedron's centre, by symmetry. Displaced, the centre
// moves back towards it, and the eight tets get rounder.
TEST(OdtSmoothing, MovesADisplacedCentreTowardsItsSymmetricPosition) {
    TetModel m;
    m.materials = table({"a"});
    m.positions = {{0.17, -0.11, 0.07}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int sx : {1, 2})
        for (int sy : {3, 4})
            for (int sz : {5, 6}) {
                Tet t{0, sx, sy, sz};
                if (signed_volume(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]) < 0)
                    std::swap(t[2], t[3]);
                m.tets.push_back(t);
            }
    m.tet_material.assign(m.tets.size(), 0);
    m.rebuild_adjacency();
    const double rr0 = measure_quality(m).mean_radius_ratio;
    const double d0 = length(m.positions[0]);
    OdtSmoothingOptions o;
    o.sweeps = 3;
    const OdtSmoothingStats st = smooth_interior_vertices(m, o);
    EXPECT_EQ(st.candidates, 1u);
    EXPECT_GE(st.moves, 1u);
    EXPECT_LT(length(m.positions[0]), 0.5 * d0);
    EXPECT_GT(measure_quality(m).mean_radius_ratio, rr0);
    for (int v = 1; v < 7; ++v) EXPECT_EQ(length(m.positions[v]), 1.0);
}

// scan_tet_shapes measures every tet once for both the repair's question
// and the smoothing: smoothing from its shapes gives the same model, byte
// for byte, as smoothing that measures the tets itself; and a scan that
// found a bad tet holds no shapes (the smoothing measures afresh).
TEST(OdtSmoothing, FromAScanGivesTheSameModel) {
    const MaterialTable mt = table({"crust", "mantle", "core"});
    LatticeOptions unwarped = quiet_lattice();
    unwarped.warp = 0;  // cut only: slivers, so bad tets
    for (const LatticeOptions& lo : {quiet_lattice(), unwarped}) {
        const TetModel lattice = mesh_lattice(nested_layers(20), mt, lo);
        ImproveOptions io;
        io.repair_below_dihedral_deg = 12, io.repair_above_dihedral_deg = 162;
        const bool bad = scan_dihedrals(lattice, io).bad > 0;
        EXPECT_EQ(bad, lo.warp == 0) << "the warped spheres have no bad tet; the cut ones have";
        TetModel plain = lattice, scanned = lattice;
        const OdtSmoothingStats a = smooth_interior_vertices(plain);
        TetShapeScan scan = scan_tet_shapes(scanned, 12, 162);
        EXPECT_EQ(scan.bad() > 0, bad);
        const OdtSmoothingStats b = smooth_interior_vertices(scanned, {}, std::move(scan));
        EXPECT_GT(a.moves, 100u);
        EXPECT_EQ(a.moves, b.moves);
        ASSERT_EQ(plain.positions.size(), scanned.positions.size());
        for (std::size_t v = 0; v < plain.positions.size(); ++v) ASSERT_EQ(plain.positions[v], scanned.positions[v]) << v;
    }
}

// The scan's shortcut (a tet clearly inside the bounds by its own cosines
// is not tested) decides as the repair's scan does right at a bound: a
// pyramid over a triangle whose base dihedral angles are 12 degrees, its
// apex raised and lowered by a few ulps and by 1e-8 of its height.
TEST(OdtSmoothing, AScanCountsBadTetsAsTheRepairsScanAtTheBound) {
    const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, 0.8, 0};
    auto pyramid = [&](double z) {
        TetModel m;
        m.materials = table({"a"});
        m.positions = {a, b, c, {0.5, 0.3, z}};
        m.tets = {{0, 1, 2, 3}};
        m.tet_material = {0};
        m.rebuild_adjacency();
        return m;
    };
    auto min_dihedral = [&](double z) {
        const TetModel m = pyramid(z);
        return measure_quality(m).min_dihedral_deg;
    };
    // the height whose smallest dihedral angle is 12 degrees (it rises with z)
    double lo = 1e-3, hi = 1;
    ASSERT_LT(min_dihedral(lo), 12);
    ASSERT_GT(min_dihedral(hi), 12);
    for (int i = 0; i < 200; ++i) (min_dihedral(0.5 * (lo + hi)) < 12 ? lo : hi) = 0.5 * (lo + hi);
    ASSERT_LT(measure_quality(pyramid(hi)).max_dihedral_deg, 162) << "only the smallest angle is at a bound";
    ImproveOptions io;
    io.repair_below_dihedral_deg = 12, io.repair_above_dihedral_deg = 162;
    int bad = 0, good = 0;
    for (double f : {-1e-8, -4e-16, -2e-16, 0.0, 2e-16, 4e-16, 1e-8}) {
        const TetModel m = pyramid(hi * (1 + f));
        const std::size_t want = scan_dihedrals(m, io).bad;
        EXPECT_EQ(scan_tet_shapes(m, 12, 162).bad(), want) << "height " << hi << " * (1 + " << f << ")";
        (want ? bad : good) += 1;
    }
    EXPECT_GT(bad, 0);
    EXPECT_GT(good, 0);
}

}  // namespace
}  // namespace strata
