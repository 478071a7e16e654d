// Command-line options that a script overrides or that do not apply say so
// (a silent no-op is the kind of surprise a user only finds by counting
// tets): --resolution under a volume's own resolution, --lattice five with
// the adaptive mesher. Exact diagnostics, and the models show the script's
// setting won.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "support/test_support.h"

namespace {
using strata::test::run_strata;
using strata::test::temp_dir;
using strata::test::write_file;

double tets_of(const std::filesystem::path& dir, const std::string& model) {
    return strata::test::info_number(dir, model, "tets");
}

const char* kBall =
    "M = material { }\n"
    "B = volume { distance_field = sphere { }\n"
    "  layers = { interior_layer { material = M thickness = fill } }\n"
    "  resolution = 6 }\n";

TEST(OptionConflicts, AVolumesResolutionOverridingTheCommandLineIsAWarningAtIt) {
    auto dir = temp_dir("option-resolution");
    write_file(dir / "ball.vol", kBall);
    auto plain = run_strata("run ball.vol -o plain.vtu --no-repair", dir);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_EQ(plain.err.find("warning"), std::string::npos) << plain.err;
    auto r = run_strata("run ball.vol -o r.vtu --no-repair --resolution 4", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("ball.vol:4:16: warning: this resolution = 6 overrides --resolution 4 (the scene is sampled at "
                         "the largest resolution its volumes set; remove it for --resolution to apply)\n"
                         "      resolution = 6 }\n"
                         "                   ^\n"),
              std::string::npos)
        << r.err;
    // and it did override: the same model as without the option
    EXPECT_GT(tets_of(dir, "plain.vtu"), 0);
    EXPECT_EQ(tets_of(dir, "r.vtu"), tets_of(dir, "plain.vtu"));
    // the same value, or a script that sets none: nothing to say
    auto same = run_strata("run ball.vol -o s.vtu --no-repair --resolution 6", dir);
    EXPECT_EQ(same.err.find("warning"), std::string::npos) << same.err;
    write_file(dir / "free.vol", std::regex_replace(std::string(kBall), std::regex("\n  resolution = 6"), ""));
    auto free = run_strata("run free.vol -o f.vtu --no-repair --resolution 4", dir);
    ASSERT_EQ(free.exit_code, 0) << free.err;
    EXPECT_EQ(free.err.find("warning"), std::string::npos) << free.err;
    EXPECT_LT(tets_of(dir, "f.vtu"), tets_of(dir, "plain.vtu"));  // 4 cells, not 6
}

TEST(OptionConflicts, AFiveTetLatticeWithTheAdaptiveMesherIsAWarning) {
    auto dir = temp_dir("option-lattice");
    write_file(dir / "ball.vol", kBall);
    auto r = run_strata("run ball.vol -o a.vtu --no-repair --mesher adaptive --lattice five", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("ball.vol:2:5: warning: --lattice five has no effect with mesher = adaptive, whose lattice is "
                         "graded; use --lattice bisection or octree\n"),
              std::string::npos)
        << r.err;
    auto plain = run_strata("run ball.vol -o p.vtu --no-repair --mesher adaptive", dir);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_EQ(tets_of(dir, "a.vtu"), tets_of(dir, "p.vtu"));
}

TEST(OptionConflicts, AGradedLatticeWithTheUniformMesherIsAWarning) {
    auto dir = temp_dir("option-graded");
    write_file(dir / "ball.vol", kBall);
    auto r = run_strata("run ball.vol -o a.vtu --no-repair --lattice octree", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("ball.vol:2:5: warning: --lattice octree has an effect with mesher = adaptive only; this "
                         "volume is meshed on the uniform BCC lattice\n"),
              std::string::npos)
        << r.err;
    auto plain = run_strata("run ball.vol -o p.vtu --no-repair", dir);
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_EQ(tets_of(dir, "a.vtu"), tets_of(dir, "p.vtu"));
}

// --lattice bisection|octree picks the adaptive lattice; -v names it. The
// default is the bisection lattice where every interface stays at the
// lattice spacing, the octree where `accuracy` coarsens one.
TEST(OptionConflicts, TheAdaptiveLatticeIsChosenAndNamed) {
    auto dir = temp_dir("option-adaptive-lattice");
    write_file(dir / "ball.vol", kBall);
    auto lattice_of = [&](const std::string& args) {
        auto r = run_strata("run ball.vol -o x.vtu --no-repair --mesher adaptive -v " + args, dir);
        EXPECT_EQ(r.exit_code, 0) << r.err;
        std::smatch m;
        if (!std::regex_search(r.err, m, std::regex(": ([a-z]+) lattice [0-9]+x[0-9]+x[0-9]+, ([0-9]+) tets"))) return std::string("none: ") + r.err;
        return m[1].str();
    };
    EXPECT_EQ(lattice_of(""), "bisection");
    EXPECT_EQ(lattice_of("--lattice octree"), "octree");
    EXPECT_EQ(lattice_of("--lattice bisection"), "bisection");
    write_file(dir / "ball.vol", std::regex_replace(std::string(kBall), std::regex("\n  resolution = 6"), "\n  resolution = 6 accuracy = 0.05"));
    EXPECT_EQ(lattice_of(""), "octree");
    EXPECT_EQ(lattice_of("--lattice bisection"), "bisection");
}

}  // namespace
