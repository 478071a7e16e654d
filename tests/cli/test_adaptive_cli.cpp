// `accuracy` on a material (mesher = adaptive) end to end: the diagnostic
// for a bad value, and the binding reaching the mesher (tet counts of the
// written models, read back with `strata info`).
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "support/test_support.h"

namespace {
using strata::test::run_strata;
using strata::test::temp_dir;
using strata::test::json_number;
using strata::test::write_file;

TEST(AdaptiveCli, NegativeMaterialAccuracyIsReportedWhereItIsWritten) {
    auto dir = temp_dir("adaptive-bad");
    write_file(dir / "bad.vol",
               "M = material { accuracy = -0.01 }\n"
               "S = volume { distance_field = sphere { } layers = { interior_layer { material = M thickness = fill } } "
               "mesher = adaptive }\n");
    auto r = run_strata("run bad.vol -o bad.vtu --resolution 8 -q", dir);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_EQ(r.err,
              "bad.vol:1:27: error: value out of range for 'accuracy' of 'material': -0.01 is not >= 0\n"
              "    M = material { accuracy = -0.01 }\n"
              "                              ^~~~~\n");
}

TEST(AdaptiveCli, MaterialAccuracyZeroRefinesOnlyThatMaterialsInterfaces) {
    auto dir = temp_dir("adaptive-material");
    // crust over a core; the volume lets interfaces coarsen (0.02 units,
    // about 0.4 of the lattice spacing at 48 cells)
    auto script = [](const std::string& core_args) {
        return "A = material { }\nB = material { " + core_args +
               " }\n"
               "S = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = A thickness = 0.4 } interior_layer { material = B thickness = fill } }\n"
               "  mesher = adaptive accuracy = 0.02 }\n";
    };
    write_file(dir / "coarse.vol", script(""));
    write_file(dir / "fine_core.vol", script("accuracy = 0"));
    double tets[2] = {0, 0};
    int i = 0;
    for (const char* f : {"coarse", "fine_core"}) {
        auto r = run_strata(std::string("run ") + f + ".vol -o " + f + ".vtu --resolution 48 -q", dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        auto info = run_strata(std::string("info ") + f + ".vtu --json", dir);
        ASSERT_EQ(info.exit_code, 0) << info.err;
        EXPECT_NE(info.out.find("\"conforming\": true"), std::string::npos) << info.out;
        tets[i++] = json_number(info.out, "\"tets\": ([0-9]+)");
    }
    // the core's boundary (r = 0.6) at the lattice spacing: more tets
    EXPECT_GT(tets[1], 1.2 * tets[0]) << tets[0] << " vs " << tets[1];
}

}  // namespace

// The memory estimate made before sampling assumes the uniform lattice's
// tets (5 a cell); the adaptive lattice makes far fewer where nothing
// crosses, so it is checked on its own count instead: a run the uniform
// estimate refuses passes, and a budget under the adaptive lattice's own
// need is refused before cutting, located, with nothing written.
TEST(AdaptiveCli, TheMemoryBudgetIsCheckedAgainstTheAdaptiveLatticesOwnTets) {
    auto dir = temp_dir("adaptive-memory");
    auto script = [](const std::string& mesher) {
        return "M = material { }\n"
               "S = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = M thickness = fill } }\n"
               "  mesher = " + mesher + " }\n";
    };
    write_file(dir / "uniform.vol", script("lattice"));
    write_file(dir / "adaptive.vol", script("adaptive"));
    // 60 cells: 66^3 samples (a few MB); the uniform estimate is ~170 MB
    auto u = run_strata("run uniform.vol -o u.vtu --resolution 60 --max-memory 100M -q --no-repair", dir);
    EXPECT_EQ(u.exit_code, 65) << u.err;
    EXPECT_NE(u.err.find("more than --max-memory 100 MB; lower --resolution or raise --max-memory"), std::string::npos)
        << u.err;
    auto a = run_strata("run adaptive.vol -o a.vtu --resolution 60 --max-memory 100M -q --no-repair", dir);
    ASSERT_EQ(a.exit_code, 0) << a.err;
    const double tets = json_number(run_strata("info a.vtu --json", dir).out, "\"tets\": ([0-9]+)");
    EXPECT_GT(tets, 100000);
    // the samples need 5 MB, the lattice's tets (120 bytes each) about 67 MB
    auto small = run_strata("run adaptive.vol -o s.vtu --resolution 60 --max-memory 16M -q --no-repair", dir);
    EXPECT_EQ(small.exit_code, 65) << small.err;
    EXPECT_TRUE(std::regex_search(
        small.err, std::regex("^adaptive.vol:2:5: error: the adaptive lattice has [0-9]+ tets, which need about [0-9]+ MB "
                              "to cut, more than --max-memory 16 MB; raise `accuracy`, lower --resolution or raise "
                              "--max-memory\n")))
        << small.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "s.vtu"));
}

