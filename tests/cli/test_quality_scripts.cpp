// Quality thresholds on real scripts (issue 6), read back from the written
// model by `strata info --json`: the demo candy (stripes, an almond mesh,
// layers), the wrapped almond candy (Figure 2c), the lumpy candy (Figure
// 3d: velocities, a wrapper) and a layered armadillo
// (../shared/data), with the default sliver repair, against --no-repair.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "support/test_support.h"

namespace {
namespace fs = std::filesystem;
using strata::test::run_strata;
using strata::test::shared_data;
using strata::test::temp_dir;
using strata::test::read_file;
using strata::test::write_file;

struct Angles {
    double min = -1, max = 999;
    double mean_radius_ratio = -1;
    bool conforming = false;
};

Angles angles_of(const fs::path& dir, const std::string& model) {
    auto info = run_strata("info " + model + " --json", dir);
    EXPECT_EQ(info.exit_code, 0) << info.err;
    Angles a;
    std::smatch m;
    if (std::regex_search(info.out, m, std::regex("\"dihedral_deg\": \\{\"min\": ([0-9.eE+-]+), \"max\": ([0-9.eE+-]+)")))
        a.min = std::stod(m[1]), a.max = std::stod(m[2]);
    if (std::regex_search(info.out, m, std::regex("\"radius_ratio\": \\{\"min\": [0-9.eE+-]+, \"mean\": ([0-9.eE+-]+)")))
        a.mean_radius_ratio = std::stod(m[1]);
    a.conforming = info.out.find("\"conforming\": true") != std::string::npos;
    return a;
}

// `strata run <args>` without and with the default repair (plain.vtu,
// repaired.vtu in dir), each model's angles read back. A failed run leaves
// the angles at their impossible defaults, so the callers' bounds fail too.
struct PlainAndRepaired {
    Angles plain, repaired;
};

PlainAndRepaired run_plain_and_repaired(const fs::path& dir, const std::string& args) {
    auto p = run_strata("run " + args + " -o plain.vtu --no-repair -q", dir);
    EXPECT_EQ(p.exit_code, 0) << p.err;
    auto r = run_strata("run " + args + " -o repaired.vtu -q", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return {angles_of(dir, "plain.vtu"), angles_of(dir, "repaired.vtu")};
}

// `strata run scripts/paper/NAME.vol -o m.vtu OPTIONS` in a fresh directory;
// the model's angles read back (impossible ones if the run failed).
struct PaperRun {
    strata::test::RunResult run;
    Angles angles;
};

PaperRun run_paper_script(const std::string& name, const std::string& options = "") {
    auto dir = temp_dir("quality-" + name);
    const fs::path script = fs::path(STRATA_SOURCE_DIR) / "scripts" / "paper" / (name + ".vol");
    PaperRun out;
    out.run = run_strata("run '" + script.string() + "' -o m.vtu " + options, dir);
    EXPECT_EQ(out.run.exit_code, 0) << out.run.err;
    if (out.run.exit_code == 0) out.angles = angles_of(dir, "m.vtu");
    return out;
}

// The armadillo (../shared/data) in a SKIN layer of the given thickness
// over FLESH, with the volume's other settings; and the -I option that
// finds the mesh.
std::string layered_armadillo(const std::string& skin, const std::string& settings) {
    return "SKIN = material { }\nFLESH = material { }\n"
           "ARMADILLO = volume {\n"
           "  distance_field = surface_mesh { file = \"armadillo.obj\" }\n"
           "  layers = { interior_layer { material = SKIN thickness = " +
           skin +
           " }\n"
           "             interior_layer { material = FLESH thickness = fill } }\n"
           "  " +
           settings + "\n}\n";
}
std::string shared_meshes_option() { return "-I '" + (shared_data() / "meshes").string() + "' "; }

TEST(QualityScripts, DemoCandyMeetsTheAngleGoals) {
    auto dir = temp_dir("quality-candy");
    const std::string demo = (fs::path(STRATA_SOURCE_DIR) / "scripts" / "demo.vol").string();
    const auto [plain, a] = run_plain_and_repaired(dir, "'" + demo + "'");
    EXPECT_TRUE(plain.conforming);
    EXPECT_TRUE(a.conforming);
    // repair is the default: without it stripe x layer junctions keep slivers
    EXPECT_LT(plain.min, 5.0);
    // stripes x layers x the almond: where a stripe plane meets the outer
    // surface at about 20 degrees, three tets stayed at 11.7 degrees while
    // the surface's vertices beside the plane could not slide onto it (the
    // air beyond counted as lying on the plane)
    EXPECT_GE(a.min, 12.0);
    EXPECT_LE(a.max, 162.0);
}

TEST(QualityScripts, WrappedAlmondCandyMeetsTheAngleGoals) {
    // Figure 2c: layers wrapped around the almond and the candy
    // (from_volume_surface). The wrapper's first layer meets the inner
    // surfaces without a second cut, so nothing is left but junctions with
    // the stripes, and repair takes the model to the issue's bounds.
    const Angles a = run_paper_script("almond_candy_2", "-q").angles;
    EXPECT_TRUE(a.conforming);
    EXPECT_GE(a.min, 12.0);
    // (one tet stayed at 162.1 degrees, where the y = 0.2 stripe boundary
    // meets the outer layer, before junction vertices slid along their curves)
    EXPECT_LE(a.max, 162.0);
}

TEST(QualityScripts, LumpyCandyMeetsTheAngleGoals) {
    // Figure 3d: a frosting of turbulent thickness, then a foil wrapper
    // (from_volume_surface, desugared) whose first layer reaches 2 h below
    // its level 0. Where the frosting was thinner than that, the foil lined
    // the candy's hollow (92 % of its inner surface) in films that kept 325
    // tets outside the bounds after repair (1.4 degrees); the wrapper now
    // leaves the inner volume's cavity empty.
    const auto [run, a] = run_paper_script("lumpy_candy");
    EXPECT_EQ(run.err.find("stay outside"), std::string::npos) << run.err;
    EXPECT_TRUE(a.conforming);
    EXPECT_GE(a.min, 12.0);
    EXPECT_LE(a.max, 162.0);
}

TEST(QualityScripts, LayeredArmadilloMeetsTheAngleGoals) {
    if (shared_data().empty()) GTEST_SKIP() << "needs ../shared/data/meshes/armadillo.obj, which is absent";
    auto dir = temp_dir("quality-armadillo");
    write_file(dir / "arm.vol", layered_armadillo("0.05", "resolution = 48"));
    const std::string inc = shared_meshes_option();
    const auto [plain, rep] = run_plain_and_repaired(dir, inc + "arm.vol");
    EXPECT_TRUE(plain.conforming);
    EXPECT_TRUE(rep.conforming);
    // thin skin (about 2 h) and fingers a few cells wide: warping alone
    // leaves slivers there (6.3 degrees); repair lifts them
    EXPECT_GT(rep.min, plain.min);
    EXPECT_GE(rep.min, 12.0);
    EXPECT_LE(rep.max, 162.0);
    // the issue's mean radius ratio (the ODT smoothing after repair: 0.83)
    EXPECT_GE(rep.mean_radius_ratio, 0.8);
}

TEST(QualityScripts, AdaptiveArmadilloWithAccuracyMeetsTheAngleGoals) {
    // The adaptive lattice sampled finely and coarsened by `accuracy` (the
    // recipe that meets the issue's adaptive goal on the armadillo), with
    // the bench's skin of 0.03, on the bisection lattice. Where the skin's
    // inner level folds inside a limb, coarse tets left wedges that repair
    // within 0.05 h could not reach (6 at 9.95 degrees) until session 8
    // let repair move coarsened interfaces further (the tolerance ladder,
    // whose use the 288-cell test below asserts).
    if (shared_data().empty()) GTEST_SKIP() << "needs ../shared/data/meshes/armadillo.obj, which is absent";
    auto dir = temp_dir("quality-armadillo-adaptive");
    write_file(dir / "arm.vol", layered_armadillo("0.03", "resolution = 144\n  mesher = adaptive accuracy = 0.0014"));
    const std::string inc = shared_meshes_option();
    auto r = run_strata("run " + inc + "arm.vol -o m.vtu -v --lattice bisection", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(": bisection lattice "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("stay outside"), std::string::npos) << r.err;
    const Angles a = angles_of(dir, "m.vtu");
    EXPECT_TRUE(a.conforming);
    EXPECT_GE(a.min, 12.0);
    EXPECT_LE(a.max, 162.0);
}

// The armadillo sampled at 288 cells and coarsened by accuracy 0.3 h on the
// octree lattice: the model that comes within 0.1 h of the 36-cell spacing
// of the true level sets (bench_adaptive: 0.079 h). Its last bad tets sit
// along a knife edge of the skin's inner level and at two creases; they
// take every stage of repair: the tolerance ladder (every interface is
// coarsened, so repair may move them further than 0.05 h), relabelling of
// folded slivers, the compass search and the second pass. Until session 11
// 5-6 tets stayed outside the bounds, down to 9.6 degrees.
TEST(QualityScripts, ArmadilloSampledAt288CellsMeetsTheAngleAndRadiusRatioGoals) {
    if (shared_data().empty()) GTEST_SKIP() << "needs ../shared/data/meshes/armadillo.obj, which is absent";
    auto dir = temp_dir("quality-armadillo-288");
    write_file(dir / "arm.vol", layered_armadillo("0.03", "resolution = 288\n  mesher = adaptive accuracy = 0.00105"));
    auto r = run_strata("run " + shared_meshes_option() + "arm.vol -o m.vtu -v", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(": octree lattice "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("stay outside"), std::string::npos) << r.err;
    // -v says how far repair let the interfaces move: further than the
    // default 0.05 h, as every interface is coarsened, and at most 0.3 h,
    // plus at most 0.1 h in a second pass
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m, std::regex("interfaces allowed to move ([0-9.]+) h, all coarsened by accuracy")))
        << r.err;
    EXPECT_GT(std::stod(m[1]), 0.05);
    EXPECT_LE(std::stod(m[1]), 0.3);
    if (std::regex_search(r.err, m, std::regex("then a second pass at ([0-9.]+) h"))) {
        EXPECT_LE(std::stod(m[1]), 0.1);
    }
    // ... and that it gave folded slivers their neighbours' material (relabel_ok)
    ASSERT_TRUE(std::regex_search(r.err, m, std::regex("([0-9]+) relabelled"))) << r.err;
    EXPECT_GE(std::stoi(m[1]), 1);
    const Angles a = angles_of(dir, "m.vtu");
    EXPECT_TRUE(a.conforming);
    EXPECT_GE(a.min, 12.0);
    EXPECT_LE(a.max, 162.0);
    EXPECT_GE(a.mean_radius_ratio, 0.8);
}

// The same model on the default lattice for `accuracy`, the octree's graded
// BCC lattice (runtime/octree_bcc_lattice.h): its coarse tets are BCC tets
// (radius ratio 0.949, against the bisection lattice's Kuhn tets' 0.717),
// and the model's mean radius ratio rises from 0.64 to the issue's 0.8
// (measured 0.813).
TEST(QualityScripts, AdaptiveArmadilloOnTheOctreeLatticeIsRounder) {
    if (shared_data().empty()) GTEST_SKIP() << "needs ../shared/data/meshes/armadillo.obj, which is absent";
    auto dir = temp_dir("quality-armadillo-octree");
    write_file(dir / "arm.vol", layered_armadillo("0.03", "resolution = 144\n  mesher = adaptive accuracy = 0.0014"));
    const std::string inc = shared_meshes_option();
    auto oct = run_strata("run " + inc + "arm.vol -o o.vtu -v", dir);
    ASSERT_EQ(oct.exit_code, 0) << oct.err;
    EXPECT_NE(oct.err.find(": octree lattice "), std::string::npos) << oct.err;
    EXPECT_EQ(oct.err.find("stay outside"), std::string::npos) << oct.err;
    auto bis = run_strata("run " + inc + "arm.vol -o b.vtu -q --lattice bisection", dir);
    ASSERT_EQ(bis.exit_code, 0) << bis.err;
    const Angles o = angles_of(dir, "o.vtu"), b = angles_of(dir, "b.vtu");
    EXPECT_TRUE(o.conforming);
    EXPECT_GE(o.min, 12.0);
    EXPECT_LE(o.max, 162.0);
    EXPECT_GT(o.mean_radius_ratio, b.mean_radius_ratio + 0.1);
    EXPECT_GE(o.mean_radius_ratio, 0.8);
}

// Runs s.vol in `dir` on one thread (-v, to one.vtu) and on two (to
// two.vtu); the one-thread run's stderr, and whether the models are the
// same bytes (the .vtu sizes are checked by the callers where they matter).
struct ThreadRuns {
    int exit_one = -1, exit_two = -1;
    std::string err;  // of the one-thread run
    std::string one, two;
};
ThreadRuns run_on_one_and_two_threads(const fs::path& dir) {
    ThreadRuns t;
    auto one = run_strata("run s.vol -o one.vtu --threads 1 -v", dir);
    t.exit_one = one.exit_code, t.err = one.err;
    t.exit_two = run_strata("run s.vol -o two.vtu --threads 2 -q", dir).exit_code;
    if (t.exit_one == 0 && t.exit_two == 0) t.one = read_file(dir / "one.vtu"), t.two = read_file(dir / "two.vtu");
    return t;
}

// Procedural boundaries (stripes across a layer) on the octree lattice:
// their cubes are refined to the finest level by the predicate, next to
// cubes coarsened by `accuracy`; the model is conforming, repaired to the
// angle bounds, and the same for any thread count.
TEST(QualityScripts, StripesOnTheOctreeLatticeAreConformingAndBounded) {
    auto dir = temp_dir("quality-octree-stripes");
    write_file(dir / "s.vol",
               "A = material { }\nB = material { }\nC = material { }\n"
               "S = stripes { axis = { 1 0.3 0 } period = 0.3 materials = { A B } }\n"
               "BALL = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = S thickness = 0.2 }\n"
               "             interior_layer { material = C thickness = fill } }\n"
               "  resolution = 40 mesher = adaptive accuracy = 0.01 }\n");
    const ThreadRuns t = run_on_one_and_two_threads(dir);
    ASSERT_EQ(t.exit_one, 0) << t.err;
    ASSERT_EQ(t.exit_two, 0);
    EXPECT_NE(t.err.find(": octree lattice "), std::string::npos) << t.err;
    EXPECT_EQ(t.err.find("stay outside"), std::string::npos) << t.err;
    EXPECT_TRUE(t.one == t.two) << "the .vtu files differ between 1 and 2 threads";
    const Angles a = angles_of(dir, "one.vtu");
    EXPECT_TRUE(a.conforming);
    EXPECT_GE(a.min, 12.0);
    EXPECT_LE(a.max, 162.0);
}

TEST(QualityScripts, RepairedStripesAreTheSameForAnyThreadCount) {
    // warping, sliding (stripes across a layer) and the default repair together
    auto dir = temp_dir("quality-threads");
    write_file(dir / "s.vol",
               "A = material { }\nB = material { }\nC = material { }\n"
               "S = stripes { axis = { 1 0.3 0 } period = 0.3 materials = { A B } }\n"
               "BALL = precedence {\n"
               "  volume_1 = volume { distance_field = sphere { center = { 0.5 0 0 } radius = 0.4 }\n"
               "                      layers = { interior_layer { material = C thickness = fill } } }\n"
               "  volume_2 = volume { distance_field = sphere { radius = 1 }\n"
               "                      layers = { interior_layer { material = S thickness = 0.2 }\n"
               "                                 interior_layer { material = C thickness = fill } }\n"
               "                      resolution = 28 } }\n");
    const ThreadRuns t = run_on_one_and_two_threads(dir);
    ASSERT_EQ(t.exit_one, 0) << t.err;
    ASSERT_EQ(t.exit_two, 0);
    EXPECT_NE(t.err.find("repair:"), std::string::npos) << t.err;  // there was something to repair
    EXPECT_GT(t.one.size(), 10000u);
    EXPECT_TRUE(t.one == t.two) << "the .vtu files differ between 1 and 2 threads";
}

TEST(QualityScripts, RepairEndsBySmoothingTheVerticesOnNoInterface) {
    // runtime/odt_smoothing.h: -v says what it did; the model written is the
    // smoothed one; --no-repair keeps the tets as cut, unsmoothed too
    auto dir = temp_dir("quality-smoothing");
    write_file(dir / "b.vol",
               "A = material { }\nB = material { }\n"
               "BALL = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = A thickness = 0.3 }\n"
               "             interior_layer { material = B thickness = fill } }\n"
               "  resolution = 20 }\n");
    auto r = run_strata("run b.vol -o b.vtu -v", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m,
                                  std::regex("strata: BALL: smoothing: ([0-9]+) moves of the ([0-9]+) vertices on no "
                                             "interface, mean radius ratio ([0-9.]+) -> ([0-9.]+), [0-9.]+ s\n")))
        << r.err;
    EXPECT_GT(std::stoul(m[1]), 0u);
    EXPECT_GT(std::stoul(m[2]), 0u);
    const double before = std::stod(m[3]), after = std::stod(m[4]);
    EXPECT_GT(after, before);
    const Angles a = angles_of(dir, "b.vtu");
    EXPECT_TRUE(a.conforming);
    EXPECT_NEAR(a.mean_radius_ratio, after, 0.0005);
    auto n = run_strata("run b.vol -o n.vtu -v --no-repair", dir);
    ASSERT_EQ(n.exit_code, 0) << n.err;
    EXPECT_EQ(n.err.find("smoothing:"), std::string::npos) << n.err;
    EXPECT_LT(angles_of(dir, "n.vtu").mean_radius_ratio, after);
    // improved, simplified and TetGen models end with it too (at 10 cells, for time)
    write_file(dir / "s.vol", std::regex_replace(read_file(dir / "b.vol"), std::regex("resolution = 20"), "resolution = 10"));
    for (const std::string options : {"--improve", "--tets 4000", "--mesher tetgen"}) {
        auto o = run_strata("run s.vol -o o.vtu -v " + options, dir);
        ASSERT_EQ(o.exit_code, 0) << options << "\n" << o.err;
        ASSERT_TRUE(std::regex_search(o.err, m, std::regex("smoothing: [0-9]+ moves of the [0-9]+ vertices on no interface, "
                                                           "mean radius ratio ([0-9.]+) -> ([0-9.]+)")))
            << options << "\n" << o.err;
        EXPECT_GE(std::stod(m[2]), std::stod(m[1])) << options;
        EXPECT_NEAR(angles_of(dir, "o.vtu").mean_radius_ratio, std::stod(m[2]), 0.0005) << options;
        if (options == "--mesher tetgen") continue;
        // -v sums up the improvement: the tet counts before and after (the
        // model's, read back), the target, the minimum quality
        ASSERT_TRUE(std::regex_search(o.err, m, std::regex(": (improvement|simplification): ([0-9]+) -> ([0-9]+) tets"
                                                           "( \\(target ([0-9]+)\\))?, minimum quality ([0-9.]+) -> ([0-9.]+) \\(")))
            << options << "\n" << o.err;
        EXPECT_EQ(m[1], options == "--improve" ? "improvement" : "simplification");
        EXPECT_EQ(std::stod(m[3]), strata::test::info_number(dir, "o.vtu", "tets")) << options;
        EXPECT_LE(std::stol(m[3]), std::stol(m[2])) << options;
        if (options == "--tets 4000") {
            EXPECT_EQ(m[5], "4000");
            EXPECT_NEAR(std::stod(m[3]), 4000, 0.05 * 4000);
        }
        EXPECT_GE(std::stod(m[7]), std::stod(m[6])) << options;
    }
}

// The simplification loop raises the paper's quality, not the angles: what
// it leaves outside 12..162 degrees is repaired afterwards, as the lattice's
// slivers are (three shells at 10 cells simplified toward 2 000 tets left a
// tet outside them before, at 8.7 degrees at 16 cells toward 8 000), and -v
// says so; --no-repair leaves the loop's model as it is.
TEST(QualityScripts, WhatTheSimplificationLeavesOutsideTheAnglesIsRepaired) {
    auto dir = temp_dir("quality-simplified-repair");
    write_file(dir / "s.vol",
               "A = material { }\nB = material { }\nC = material { }\n"
               "S = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = A thickness = 0.2 } interior_layer { material = B thickness = 0.3 }\n"
               "             interior_layer { material = C thickness = fill } }\n"
               "  resolution = 10 }\n");
    auto r = run_strata("run s.vol -o s.vtu -v --tets 2000", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m, std::regex("strata: S: repair: ([0-9]+) tets outside 12..162 degrees -> ([0-9]+) ")))
        << r.err;
    EXPECT_GT(std::stoul(m[1]), 0u);
    EXPECT_EQ(m[2], "0");
    EXPECT_EQ(strata::test::info_number(dir, "s.vtu", "outside_12_162_deg"), 0);
    auto info = run_strata("info s.vtu --json", dir);
    EXPECT_NE(info.out.find("\"conforming\": true"), std::string::npos) << info.out;
    auto n = run_strata("run s.vol -o n.vtu -v --tets 2000 --no-repair", dir);
    ASSERT_EQ(n.exit_code, 0) << n.err;
    EXPECT_EQ(n.err.find("repair:"), std::string::npos) << n.err;
    EXPECT_GT(strata::test::info_number(dir, "n.vtu", "outside_12_162_deg"), 0);
}

