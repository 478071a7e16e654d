// Quality thresholds on real scripts (issue 6), read back from the written
// model by `strata info --json`: the demo candy (stripes, an almond mesh,
// layers) and a layered armadillo (../shared/data), each with --repair, and
// without it where warping alone has a bound to keep.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "support/test_support.h"

namespace {
namespace fs = std::filesystem;
using strata::test::run_strata;
using strata::test::shared_data;
using strata::test::temp_dir;
using strata::test::write_file;

struct Angles {
    double min = -1, max = 999;
    bool conforming = false;
};

Angles angles_of(const fs::path& dir, const std::string& model) {
    auto info = run_strata("info " + model + " --json", dir);
    EXPECT_EQ(info.exit_code, 0) << info.err;
    Angles a;
    std::smatch m;
    if (std::regex_search(info.out, m, std::regex("\"dihedral_deg\": \\{\"min\": ([0-9.eE+-]+), \"max\": ([0-9.eE+-]+)")))
        a.min = std::stod(m[1]), a.max = std::stod(m[2]);
    a.conforming = info.out.find("\"conforming\": true") != std::string::npos;
    return a;
}

TEST(QualityScripts, DemoCandyRepairedStaysWithinBounds) {
    auto dir = temp_dir("quality-candy");
    const std::string demo = (fs::path(STRATA_SOURCE_DIR) / "scripts" / "demo.vol").string();
    auto r = run_strata("run '" + demo + "' -o repaired.vtu --repair -q", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Angles a = angles_of(dir, "repaired.vtu");
    EXPECT_TRUE(a.conforming);
    // stripes x layers x the almond: junction tets keep the worst angles
    EXPECT_GE(a.min, 8.0);
    EXPECT_LE(a.max, 163.0);
}

TEST(QualityScripts, LayeredArmadilloRepairedStaysWithinBounds) {
    if (shared_data().empty()) GTEST_SKIP() << "needs ../shared/data/meshes/armadillo.obj, which is absent";
    auto dir = temp_dir("quality-armadillo");
    write_file(dir / "arm.vol",
               "SKIN = material { }\nFLESH = material { }\n"
               "ARMADILLO = volume {\n"
               "  distance_field = surface_mesh { file = \"armadillo.obj\" }\n"
               "  layers = { interior_layer { material = SKIN thickness = 0.05 }\n"
               "             interior_layer { material = FLESH thickness = fill } }\n"
               "  resolution = 48\n}\n");
    const std::string inc = "-I '" + (shared_data() / "meshes").string() + "' ";
    ASSERT_EQ(run_strata("run " + inc + "arm.vol -o plain.vtu -q", dir).exit_code, 0);
    auto r = run_strata("run " + inc + "arm.vol -o repaired.vtu --repair -q", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    Angles plain = angles_of(dir, "plain.vtu"), rep = angles_of(dir, "repaired.vtu");
    EXPECT_TRUE(plain.conforming);
    EXPECT_TRUE(rep.conforming);
    // thin skin (about 2 h) and fingers a few cells wide: warping alone
    // leaves slivers there; repair lifts them
    EXPECT_GT(rep.min, plain.min);
    EXPECT_GE(rep.min, 8.0);
    EXPECT_LE(rep.max, 162.0);
}

}  // namespace
