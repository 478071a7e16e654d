// The strata command line, run as a process: exit codes, usage errors,
// check / doc / fmt, -D / -I / STRATA_PATH, and the paper's scripts.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.h"

using namespace strata;
using test::run_strata;
namespace fs = std::filesystem;

namespace {

const char* kGood =
    "M = material { color = { 0.9 0.1 0.1 } }\n"
    "BALL = volume {\n"
    "  distance_field = sphere { radius = R }\n"
    "  layers = { interior_layer { material = M thickness = fill } } }\n"
    "R = 1.0\n";

struct Dir {
    fs::path path = test::temp_dir("cli");
    std::string file(const std::string& name, const std::string& text) {
        test::write_file(path / name, text);
        return std::string(1, '\'').append((path / name).string()).append(1, '\'');
    }
};

}  // namespace

TEST(Cli, Version) {
    auto r = run_strata("--version");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out, std::string("strata ") + STRATA_VERSION + "\n");
}

TEST(Cli, HelpForEachCommand) {
    auto r = run_strata("--help");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("usage: strata <command>"), std::string::npos);
    EXPECT_EQ(run_strata("-h").exit_code, 0);
    for (std::string c : {"check", "run", "doc", "fmt"}) {
        for (std::string flag : {"--help", "-h"}) {
            auto h = run_strata(c + " " + flag);
            EXPECT_EQ(h.exit_code, 0) << c;
            EXPECT_EQ(h.out.rfind("usage: strata " + c, 0), 0u) << h.out;
            EXPECT_EQ(h.err, "");
        }
    }
}

TEST(Cli, UsageErrors) {
    auto none = run_strata("");
    EXPECT_EQ(none.exit_code, 64);
    EXPECT_EQ(none.err, "strata: error: no command given\nTry 'strata --help'.\n");

    auto cmd = run_strata("chek x.vol");
    EXPECT_EQ(cmd.exit_code, 64);
    EXPECT_EQ(cmd.err,
              "strata: error: unknown command 'chek'\n"
              "strata: note: did you mean 'check'?\n"
              "Try 'strata --help'.\n");

    auto opt = run_strata("run --resolutoin 64 x.vol");
    EXPECT_EQ(opt.exit_code, 64);
    EXPECT_EQ(opt.err,
              "strata: error: unknown option '--resolutoin'\n"
              "strata: note: did you mean '--resolution'?\n"
              "Try 'strata run --help'.\n");

    auto top = run_strata("--verison");
    EXPECT_EQ(top.exit_code, 64);
    EXPECT_NE(top.err.find("did you mean '--version'?"), std::string::npos);

    EXPECT_EQ(run_strata("check").exit_code, 64);
    EXPECT_EQ(run_strata("run").exit_code, 64);
    EXPECT_EQ(run_strata("fmt").exit_code, 64);
    EXPECT_EQ(run_strata("run x.vol -o").exit_code, 64);  // option without its value
    EXPECT_EQ(run_strata("run x.vol --resolution abc").exit_code, 64);
    EXPECT_EQ(run_strata("run x.vol --resolution 0").exit_code, 64);
    EXPECT_EQ(run_strata("run x.vol --threads -2").exit_code, 64);
    EXPECT_EQ(run_strata("run x.vol --max-memory 12Q").exit_code, 64);
    EXPECT_EQ(run_strata("run x.vol -q -v").exit_code, 64);
    EXPECT_EQ(run_strata("check x.vol --diagnostics=xml").exit_code, 64);
    EXPECT_EQ(run_strata("fmt --check --stdout x.vol").exit_code, 64);
    EXPECT_EQ(run_strata("check --no-native x.vol").exit_code, 64);  // a run option, not a check one
}

TEST(Cli, CheckGoodScript) {
    Dir d;
    auto r = run_strata("check " + d.file("good.vol", kGood));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, "");
}

