// The formatter: canonical layout, comments kept, and for every script in the
// repository and the paper: parse(format(x)) is error-free and structurally
// equal to x, and format is idempotent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "support/test_support.h"
#include "tests/lang/parse_helpers.h"

using namespace strata::lang;
using strata::test::parse_text;
namespace fs = std::filesystem;

namespace {

std::string fmt(const std::string& text) {
    auto p = parse_text(text);
    EXPECT_EQ(p->diags.error_count(), 0) << p->errors();
    return format_script(p->script);
}

std::vector<std::string> comment_texts(const Script& s) {
    std::vector<std::string> v;
    for (const Comment& c : s.comments) v.push_back(c.text);
    std::sort(v.begin(), v.end());
    return v;
}

// Checks the three round-trip properties for one script text.
void check_round_trip(const std::string& text, const std::string& name) {
    SCOPED_TRACE(name);
    auto a = parse_text(text, name);
    if (a->diags.has_errors()) {
        if (name.find("error") == std::string::npos)
            ADD_FAILURE() << name << " has syntax errors:\n" << a->errors();
        return;  // scripts meant to show errors are exempt
    }
    std::string once = format_script(a->script);
    auto b = parse_text(once, name + " (formatted)");
    ASSERT_EQ(b->diags.error_count(), 0) << b->errors() << "\n--- formatted:\n" << once;
    EXPECT_TRUE(same_structure(a->script, b->script)) << once;
    EXPECT_EQ(comment_texts(a->script), comment_texts(b->script)) << once;
    std::string twice = format_script(b->script);
    EXPECT_EQ(once, twice);
}

}  // namespace

TEST(FormatRoundTrip, EveryScriptInTheRepositoryAndThePaper) {
    std::vector<fs::path> files;
    fs::path scripts = fs::path(STRATA_SOURCE_DIR) / "scripts";
    if (fs::is_directory(scripts))
        for (const auto& e : fs::recursive_directory_iterator(scripts))
            if (e.is_regular_file() && e.path().extension() == ".vol") files.push_back(e.path());
    if (fs::path paper = strata::test::paper_scripts(); !paper.empty()) files.push_back(paper);
    std::sort(files.begin(), files.end());
    if (files.empty()) GTEST_SKIP() << "no .vol scripts found under " << scripts << " nor the paper's scripts";
    for (const fs::path& f : files) check_round_trip(strata::test::read_file(f), f.string());
    std::cout << "[ checked  ] " << files.size() << " scripts\n";
}

TEST(FormatRoundTrip, AwkwardButValidInputs) {
    const char* inputs[] = {
        "",
        "// only a comment",
        "A=1 B={1 2}C=f{k=v}",
        "A = { { 1 2 } { 3 { 4 } } } B = {}",
        "OP {}\nOP2 { /* inside */ }\nL = { /* in list */ }",
        "A = /* before value */ 1 // after\nB = // line comment after '='\n  2",
        "A = f { k = // c1\n g { x = 1 } }",
        "A = { 1 /* one */ 2 // two\n 3 }",
        "/* a */ /* b */ A = 1 /* c */ /* d */\n\n\n\n/* e */",
        "A = \"tab\\there \\\"q\\\" \\\\ \\n\"",
        "float F(Vec3f &p) { return 1; } // after C++\nB = 1",
        "A = { 1111111111 2222222222 3333333333 4444444444 5555555555 6666666666 7777777777 8888888888 }",
        "A = /* multi\n line */ 1",
        "A = {\n\n 1\n\n\n 2\n\n}",
        "A = volume {\n  layers = { interior_layer { material = X thickness = fill } } }",
        "A = 1\r\nB = 2 // crlf\r\n",
        "X = f { a = 1 } // t\n\n// own\nY = 2",
    };
    for (const char* in : inputs) check_round_trip(in, std::string("input: ") + in);
}

TEST(Format, CanonicalLayout) {
    EXPECT_EQ(fmt("STRIPED_CANDY = volume { distance_field = surface_mesh { file = candy.obj }\n"
                  "layers = { interior_layer { material = CHOCOLATE thickness = fill }\n"
                  "exterior_layer { material = WHITE_CHOCOLATE thickness = 0.10 } } }\n"
                  "HAMMER { model = BRONZE_CAT position = { 1.08 0.79 0.29 } affects = { FIRED_CLAY } }\n"
                  "E = f { } L = { }"),
              "STRIPED_CANDY = volume {\n"
              "  distance_field = surface_mesh {\n"
              "    file = candy.obj\n"
              "  }\n"
              "  layers = {\n"
              "    interior_layer {\n"
              "      material = CHOCOLATE\n"
              "      thickness = fill\n"
              "    }\n"
              "    exterior_layer {\n"
              "      material = WHITE_CHOCOLATE\n"
              "      thickness = 0.10\n"
              "    }\n"
              "  }\n"
              "}\n"
              "HAMMER {\n"
              "  model = BRONZE_CAT\n"
              "  position = { 1.08 0.79 0.29 }\n"
              "  affects = { FIRED_CLAY }\n"
              "}\n"
              "E = f { }\n"
              "L = { }\n");
}