TEST(QualityScripts, RepairAndNoRepairExcludeEachOther) {
    auto dir = temp_dir("quality-flags");
    write_file(dir / "b.vol", "B = volume { distance_field = sphere { radius = 1 } layers = { interior_layer { material = M thickness = fill } } }\nM = material { }\n");
    auto r = run_strata("run b.vol -o b.vtu --repair --no-repair", dir);
    EXPECT_EQ(r.exit_code, 64);
    EXPECT_NE(r.err.find("--repair and --no-repair cannot be used together"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "b.vtu"));
}

}  // namespace

namespace {

// A film far thinner than the lattice spacing (0.005 at h = 0.5): no local
// repair can shape its tets well, and `strata run` must say so: a warning
// at the layer with the resolution that would do, and after repair the
// worst angle (the same one `strata info` reads back from the file), where
// it is and in which materials. A well-shaped model gets neither.
const char* kThinFilm = R"(CORE = material { color = { 0.8 0.2 0.2 } }
FILM = material { color = { 0.2 0.2 0.8 } }
COATED = volume {
  distance_field = sphere { radius = 1 }
  layers = {
    interior_layer { material = FILM thickness = 0.005 }
    interior_layer { material = CORE thickness = fill }
  }
  resolution = 4
}
)";

}  // namespace