TEST(Cli, CheckScriptError) {
    Dir d;
    std::string f = d.file("bad.vol", "S = sphere { radius = 1 radius = 2 }\n");
    auto r = run_strata("check " + f);
    EXPECT_EQ(r.exit_code, 65);
    std::string path = (d.path / "bad.vol").string();
    EXPECT_EQ(r.err, path +
                         ":1:25: error: duplicate key 'radius' for 'sphere'\n"
                         "    S = sphere { radius = 1 radius = 2 }\n"
                         "                            ^~~~~~\n" +
                         path +
                         ":1:14: note: 'radius' is first given here\n"
                         "    S = sphere { radius = 1 radius = 2 }\n"
                         "                 ^~~~~~\n");
}

TEST(Cli, CheckSyntaxErrorIsAScriptError) {
    Dir d;
    auto r = run_strata("check " + d.file("syntax.vol", "S = sphere { radius = }\n"));
    EXPECT_EQ(r.exit_code, 65);
    EXPECT_NE(r.err.find("error:"), std::string::npos);
}

TEST(Cli, MissingInput) {
    Dir d;
    std::string missing = (d.path / "nope.vol").string();
    auto r = run_strata("check '" + missing + "'");
    EXPECT_EQ(r.exit_code, 66);
    EXPECT_EQ(r.err, "strata: error: cannot open '" + missing + "': No such file or directory\n");
    EXPECT_EQ(run_strata("run '" + missing + "'").exit_code, 66);
    EXPECT_EQ(run_strata("fmt '" + missing + "'").exit_code, 66);
    auto dir = run_strata("check '" + d.path.string() + "'");
    EXPECT_EQ(dir.exit_code, 66);
    EXPECT_EQ(dir.err, "strata: error: cannot read '" + d.path.string() + "': it is a directory\n");
}

TEST(Cli, DefinesOverrideAndAreTyped) {
    Dir d;
    std::string f = d.file("good.vol", kGood);
    EXPECT_EQ(run_strata("check " + f + " -D R=2.5").exit_code, 0);
    EXPECT_EQ(run_strata("check " + f + " -DR=3").exit_code, 0);
    auto list = run_strata("check " + f + " -D 'R={1 2 3}'");
    EXPECT_EQ(list.exit_code, 65);
    EXPECT_NE(list.err.find("wrong type for 'radius' of 'sphere': expected float, got list of 3 items"),
              std::string::npos)
        << list.err;
    // A name never assigned: a warning, not an error.
    auto unused = run_strata("check " + f + " -D RADIUS=2");
    EXPECT_EQ(unused.exit_code, 0);
    EXPECT_EQ(unused.err,
              "-D RADIUS:1:1: warning: -D RADIUS: no script assigns 'RADIUS'\n"
              "    2\n"
              "    ^\n");
    EXPECT_EQ(run_strata("check -q " + f + " -D RADIUS=2").err, "");
    auto malformed = run_strata("check " + f + " -D R");
    EXPECT_EQ(malformed.exit_code, 64);
    EXPECT_EQ(malformed.err, "strata: error: malformed -D 'R': expected NAME=VALUE\n");
    EXPECT_EQ(run_strata("check " + f + " -D 'R={1 2'").exit_code, 64);
}

TEST(Cli, IncludeDirsAndStrataPath) {
    Dir d;
    test::write_file(d.path / "lib" / "shape.obj", "");
    std::string f = d.file("s/uses_lib.vol", "F = surface_mesh { file = shape.obj }\n");
    auto without = run_strata("check " + f);
    EXPECT_EQ(without.exit_code, 65);
    EXPECT_NE(without.err.find("cannot find file 'shape.obj'"), std::string::npos);
    EXPECT_EQ(run_strata("check -I '" + (d.path / "lib").string() + "' " + f).exit_code, 0);
    EXPECT_EQ(run_strata("check " + f, d.path).exit_code, 65);
    auto env = test::run_command("STRATA_PATH='/nonexistent:" + (d.path / "lib").string() + "' '" + STRATA_EXE +
                                 "' check " + f);
    EXPECT_EQ(env.exit_code, 0) << env.err;
}

