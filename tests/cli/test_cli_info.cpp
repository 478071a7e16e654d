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

double json_number(const std::string& json, const std::string& pattern) {
    std::smatch m;
    if (!std::regex_search(json, m, std::regex(pattern + "([-0-9.eE+]+)"))) return NAN;
    return std::stod(m[1]);
}

// The quality figures against the same formulas computed apart, in numpy
// from VTK's reading of the file: the paper's Quality(t) = 0.7 A + 0.3 V
// (A = 10 min(1, sqrt(2 min solid angle)), solid angles by Van Oosterom &
// Strackee; V = 10 min(1, sqrt(volume / (total / count)))), the dihedral
// range and the tets outside 12..162 degrees.
TEST(CliInfo, QualityFiguresAgreeWithAnIndependentComputation) {
    auto dir = temp_dir("info-quality");
    // a shell far thinner than the lattice spacing: some tets are bad
    write_file(dir / "ball.vol", std::regex_replace(std::string(kShells), std::regex("thickness = 0\\.3"), "thickness = 0.01"));
    ASSERT_EQ(run_strata("run ball.vol -o ball.vtu --resolution 8 --no-repair -q", dir).exit_code, 0);
    auto info = run_strata("info ball.vtu --json", dir);
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const char* script = R"(
import vtk, numpy as np
from vtk.util.numpy_support import vtk_to_numpy as v2n
r = vtk.vtkXMLUnstructuredGridReader(); r.SetFileName('ball.vtu'); r.Update(); g = r.GetOutput()
P = v2n(g.GetPoints().GetData()).astype(float)
X = P[v2n(g.GetCells().GetConnectivityArray()).reshape(-1, 4)]
a, b, c, d = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
dot = lambda x, y: np.einsum('ij,ij->i', x, y)
vol = dot(b - a, np.cross(c - a, d - a)) / 6
def solid(p, q, r, s):
    u, v, w = q - p, r - p, s - p
    lu, lv, lw = (np.linalg.norm(x, axis=1) for x in (u, v, w))
    return 2 * np.arctan2(np.abs(dot(u, np.cross(v, w))), lu * lv * lw + dot(u, v) * lw + dot(u, w) * lv + dot(v, w) * lu)
om = np.minimum.reduce([solid(a, b, c, d), solid(b, a, c, d), solid(c, a, b, d), solid(d, a, b, c)])
ideal = vol.sum() / len(vol)
A = 10 * np.minimum(1, np.sqrt(2 * om))
V = 10 * np.minimum(1, np.sqrt(np.maximum(vol, 0) / ideal))
Q = np.where(vol > 0, 0.7 * A + 0.3 * V, 0)
ang = []
for i, j, k, l in [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1)]:
    e = X[:, j] - X[:, i]
    n1, n2 = np.cross(e, X[:, k] - X[:, i]), np.cross(e, X[:, l] - X[:, i])
    ang.append(np.degrees(np.arccos(np.clip(dot(n1, n2) / np.linalg.norm(n1, axis=1) / np.linalg.norm(n2, axis=1), -1, 1))))
ang = np.array(ang)
bad = int(((ang.min(0) < 12) | (ang.max(0) > 162)).sum())
print(repr(Q.min()), repr(Q.mean()), bad, repr(ang.min()), repr(ang.max()))
)";
    write_file(dir / "quality.py", script);
    auto py = run_command(std::string("'") + STRATA_PYTHON + "' quality.py", dir);
    ASSERT_EQ(py.exit_code, 0) << py.err;
    double qmin = 0, qmean = 0, dmin = 0, dmax = 0;
    long bad = -1;
    ASSERT_EQ(std::sscanf(py.out.c_str(), "%lf %lf %ld %lf %lf", &qmin, &qmean, &bad, &dmin, &dmax), 5) << py.out;
    ASSERT_GT(bad, 0) << "unrepaired, some tets are outside the bounds";
    EXPECT_NEAR(json_number(info.out, "\"quality\": \\{\"min\": "), qmin, 1e-9 * qmin) << info.out;
    EXPECT_NEAR(json_number(info.out, "\"quality\": \\{\"min\": [-0-9.eE+]+, \"mean\": "), qmean, 1e-9 * qmean);
    EXPECT_EQ(json_integer(info.out, "outside_12_162_deg"), bad);
    // (numpy's arccos and the runtime's angle formula differ in the last digits)
    EXPECT_NEAR(json_number(info.out, "\"dihedral_deg\": \\{\"min\": "), dmin, 1e-9 * dmax);
    EXPECT_NEAR(json_number(info.out, "\"dihedral_deg\": \\{\"min\": [-0-9.eE+]+, \"max\": "), dmax, 1e-9 * dmax);
    // the histogram counts every tet
    std::smatch m;
    ASSERT_TRUE(std::regex_search(info.out, m, std::regex("\"quality\": \\{[^}]*\"histogram\": \\[([0-9, ]+)\\]")));
    long sum = 0;
    std::string h = m[1];
    const std::regex count("[0-9]+");
    for (std::sregex_iterator it(h.begin(), h.end(), count), end; it != end; ++it) sum += std::stol(it->str());
    EXPECT_EQ(sum, json_integer(info.out, "tets"));
    // text form: the same figures, labelled
    auto text = run_strata("info ball.vtu", dir);
    EXPECT_NE(text.out.find("bad tets      " + std::to_string(bad) + " with a dihedral angle under 12 or over 162 deg\n"),
              std::string::npos) << text.out;
    EXPECT_NE(text.out.find("(paper §4.4: 0.7 shape + 0.3 size, 0..10, size against volume / tets)"), std::string::npos);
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