// `mesher = adaptive` with `tets = N` and no accuracy: the accuracy is chosen
// so the adaptive lattice starts near N (runtime/lattice_for_count.h), said
// at -v, and the paper's loop simplifies the rest: the count within 5 % of
// N, a conforming model, and, since the interfaces move less than when the
// whole way is simplified, each shell's volume within 0.5 % of the analytic
// one (simplifying the lattice with every interface at the lattice spacing
// to the same count left 0.67-0.79 %). With an accuracy set, the lattice is
// the user's: no choice made.
TEST(AdaptiveCli, ATetCountWithoutAccuracyChoosesTheLatticesAccuracy) {
    auto dir = temp_dir("adaptive-count");
    auto script = [](const std::string& extra) {
        return "A = material { }\nB = material { }\nC = material { }\n"
               "S = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = A thickness = 0.2 } interior_layer { material = B thickness = 0.3 }\n"
               "             interior_layer { material = C thickness = fill } }\n"
               "  resolution = 20 mesher = adaptive tets = 15000 " + extra + "}\n";
    };
    write_file(dir / "count.vol", script(""));
    write_file(dir / "given.vol", script("accuracy = 0.02 "));
    auto r = run_strata("run count.vol -o count.vtu -v", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::regex_search(
        r.err, std::regex("strata: S: tets = 15000: accuracy [0-9.e-]+ \\([0-9.e-]+ h\\) for the adaptive lattice, ([0-9]+) "
                          "tets \\([0-9]+ with every interface at the lattice spacing; [0-9]+ lattices tried\\)\n")))
        << r.err;
    auto info = run_strata("info count.vtu --json", dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("\"conforming\": true"), std::string::npos) << info.out;
    const double tets = json_number(info.out, "\"tets\": ([0-9]+)");
    EXPECT_NEAR(tets, 15000, 750);
    const double pi = 3.14159265358979323846;
    auto ball = [pi](double rad) { return 4.0 / 3.0 * pi * rad * rad * rad; };
    const double want[3] = {ball(1) - ball(0.8), ball(0.8) - ball(0.5), ball(0.5)};
    const char* names[3] = {"A", "B", "C"};
    for (int i = 0; i < 3; ++i) {
        const double v = json_number(info.out, std::string("\"name\": \"") + names[i] +
                                                   "\", \"tets\": [0-9]+, \"vertices\": [0-9]+, \"volume\": ([0-9.e-]+)");
        EXPECT_NEAR(v, want[i], 0.005 * want[i]) << names[i];
    }
    auto g = run_strata("run given.vol -o given.vtu -v", dir);
    ASSERT_EQ(g.exit_code, 0) << g.err;
    EXPECT_EQ(g.err.find("for the adaptive lattice"), std::string::npos) << g.err;
}

// A long simplification of the uniform lattice (50 000 tets or more, halved
// or more) says what is faster, at the default verbosity; a small one, or the
// adaptive lattice (which starts near the target), does not.
TEST(AdaptiveCli, ALongSimplificationOfTheUniformLatticePointsAtTheFasterWays) {
    auto dir = temp_dir("adaptive-hint");
    auto script = [](const std::string& extra) {
        return "A = material { }\nB = material { }\n"
               "S = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = A thickness = 0.3 } interior_layer { material = B thickness = fill } }\n"
               "  " + extra + " }\n";
    };
    write_file(dir / "long.vol", script("resolution = 20 tets = 25000"));
    write_file(dir / "small.vol", script("resolution = 8 tets = 2500"));
    write_file(dir / "adaptive.vol", script("resolution = 20 tets = 25000 mesher = adaptive"));
    const std::string hint = " (the paper's loop, 3-20 thousand tets a second); mesher = adaptive starts its lattice near "
                             "the target instead, much faster, and a lower resolution makes fewer tets to begin with\n";
    auto r = run_strata("run long.vol -o long.vtu", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::regex_search(r.err, std::regex("strata: S: simplifying [0-9]+ tets to 25000")) &&
                r.err.find(hint) != std::string::npos)
        << r.err;
    for (const char* quiet : {"small", "adaptive"}) {
        auto q = run_strata(std::string("run ") + quiet + ".vol -o q.vtu", dir);
        ASSERT_EQ(q.exit_code, 0) << q.err;
        EXPECT_EQ(q.err.find("simplifying"), std::string::npos) << quiet << "\n" << q.err;
    }
}
