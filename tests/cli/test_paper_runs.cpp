// Every script in scripts/paper/ either builds a conforming model with
// `strata run`, or (the tool scripts) stops with a located "not implemented
// yet" error and writes nothing. Scripts that need the shared meshes skip
// where ../shared/data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "support/test_support.h"

namespace {
namespace fs = std::filesystem;
using strata::test::read_file;
using strata::test::run_strata;
using strata::test::shared_data;
using strata::test::temp_dir;

struct PaperScript {
    const char* file;
    bool needs_shared;  // names a mesh from ../shared/data/meshes
    bool uses_tools;    // HAMMER, WASH, ... (not implemented yet)
};

class PaperRuns : public testing::TestWithParam<PaperScript> {};

TEST_P(PaperRuns, BuildsAConformingModelOrSaysWhyNot) {
    const PaperScript& s = GetParam();
    fs::path script = fs::path(STRATA_SOURCE_DIR) / "scripts" / "paper" / s.file;
    ASSERT_TRUE(fs::exists(script)) << script;
    std::string include;
    if (s.needs_shared) {
        if (shared_data().empty()) GTEST_SKIP() << s.file << " needs ../shared/data/meshes, which is absent";
        include = "-I '" + (shared_data() / "meshes").string() + "' ";
    }
    auto dir = temp_dir("paper");
    auto r = run_strata("run " + include + "'" + script.string() + "' -o model.vtu --resolution 32 -q", dir);
    if (s.uses_tools) {
        EXPECT_EQ(r.exit_code, 70) << r.err;
        EXPECT_TRUE(std::regex_search(r.err, std::regex(std::string(s.file) +
                                                        ":[0-9]+:1: error: the tool '[A-Z]+' is not implemented yet")))
            << r.err;
        EXPECT_FALSE(fs::exists(dir / "model.vtu"));
        return;
    }
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto info = run_strata("info model.vtu --json", dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("\"conforming\": true"), std::string::npos) << info.out;
    EXPECT_EQ(info.out.find("\"tets\": 0,"), std::string::npos) << info.out;
}

INSTANTIATE_TEST_SUITE_P(Scripts, PaperRuns,
                         testing::Values(PaperScript{"striped_candy.vol", false, false},
                                         PaperScript{"almond_candy.vol", false, false},
                                         PaperScript{"almond_candy_2.vol", false, false},
                                         PaperScript{"union_candy.vol", false, false},
                                         PaperScript{"lumpy_candy.vol", false, false},
                                         PaperScript{"lumpy_candy_desugared.vol", false, false},
                                         PaperScript{"urban_tree.vol", false, false},
                                         PaperScript{"bronze_cat.vol", true, false},
                                         PaperScript{"hammer_tool.vol", true, true},
                                         PaperScript{"polish_tool.vol", true, true},
                                         PaperScript{"wash_tool.vol", true, true},
                                         PaperScript{"weathered_statue.vol", true, true}),
                         [](const testing::TestParamInfo<PaperScript>& i) {
                             std::string n = i.param.file;
                             return n.substr(0, n.find('.'));
                         });

// The bronze cat's mould is a convex hull (CGAL), built after the cat's
// mesh field. The hull's order followed CGAL's process-wide random
// sequence, and the model differed from run to run (vertex counts by a few
// in 106 k). Three runs, at 1, 2 and 2 threads, write the same bytes.
TEST(PaperRuns, BronzeCatIsTheSameEveryRunAndForAnyThreadCount) {
    if (shared_data().empty()) GTEST_SKIP() << "bronze_cat.vol needs ../shared/data/meshes, which is absent";
    const fs::path script = fs::path(STRATA_SOURCE_DIR) / "scripts" / "paper" / "bronze_cat.vol";
    const std::string include = "-I '" + (shared_data() / "meshes").string() + "' ";
    auto dir = temp_dir("paper-determinism");
    std::string first;
    for (const char* run : {"a --threads 1", "b --threads 2", "c --threads 2"}) {
        const std::string name(run, 1);
        auto r = run_strata("run " + include + "'" + script.string() + "' -o " + name + ".vtu --resolution 32 -q" +
                                std::string(run + 1),
                            dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::string bytes = read_file(dir / (name + ".vtu"));
        ASSERT_FALSE(bytes.empty());
        if (first.empty()) first = bytes;
        else EXPECT_TRUE(bytes == first) << name << ".vtu differs from a.vtu";
    }
}

// Every script in the folder is listed above (a new one must be added).
TEST(PaperRuns, EveryScriptIsCovered) {
    int count = 0;
    for (auto& e : fs::directory_iterator(fs::path(STRATA_SOURCE_DIR) / "scripts" / "paper"))
        if (e.path().extension() == ".vol") ++count;
    EXPECT_EQ(count, 12);
}

TEST(DumpField, WritesAVdbThatOpenVdbReads) {
    auto dir = temp_dir("dump");
    strata::test::write_file(dir / "f.vol", "BALL = sphere { center = { 0.5 0 0 } radius = 0.75 }\n");
    auto r = run_strata("run f.vol --dump-field BALL -o ball.vdb --resolution 32 -q", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // OpenVDB's own Python module reads the grid; active voxels hold |p - c| - r.
    strata::test::write_file(dir / "probe.py",
                             "import pyopenvdb as vdb, math\n"
                             "g = vdb.read('ball.vdb', 'BALL')\n"
                             "worst = 0.0; n = 0\n"
                             "for item in g.citerOnValues():\n"
                             "    if not item.count == 1: continue\n"
                             "    x, y, z = g.transform.indexToWorld(item.min)\n"
                             "    worst = max(worst, abs(item.value - (math.sqrt((x-0.5)**2 + y*y + z*z) - 0.75)))\n"
                             "    n += 1\n"
                             "print(n, worst, g.transform.voxelSize()[0])\n");
    auto p = strata::test::run_command(std::string("'") + STRATA_PYTHON + "' probe.py", dir);
    ASSERT_EQ(p.exit_code, 0) << p.err;
    long n = 0;
    double worst = 1, h = 0;
    ASSERT_EQ(std::sscanf(p.out.c_str(), "%ld %lf %lf", &n, &worst, &h), 3) << p.out;
    EXPECT_GT(n, 1000);
    EXPECT_GT(h, 0);
    EXPECT_LT(worst, 1e-4 + 1e-5 * h);  // exact sphere distance stored as float
}

TEST(DumpField, ErrorsNameTheProblem) {
    auto dir = temp_dir("dump-bad");
    strata::test::write_file(dir / "f.vol", "A = material { }\nR = 2\n");
    auto missing = run_strata("run f.vol --dump-field NOPE -o x.vdb", dir);
    EXPECT_EQ(missing.exit_code, 64);
    EXPECT_NE(missing.err.find("--dump-field NOPE: the script defines no value named 'NOPE'"), std::string::npos)
        << missing.err;
    auto wrong = run_strata("run f.vol --dump-field A -o x.vdb", dir);
    EXPECT_EQ(wrong.exit_code, 64);
    EXPECT_NE(wrong.err.find("'A' is a material, not a distance field"), std::string::npos) << wrong.err;
    EXPECT_FALSE(fs::exists(dir / "x.vdb"));
}

}  // namespace
