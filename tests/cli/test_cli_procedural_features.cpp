// `strata run` warns at a procedural layer whose material function has
// features thinner than the lattice edges (lost where they fall between two
// vertices of one material): slabs 0.03 wide every 0.3 across x, in a layer
// filling the lattice box [-1, 1]^3 at spacing 0.2 (resolution 10; a constant
// field, so no level cuts or warps move the lattice). The width, the
// materials and the resolution that would do follow from the script alone:
// an edge hides a slab only if its extent along x exceeds the slab's width,
// the longest extent of the BCC lattice's edges along x is h, so the lattice
// h / 0.03 = 6.7 times finer (7, h <= 0.03) resolves it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>

#include "support/test_support.h"

namespace {
namespace fs = std::filesystem;
using strata::test::run_command;
using strata::test::temp_dir;
using strata::test::write_file;

const char* kSlabs = R"(MATRIX = material { color = { 0.3 0.3 0.3 } }
SLAB = material { color = { 0.9 0.9 0.9 } }
BLOCK = volume {
  distance_field = SOLID
  layers = {
    interior_layer { material = SLABS thickness = fill }
  }
  resolution = 10
}
float SOLID(Vec3f &p) { return -1.0f; }
void SOLID_bounds(Vec3f &lo, Vec3f &hi) {
  lo = Vec3f(-1, -1, -1);
  hi = Vec3f(1, 1, 1); }
Material* SLABS(Vec3f &p) {
  float period = 0.3, width = 0.03;
  float u = p.x() + 0.013 - period * floor((p.x() + 0.013) / period);
  if (u < width) return Lookup("SLAB");
  return Lookup("MATRIX"); }
)";

// `strata ARGS` in dir with its own module cache (the script's C++); the
// runs skip the sliver repair, which has nothing to do with the warning.
strata::test::RunResult run_in(const fs::path& dir, const std::string& args) {
    return run_command("XDG_CACHE_HOME='" + (dir / "cache").string() + "' '" + STRATA_EXE + "' " + args, dir);
}

TEST(CliProceduralFeatures, RunWarnsAtTheLayerOfAFunctionWithFeaturesThinnerThanTheLattice) {
    auto dir = temp_dir("procfeat");
    write_file(dir / "slabs.vol", kSlabs);
    auto r = run_in(dir, "run slabs.vol -o slabs.vtu --no-repair");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string layer = "    interior_layer { material = SLABS thickness = fill }";
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        r.err, m,
        std::regex("slabs\\.vol:6:5: warning: the material function SLABS gives SLAB in features about 0\\.03 wide, "
                   "thinner than the lattice spacing h = 0\\.2 \\(e\\.g\\. at \\(([-0-9.e]+), ([-0-9.e]+), "
                   "([-0-9.e]+)\\)\\): on ([0-9.]+) % of the lattice edges in this layer it lies between two samples "
                   "of MATRIX and is lost there; a resolution about 7 times finer \\(h <= 0\\.03\\) would resolve it, "
                   "with `mesher = adaptive` to keep the tet count down\n")))
        << r.err;
    // then the layer's line and its caret line
    const std::string rest = m.suffix().str();
    const std::string caret = "    " + layer + "\n        ^" + std::string(layer.size() - 5, '~') + "\n";
    EXPECT_EQ(rest.substr(0, caret.size()), caret) << r.err;
    // the example lies in a slab (to the 3 digits printed)
    const double x = std::stod(m[1]);
    const double u = x + 0.013 - 0.3 * std::floor((x + 0.013) / 0.3);
    EXPECT_TRUE(u < 0.03 + 0.001 || u > 0.3 - 0.001) << x;
    const double pct = std::stod(m[4]);
    EXPECT_GT(pct, 0.5);
    EXPECT_LT(pct, 100.0);
    // once per layer
    EXPECT_EQ(r.err.find("warning:", m.position(0) + m.length(0)), std::string::npos) << r.err;
    // quiet means quiet
    auto q = run_in(dir, "run slabs.vol -o slabs.vtu --no-repair -q");
    EXPECT_EQ(q.exit_code, 0) << q.err;
    EXPECT_EQ(q.err.find("warning:"), std::string::npos) << q.err;
}

TEST(CliProceduralFeatures, SlabsWiderThanTheLatticeEdgesGetNoWarning) {
    // slabs 0.25 wide, gaps 0.3: both wider than any edge's extent along x
    // (h = 0.2), so never between two samples of the other material
    auto dir = temp_dir("procfeat-wide");
    write_file(dir / "wide.vol", std::regex_replace(std::string(kSlabs), std::regex("period = 0\\.3, width = 0\\.03"),
                                                    "period = 0.55, width = 0.25"));
    auto r = run_in(dir, "run wide.vol -o wide.vtu --no-repair");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("warning:"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("SLABS"), std::string::npos) << r.err;
}

}  // namespace