TEST(Cli, JsonDiagnostics) {
    Dir d;
    auto r = run_strata("check --diagnostics=json " + d.file("bad.vol", "S = spher { }\n"));
    EXPECT_EQ(r.exit_code, 65);
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.front(), '[');
    EXPECT_NE(r.err.find("\"severity\":\"error\""), std::string::npos);
    EXPECT_NE(r.err.find("\"message\":\"unknown function 'spher'\""), std::string::npos);
    EXPECT_NE(r.err.find("\"line\":1,\"column\":5"), std::string::npos);
    // A clean check in JSON mode prints an empty array.
    auto ok = run_strata("check --diagnostics=json " + d.file("good.vol", kGood));
    EXPECT_EQ(ok.exit_code, 0);
    EXPECT_EQ(ok.err, "[]\n");
}

TEST(Cli, SeveralScriptsAreOneEnvironment) {
    Dir d;
    std::string base = d.file("base.vol", kGood);
    std::string session = d.file("session.vol", "HAMMER { model = BALL position = { 0 1 0 } }\n");
    EXPECT_EQ(run_strata("check " + base + " " + session).exit_code, 0);
    auto alone = run_strata("check " + session);
    EXPECT_EQ(alone.exit_code, 65);
    EXPECT_NE(alone.err.find("undefined name 'BALL'"), std::string::npos);
}

TEST(Cli, RunStopsAtScriptErrorsBeforeBuilding) {
    Dir d;
    auto r = run_strata("run " + d.file("bad.vol", "V = volume { distance_field = 1 layers = { } }\n"));
    EXPECT_EQ(r.exit_code, 65);
    EXPECT_NE(r.err.find("expected distance_field, got integer"), std::string::npos) << r.err;
}

TEST(Cli, RunCannotCreateOutput) {
    Dir d;
    std::string f = d.file("good.vol", kGood);
    auto r = run_strata("run " + f + " -o '" + (d.path / "no" / "such" / "dir" / "out.vtu").string() + "'");
    EXPECT_EQ(r.exit_code, 73);
    EXPECT_NE(r.err.find("cannot create"), std::string::npos) << r.err;
    auto named = run_strata("run " + f + " -o 'BALL=" + (d.path / "missing" / "b.vtu").string() + "'");
    EXPECT_EQ(named.exit_code, 73);
}

TEST(Cli, RunNeverSucceedsSilentlyAfterAnError) {
    // Whatever the binding layer can build today, an exit code of 0 must come
    // with no error, and a failure must say why.
    Dir d;
    auto r = run_strata("run -q --resolution 16 --threads 1 " + d.file("good.vol", kGood) + " -o '" +
                        (d.path / "out.vtu").string() + "'");
    if (r.exit_code == 0) {
        EXPECT_EQ(r.err.find("error:"), std::string::npos) << r.err;
    } else {
        EXPECT_NE(r.err.find("error"), std::string::npos) << "exit " << r.exit_code << " without a message";
        EXPECT_NE(r.exit_code, 64);
    }
}

TEST(Cli, Doc) {
    auto list = run_strata("doc");
    EXPECT_EQ(list.exit_code, 0);
    for (const char* name : {"material", "interior_layer", "surface_mesh", "union", "volume", "precedence", "HAMMER",
                             "save", "2D_EXTRUDE"})
        EXPECT_NE(list.out.find(std::string("  ") + name + " "), std::string::npos) << name;
    auto one = run_strata("doc interior_layer");
    EXPECT_EQ(one.exit_code, 0);
    EXPECT_EQ(one.out.rfind(
                  "interior_layer { material: substance, thickness: thickness = 1.0, velocity: velocity (optional), accuracy: float (optional) }\n",
                  0),
              0u);
    auto typo = run_strata("doc intrior_layer");
    EXPECT_EQ(typo.exit_code, 64);
    EXPECT_NE(typo.err.find("did you mean 'interior_layer'?"), std::string::npos);
    auto md = run_strata("doc --markdown");
    EXPECT_EQ(md.exit_code, 0);
    EXPECT_TRUE(md.out == test::read_file(fs::path(STRATA_SOURCE_DIR) / "docs" / "reference.md"))
        << "docs/reference.md is stale: run `strata doc --markdown > docs/reference.md`";
}

