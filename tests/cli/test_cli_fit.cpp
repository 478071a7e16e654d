// `strata run` fits interface vertices to their level sets by default
// (LatticeOptions::fit_interfaces); --no-fit keeps them on the levels. The
// models' volumes are read back through `strata info --json` and compared
// with the analytic ball's.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "support/test_support.h"

namespace {
using strata::test::info_number;
using strata::test::run_strata;
using strata::test::temp_dir;
using strata::test::write_file;

TEST(CliFit, InterfacesAreFittedUnlessNoFitIsGiven) {
    auto dir = temp_dir("cli-fit");
    write_file(dir / "ball.vol",
               "M = material { }\n"
               "B = volume { distance_field = sphere { radius = 1 }\n"
               "  layers = { interior_layer { material = M thickness = fill } }\n"
               "  resolution = 16 }\n");
    auto fit = run_strata("run ball.vol -o fit.vtu -v", dir);
    ASSERT_EQ(fit.exit_code, 0) << fit.err;
    auto cut = run_strata("run ball.vol -o cut.vtu -v --no-fit", dir);
    ASSERT_EQ(cut.exit_code, 0) << cut.err;
    const double ball = 4.0 / 3.0 * M_PI;
    // (the first "volume" of the JSON: the only material's)
    const double e_fit = std::abs(info_number(dir, "fit.vtu", "volume") - ball) / ball,
                 e_cut = std::abs(info_number(dir, "cut.vtu", "volume") - ball) / ball;
    EXPECT_LT(e_fit, 0.3 * e_cut) << e_fit << " against " << e_cut;
    // -v says how many vertices moved
    std::smatch m;
    ASSERT_TRUE(std::regex_search(fit.err, m, std::regex("; ([0-9]+) of ([0-9]+) interface vertices fitted to their level sets")))
        << fit.err;
    EXPECT_GT(std::stol(m[1]), std::stol(m[2]) / 2);
    EXPECT_NE(cut.err.find("; 0 of 0 interface vertices fitted to their level sets"), std::string::npos) << cut.err;
}

}  // namespace
