// The adaptive lattice's accuracy chosen for a tet count
// (runtime/lattice_for_count.h): the lattice it returns is the one its
// accuracy gives, with at least the target and close to it, conforming,
// the same for any thread count; where the user set an accuracy, or the
// lattice is not adaptive, or already small enough, the lattice as asked.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "runtime/lattice_for_count.h"
#include "runtime/lattice_mesher.h"
#include "tet_test_util.h"

namespace strata::test {
namespace {

LatticeOptions adaptive_quiet() {
    LatticeOptions o = quiet_lattice();
    o.adaptive = true;
    return o;
}

bool same_model(const TetModel& a, const TetModel& b) {
    return a.tets == b.tets && a.positions == b.positions && a.tet_material == b.tet_material;
}

TEST(LatticeForCount, ChoosesTheCoarsestAccuracyWhoseLatticeHasTheTarget) {
    const SampledScene scene = nested_layers(24);
    const MaterialTable materials = table({"crust", "mantle", "core"});
    const TetModel fine = mesh_lattice(scene, materials, adaptive_quiet());
    for (double fraction : {0.5, 0.3}) {
        const std::size_t target = static_cast<std::size_t>(fraction * fine.tets.size());
        CountSearch search;
        LatticeStats stats;
        const TetModel m = mesh_lattice_for_count(scene, materials, adaptive_quiet(), target, &stats, &search);
        SCOPED_TRACE("target " + std::to_string(target));
        EXPECT_EQ(search.first_tets, fine.tets.size());
        ASSERT_GT(search.accuracy, 0);
        EXPECT_GE(m.tets.size(), target);
        EXPECT_LE(search.lattices, 12);
        EXPECT_EQ(stats.min_accuracy, search.accuracy);
        // it is the lattice that accuracy gives, and a proper mesh
        LatticeOptions o = adaptive_quiet();
        o.adaptive_accuracy = search.accuracy;
        EXPECT_TRUE(same_model(m, mesh_lattice(scene, materials, o)));
        // and the coarsest with the target: unless the search stopped within
        // the slack, 5 % more accuracy gives fewer tets than the target (the
        // spheres' counts fall in steps, a whole band of cells coarsening at
        // one accuracy: 24 cells, 78 k tets up to 0.05 h, 36 k at 0.08 h)
        if (static_cast<double>(m.tets.size()) > kCountSlack * static_cast<double>(target)) {
            LatticeOptions coarser = o;
            coarser.adaptive_accuracy = 1.05 * search.accuracy;
            EXPECT_LT(mesh_lattice(scene, materials, coarser).tets.size(), target);
        }
        EXPECT_EQ(conformity_problems(m), "");
        // the volumes stay near the analytic shells' (coarse tets away from the interfaces only)
        EXPECT_LT(nested_volume_error(m), 0.02);
    }
}

TEST(LatticeForCount, GivesTheSameLatticeForAnyThreadCount) {
    const SampledScene scene = nested_layers(20);
    const MaterialTable materials = table({"crust", "mantle", "core"});
    const std::size_t target = mesh_lattice(scene, materials, adaptive_quiet()).tets.size() / 3;
    TetModel one;
    CountSearch s1, s2;
    {
        tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = mesh_lattice_for_count(scene, materials, adaptive_quiet(), target, nullptr, &s1);
    }
    const TetModel all = mesh_lattice_for_count(scene, materials, adaptive_quiet(), target, nullptr, &s2);
    EXPECT_EQ(s1.accuracy, s2.accuracy);
    EXPECT_TRUE(same_model(one, all));
}

TEST(LatticeForCount, LeavesTheLatticeAsAskedWhereItIsNotToChoose) {
    const SampledScene scene = nested_layers(20);
    const MaterialTable materials = table({"crust", "mantle", "core"});
    const TetModel fine = mesh_lattice(scene, materials, adaptive_quiet());
    const std::size_t small = fine.tets.size() / 3;
    auto plain = [&](const SampledScene& sc, const MaterialTable& mt, const LatticeOptions& o, std::size_t target) {
        CountSearch search;
        const TetModel m = mesh_lattice_for_count(sc, mt, o, target, nullptr, &search);
        EXPECT_EQ(search.accuracy, 0);
        EXPECT_EQ(search.lattices, 1);
        EXPECT_TRUE(same_model(m, mesh_lattice(sc, mt, o)));
    };
    {
        SCOPED_TRACE("no target");
        plain(scene, materials, adaptive_quiet(), 0);
    }
    {
        SCOPED_TRACE("the lattice is already within the slack of the target");
        plain(scene, materials, adaptive_quiet(), static_cast<std::size_t>(fine.tets.size() / kCountSlack) + 1);
    }
    {
        SCOPED_TRACE("the uniform lattice");
        plain(scene, materials, quiet_lattice(), small);
    }
    {
        SCOPED_TRACE("a layer sets its accuracy");
        SampledScene with_layer = scene;
        with_layer.volumes[0].ranges[1].accuracy = 0;  // the mantle's boundaries at the lattice spacing
        plain(with_layer, materials, adaptive_quiet(), small);
    }
    {
        SCOPED_TRACE("a material sets its accuracy");
        MaterialTable strict = materials;
        strict[2].accuracy = 0.01;  // the core's
        plain(scene, strict, adaptive_quiet(), small);
    }
    {
        SCOPED_TRACE("the options set an accuracy");
        LatticeOptions o = adaptive_quiet();
        o.adaptive_accuracy = 0.02;
        plain(scene, materials, o, small);
    }
}

}  // namespace
}  // namespace strata::test