TEST(QualityScripts, RunSaysWhereTetsStayOutsideTheAngleBounds) {
    auto dir = temp_dir("quality-note");
    write_file(dir / "film.vol", kThinFilm);
    auto r = run_strata("run film.vol -o film.vtu", dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    // (materials are named in the order of their ids: FILM is used first)
    ASSERT_TRUE(std::regex_search(
        r.err, m,
        std::regex("strata: COATED: ([0-9]+) tets stay outside 12\\.\\.162 degrees after repair; the worst \\(([0-9.]+) to "
                   "([0-9.]+) degrees\\) is at \\([-0-9.e]+, [-0-9.e]+, [-0-9.e]+\\) (in FILM|where FILM and CORE meet)(, on the "
                   "model's surface)?\\. Such tets sit where a layer is thinner than the lattice spacing \\(h = 0\\.5\\) "
                   "or two cuts graze each other; a finer `resolution` confines them \\(with "
                   "`mesher = adaptive` to keep the tet count down\\)\\.\n")))
        << r.err;
    EXPECT_GT(std::stoul(m[1]), 0u);
    // ... and, at the layer, why and what would do (0.16 h repairs: 16 times finer)
    const std::string layer = "    interior_layer { material = FILM thickness = 0.005 }";
    EXPECT_NE(r.err.find("film.vol:6:5: warning: this layer is 0.005 thick, 0.01 of the lattice spacing h = 0.5: its "
                         "tets cannot be well shaped; a resolution about 16 times finer (h <= 0.0312) would do, with "
                         "`mesher = adaptive` to keep the tet count down\n    " +
                         layer + "\n        ^" + std::string(layer.size() - 5, '~') + "\n"),
              std::string::npos)
        << r.err;
    const Angles a = angles_of(dir, "film.vtu");
    EXPECT_TRUE(a.conforming);
    EXPECT_LT(a.min, 12.0);
    // the note's worst angle is the file's smallest dihedral, to the 3 digits printed
    EXPECT_NEAR(std::stod(m[2]), a.min, 0.006 * a.min) << r.err;
    EXPECT_LE(std::stod(m[3]), a.max * 1.0001) << r.err;
    // quiet means quiet
    auto q = run_strata("run film.vol -o film.vtu -q", dir);
    EXPECT_EQ(q.exit_code, 0);
    EXPECT_EQ(q.err.find("stay outside"), std::string::npos) << q.err;
    // and a model within the bounds gets no note
    write_file(dir / "thick.vol", std::regex_replace(std::string(kThinFilm), std::regex("0\\.005"), "0.3"));
    auto t = run_strata("run thick.vol -o thick.vtu", dir);
    EXPECT_EQ(t.exit_code, 0) << t.err;
    EXPECT_EQ(t.err.find("stay outside"), std::string::npos) << t.err;
    EXPECT_EQ(t.err.find("warning:"), std::string::npos) << t.err;
    const Angles b = angles_of(dir, "thick.vtu");
    EXPECT_GE(b.min, 12.0);
    EXPECT_LE(b.max, 162.0);
    // with the adaptive mesher already, the hints don't suggest it
    write_file(dir / "adaptive.vol",
               std::regex_replace(std::string(kThinFilm), std::regex("resolution = 4"), "resolution = 4 mesher = adaptive"));
    auto ad = run_strata("run adaptive.vol -o adaptive.vtu", dir);
    ASSERT_EQ(ad.exit_code, 0) << ad.err;
    EXPECT_NE(ad.err.find("adaptive.vol:6:5: warning: this layer is 0.005 thick, 0.01 of the lattice spacing h = 0.5: "
                          "its tets cannot be well shaped; a resolution about 16 times finer (h <= 0.0312) would do\n"),
              std::string::npos)
        << ad.err;
    EXPECT_TRUE(std::regex_search(ad.err, std::regex("grazes? each other; a finer `resolution` confines them\\.\n")))
        << ad.err;
    EXPECT_EQ(ad.err.find("mesher = adaptive"), std::string::npos) << ad.err;
}