TEST(Cli, WriteErrorOnStandardOutput) {
    auto r = test::run_command(std::string("( '") + STRATA_EXE + "' doc --markdown >/dev/full )");
    EXPECT_EQ(r.exit_code, 74);
}

TEST(Cli, Fmt) {
    Dir d;
    const std::string messy = "S = sphere {radius=1   center={0 0 0}}\n// kept\nM=material{}\n";
    std::string f = d.file("messy.vol", messy);
    auto check = run_strata("fmt --check " + f);
    EXPECT_EQ(check.exit_code, 1);
    EXPECT_EQ(check.out, "");
    EXPECT_EQ(check.err, "");
    EXPECT_EQ(test::read_file(d.path / "messy.vol"), messy);  // --check changes nothing

    auto printed = run_strata("fmt --stdout " + f);
    EXPECT_EQ(printed.exit_code, 0);
    EXPECT_NE(printed.out, messy);
    EXPECT_NE(printed.out.find("// kept"), std::string::npos);
    EXPECT_EQ(test::read_file(d.path / "messy.vol"), messy);

    auto rewrite = run_strata("fmt " + f);
    EXPECT_EQ(rewrite.exit_code, 0) << rewrite.err;
    EXPECT_EQ(test::read_file(d.path / "messy.vol"), printed.out);
    EXPECT_EQ(run_strata("fmt --check " + f).exit_code, 0);
    // Formatting keeps the meaning: the formatted script checks the same.
    EXPECT_EQ(run_strata("check " + f).exit_code, 0);

    auto bad = run_strata("fmt " + d.file("bad.vol", "S = sphere { radius = }\n"));
    EXPECT_EQ(bad.exit_code, 65);
    EXPECT_EQ(test::read_file(d.path / "bad.vol"), "S = sphere { radius = }\n");
}

TEST(Cli, PaperScriptsCheck) {
    STRATA_SKIP_WITHOUT(cat, "meshes/cat_lowres.obj");
    fs::path meshes = cat.parent_path();
    fs::path paper = fs::path(STRATA_SOURCE_DIR) / "scripts" / "paper";
    std::vector<std::string> names = {"striped_candy.vol", "almond_candy.vol",     "almond_candy_2.vol",
                                      "union_candy.vol",   "lumpy_candy.vol",      "lumpy_candy_desugared.vol",
                                      "hammer_tool.vol",   "wash_tool.vol",        "bronze_cat.vol",
                                      "polish_tool.vol",   "urban_tree.vol",       "weathered_statue.vol"};
    std::string all;
    for (auto& n : names) {
        fs::path p = paper / n;
        ASSERT_TRUE(fs::exists(p)) << p;
        all += " '" + p.string() + "'";
        auto one = run_strata("check -q -I '" + meshes.string() + "' '" + p.string() + "'");
        EXPECT_EQ(one.exit_code, 0) << n << "\n" << one.err;
    }
    auto r = run_strata("check -I '" + meshes.string() + "'" + all);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
}

TEST(Cli, PaperScriptsThatNeedNoSharedDataCheckAnywhere) {
    // The candy scripts only use meshes committed beside them.
    fs::path paper = fs::path(STRATA_SOURCE_DIR) / "scripts" / "paper";
    for (const char* n : {"striped_candy.vol", "almond_candy.vol", "almond_candy_2.vol", "union_candy.vol",
                          "lumpy_candy.vol", "lumpy_candy_desugared.vol", "wash_tool.vol", "urban_tree.vol"}) {
        auto r = run_strata("check '" + (paper / n).string() + "'", fs::temp_directory_path());
        EXPECT_EQ(r.exit_code, 0) << n << "\n" << r.err;
    }
}