TEST(Format, LongListsGoOneItemPerLine) {
    std::string items;
    for (int i = 0; i < 20; ++i) items += " 0.12345";
    std::string out = fmt("A = {" + items + " }");
    std::string expected = "A = {\n";
    for (int i = 0; i < 20; ++i) expected += "  0.12345\n";
    expected += "}\n";
    EXPECT_EQ(out, expected);
    EXPECT_EQ(fmt("A = { { 1 2 } { 3 4 } }"), "A = { { 1 2 } { 3 4 } }\n");
}

TEST(Format, CommentsStayInPlace) {
    EXPECT_EQ(fmt("/* header */\n\nCHOCOLATE = material { color = { 0.31 0.17 0.15 }\n"
                  "  density = 1100 /* kg/m^3 */\n  /* etc. */ }\n// trailer\n"),
              "/* header */\n"
              "\n"
              "CHOCOLATE = material {\n"
              "  color = { 0.31 0.17 0.15 }\n"
              "  density = 1100 /* kg/m^3 */\n"
              "  /* etc. */\n"
              "}\n"
              "// trailer\n");
    // A line comment between '=' and the value moves to the end of the line.
    EXPECT_EQ(fmt("A = // why\n  1\n"), "A = 1 // why\n");
    // A comment inside a short list makes it multi-line.
    EXPECT_EQ(fmt("A = { 1 /* one */ 2 }"), "A = {\n  1 /* one */\n  2\n}\n");
}

TEST(Format, BlankLinesCollapseToOne) {
    EXPECT_EQ(fmt("A = 1\n\n\n\nB = 2\nC = 3\n"), "A = 1\n\nB = 2\nC = 3\n");
}

TEST(Format, StringsAreRequotedAndNumbersKeepTheirSpelling) {
    EXPECT_EQ(fmt("A = \"a\\\"b\\\\c\\td\"\nB = 0.10\nC = +7\nD = 1e-3\nE = .5"),
              "A = \"a\\\"b\\\\c\\td\"\nB = 0.10\nC = +7\nD = 1e-3\nE = .5\n");
}

TEST(Format, CppFunctionsAreVerbatim) {
    std::string cpp = "void  HAMMER(Model *model,\n    float size = 1.0) {\n  FEM(model);   }";
    EXPECT_EQ(fmt("A = 1\n" + cpp + "\nHAMMER { model = A }"),
              "A = 1\n" + cpp + "\nHAMMER {\n  model = A\n}\n");
}

TEST(Format, WorksOnATreeBuiltByHand) {
    Script s;
    Statement st;
    st.kind = StatementKind::Assignment;
    st.name = "R";
    st.value = std::make_unique<Value>();
    st.value->kind = ValueKind::Float;
    st.value->number = 0.25;
    s.statements.push_back(std::move(st));
    Statement op;
    op.kind = StatementKind::Operation;
    op.name = "save";
    Argument a;
    a.key = "n";
    a.value = std::make_unique<Value>();
    a.value->kind = ValueKind::Integer;
    a.value->integer = 3;
    op.args.push_back(std::move(a));
    s.statements.push_back(std::move(op));
    EXPECT_EQ(format_script(s), "R = 0.25\nsave {\n  n = 3\n}\n");
}

TEST(SameStructure, DetectsEveryKindOfDifference) {
    auto base = parse_text("A = f { k = 1 l = { 2 x } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }");
    ASSERT_FALSE(base->diags.has_errors());
    auto same = parse_text("A = f {\n k = 1\n l = { 2 x }\n}\n// note\nOP { m = \"s\" } float F(int a = 1) { }");
    EXPECT_TRUE(same_structure(base->script, same->script));
    for (const char* other : {
             "A = f { k = 2 l = { 2 x } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }",    // number
             "A = f { k = 1.0 l = { 2 x } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }",  // kind
             "A = f { j = 1 l = { 2 x } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }",    // key
             "A = g { k = 1 l = { 2 x } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }",    // callee
             "A = f { k = 1 l = { 2 y } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }",    // name
             "A = f { k = 1 l = { 2 } }\nOP { m = \"s\" }\nfloat F(int a = 1) { }",      // list length
             "A = f { k = 1 l = { 2 x } }\nOP { m = \"t\" }\nfloat F(int a = 1) { }",    // string
             "A = f { k = 1 l = { 2 x } }\nOQ { m = \"s\" }\nfloat F(int a = 1) { }",    // operation name
             "A = f { k = 1 l = { 2 x } }\nOP { m = \"s\" }\nfloat F(int a = 2) { }",    // C++ default
             "A = f { k = 1 l = { 2 x } }\nOP { m = \"s\" }",                             // statement count
             "A = f { k = 1 l = { 2 x } }\nOP = { m }\nfloat F(int a = 1) { }",          // statement kind
         }) {
        auto o = parse_text(other);
        ASSERT_FALSE(o->diags.has_errors()) << other << o->errors();
        EXPECT_FALSE(same_structure(base->script, o->script)) << other;
    }
}
