// The raw spec file of the paper's scripts parses cleanly and evaluates with
// only "undefined name" errors, for exactly the names the paper never defines.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "eval_test_util.h"
#include "support/test_support.h"

using namespace strata;
using namespace strata::lang;

TEST(PaperSpec, ParsesAndEvaluatesWithOnlyUndefinedNames) {
    std::filesystem::path spec = std::filesystem::path(STRATA_SHARED_DIR) / "spec" / "paper-scripts.vol";
    if (!std::filesystem::exists(spec)) GTEST_SKIP() << "spec file " << spec << " not found";
    std::string text = test::read_file(spec);

    // The meshes the paper names are not public: stand-ins in a search directory.
    auto dir = test::temp_dir("spec");
    for (const char* f : {"candy.obj", "almond.obj", "cat.obj", "cat_hull.obj", "roots.ppm"})
        test::write_file(dir / f, "");

    SourceFile file(spec.string(), text);
    DiagnosticEngine parse_diags;
    Script script = parse_script(file, parse_diags);
    EXPECT_FALSE(parse_diags.has_errors()) << parse_diags.render_to_string();

    DiagnosticEngine diags;
    EvalOptions options;
    options.search_dirs = {dir.string()};
    Program program = evaluate({&script}, options, diags);

    std::set<std::string> undefined;
    std::regex undefined_re("undefined name '([A-Za-z0-9_]+)'");
    for (const Diagnostic& d : diags.diagnostics()) {
        if (d.severity != Severity::Error) continue;
        std::smatch m;
        ASSERT_TRUE(std::regex_match(d.message, m, undefined_re)) << "unexpected error: " << d.message << "\n"
                                                                   << diags.render_to_string();
        undefined.insert(m[1].str());
    }
    // Materials, functions and models the paper uses but never defines.
    std::set<std::string> expected = {"WHITE_CHOCOLATE", "NUT",          "PINK_FROSTING", "FOIL_WRAPPER",
                                      "BUMPY",           "DIAGONAL",     "BRONZE",        "FIRED_CLAY",
                                      "TREE",            "BRICK_PAVING", "DIRT",          "TRUNK",
                                      "GROUND_PLANE",    "GARGOYLE",     "SHINY_BRONZE"};
    EXPECT_EQ(undefined, expected) << diags.render_to_string();
    // What the paper does define evaluates.
    EXPECT_TRUE(program.global("CHOCOLATE"));
    EXPECT_EQ(program.cpp_functions.size(), 6u);  // STRIPED_CHOCOLATE HAMMER WASH REMOVE_DIRT CLINGING POLISH
}
