// `strata info`: the figures it reports agree with an independent reader
// (VTK's own, through the Debian python3-vtk9) and with analytic volumes.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "support/test_support.h"

namespace {
using strata::test::run_command;
using strata::test::run_strata;
using strata::test::temp_dir;
using strata::test::write_file;

const char* kShells = R"(
CORE = material { color = { 1 0 0 } }
SHELL = material { color = { 0 0 1 } }
BALL = volume {
  distance_field = sphere { radius = 1 }
  layers = {
    interior_layer { material = SHELL thickness = 0.3 }
    interior_layer { material = CORE thickness = fill } } }
)";

long json_integer(const std::string& json, const std::string& key) {
    std::smatch m;
    std::regex re("\"" + key + "\": ([0-9]+)");
    if (!std::regex_search(json, m, re)) return -1;
    return std::stol(m[1]);
}

TEST(CliInfo, ReportsWhatVtkReadsAndAnalyticVolumes) {
    auto dir = temp_dir("info");
    write_file(dir / "ball.vol", kShells);
    auto built = run_strata("run ball.vol -o ball.vtu --resolution 24 -q", dir);
    ASSERT_EQ(built.exit_code, 0) << built.err;

    auto info = run_strata("info ball.vtu --json", dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    long tets = json_integer(info.out, "tets");
    long vertices = json_integer(info.out, "vertices");
    EXPECT_NE(info.out.find("\"conforming\": true"), std::string::npos) << info.out;

    auto vtk = run_command(std::string("'") + STRATA_PYTHON +
                               "' -c \"import vtk; r=vtk.vtkXMLUnstructuredGridReader(); r.SetFileName('ball.vtu');"
                               " r.Update(); g=r.GetOutput(); print(g.GetNumberOfCells(), g.GetNumberOfPoints())\"",
                           dir);
    ASSERT_EQ(vtk.exit_code, 0) << vtk.err;
    long vtk_cells = 0, vtk_points = 0;
    ASSERT_EQ(std::sscanf(vtk.out.c_str(), "%ld %ld", &vtk_cells, &vtk_points), 2) << vtk.out;
    EXPECT_EQ(tets, vtk_cells);
    EXPECT_EQ(vertices, vtk_points);

    // Text form: per-material volumes close to the analytic shells.
    auto text = run_strata("info ball.vtu", dir);
    ASSERT_EQ(text.exit_code, 0);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text.out, m, std::regex("CORE\\s+[0-9]+\\s+[0-9]+\\s+([0-9.eE+-]+)"))) << text.out;
    double core = std::stod(m[1]);
    ASSERT_TRUE(std::regex_search(text.out, m, std::regex("SHELL\\s+[0-9]+\\s+[0-9]+\\s+([0-9.eE+-]+)"))) << text.out;
    double shell = std::stod(m[1]);
    const double pi = std::acos(-1.0);
    EXPECT_NEAR(core, 4.0 / 3.0 * pi * std::pow(0.7, 3), 0.02 * 4.0 / 3.0 * pi * std::pow(0.7, 3));
    EXPECT_NEAR(shell, 4.0 / 3.0 * pi * (1 - std::pow(0.7, 3)), 0.02 * 4.0 / 3.0 * pi * (1 - std::pow(0.7, 3)));
}

TEST(CliInfo, UsageAndMissingFiles) {
    EXPECT_EQ(run_strata("info").exit_code, 64);
    auto missing = run_strata("info /nonexistent/model.vtu");
    EXPECT_EQ(missing.exit_code, 66);
    EXPECT_EQ(missing.err, "strata: error: /nonexistent/model.vtu: no such file\n");
    auto dir = temp_dir("info-bad");
    write_file(dir / "junk.vtu", "this is not a VTK file\n");
    auto junk = run_strata("info junk.vtu", dir);
    EXPECT_EQ(junk.exit_code, 65) << junk.err;
    EXPECT_NE(junk.err.find("junk.vtu"), std::string::npos) << junk.err;
}

}  // namespace
