// Syntax errors and the diagnostics renderer, by exact text: the message, the
// source line indented by four spaces, and the caret line under it.
#include <gtest/gtest.h>

#include "tests/lang/parse_helpers.h"

using namespace strata::lang;
using strata::test::parse_text;

namespace {

std::string errors_of(const std::string& text) { return parse_text(text)->errors(); }

}  // namespace

// ---------------------------------------------------------------- syntax errors

TEST(ParseDiagnostics, UnterminatedComment) {
    EXPECT_EQ(errors_of("A = 1\n  /* never closed\nB = 2\n"),
              "t.vol:2:3: error: unterminated comment: this '/*' has no closing '*/'; add '*/' where the comment ends\n"
              "      /* never closed\n"
              "      ^~\n");
}

TEST(ParseDiagnostics, UnterminatedCommentInsideABlockGivesNoUnclosedBraceError) {
    EXPECT_EQ(errors_of("A = volume {\n  x = 1 /* }\n"),
              "t.vol:2:9: error: unterminated comment: this '/*' has no closing '*/'; add '*/' where the comment ends\n"
              "      x = 1 /* }\n"
              "            ^~\n");
}

TEST(ParseDiagnostics, UnterminatedString) {
    EXPECT_EQ(errors_of("A = \"abc\nB = 2\n"),
              "t.vol:1:5: error: unterminated string: add a closing '\"' before the end of the line\n"
              "    A = \"abc\n"
              "        ^~~~\n");
}

TEST(ParseDiagnostics, UnknownEscape) {
    EXPECT_EQ(errors_of("A = \"C:\\data\"\n"),
              "t.vol:1:8: error: unknown escape sequence '\\d' in string; the escapes are \\\\ \\\" \\n \\t \\r "
              "(write \\\\ for a backslash)\n"
              "    A = \"C:\\data\"\n"
              "           ^~\n");
}

TEST(ParseDiagnostics, UnclosedBraceAtEndOfFile) {
    EXPECT_EQ(errors_of("A = volume {\n  x = 1\n\n"),
              "t.vol:1:12: error: this '{' is never closed; add the matching '}'\n"
              "    A = volume {\n"
              "               ^\n"
              "t.vol:2:8: note: the file ends here, with the '{' still open\n"
              "      x = 1\n"
              "           ^\n");
}

TEST(ParseDiagnostics, SeveralUnclosedBraces) {
    EXPECT_EQ(errors_of("A = volume {\n  layers = {\n    interior_layer { thickness = fill }\n"),
              "t.vol:2:12: error: this '{' is never closed; add the matching '}'\n"
              "      layers = {\n"
              "               ^\n"
              "t.vol:3:40: note: the file ends here, with the '{' still open\n"
              "        interior_layer { thickness = fill }\n"
              "                                           ^\n"
              "t.vol:1:12: note: this '{' is not closed either\n"
              "    A = volume {\n"
              "               ^\n");
}

TEST(ParseDiagnostics, UnclosedBraceLocatedByIndentation) {
    EXPECT_EQ(errors_of("A = volume {\n"
                        "  distance_field = surface_mesh {\n"
                        "    file = candy.obj\n"
                        "  layers = {\n"
                        "    interior_layer {\n"
                        "      material = X\n"
                        "      thickness = fill } } }\n"
                        "B = material { density = 1 }\n"),
              "t.vol:2:33: error: this '{' is never closed; add the matching '}'\n"
              "      distance_field = surface_mesh {\n"
              "                                    ^\n"
              "t.vol:4:3: note: the '}' is probably missing before this line (it is indented no deeper than the line "
              "of the '{')\n"
              "      layers = {\n"
              "      ^\n");
}

TEST(ParseDiagnostics, UnclosedTopLevelStatementFollowedByAnother) {
    EXPECT_EQ(errors_of("A = material {\n  density = 1\nB = material {\n  density = 2 }\n"),
              "t.vol:1:14: error: this '{' is never closed; add the matching '}'\n"
              "    A = material {\n"
              "                 ^\n"
              "t.vol:3:1: note: the '}' is probably missing before this line (it is indented no deeper than the line "
              "of the '{')\n"
              "    B = material {\n"
              "    ^\n");
}

TEST(ParseDiagnostics, UnexpectedClosingBrace) {
    EXPECT_EQ(errors_of("A = 1 }\nB = 2\n"),
              "t.vol:1:7: error: unexpected '}': there is no open '{' for it to close; remove it\n"
              "    A = 1 }\n"
              "          ^\n");
}

TEST(ParseDiagnostics, BadNumbers) {
    EXPECT_EQ(errors_of("A = 1.2.3\nB = { 1e 2 }\nC = --3\n"),
              "t.vol:1:5: error: invalid number '1.2.3' (more than one decimal point); numbers look like 42, -0.5, .5 "
              "or 1e-3\n"
              "    A = 1.2.3\n"
              "        ^~~~~\n"
              "t.vol:2:7: error: invalid number '1e' (the exponent has no digits); numbers look like 42, -0.5, .5 or "
              "1e-3\n"
              "    B = { 1e 2 }\n"
              "          ^~\n"
              "t.vol:3:5: error: invalid number '--3' (more than one sign); numbers look like 42, -0.5, .5 or 1e-3\n"
              "    C = --3\n"
              "        ^~~\n");
}

TEST(ParseDiagnostics, CppBlockWithoutClosingBraceResumes) {
    EXPECT_EQ(errors_of("float SHADE(Vec3f &p) {\n  if (p.x() > 0) { return 1; }\n  return 0;\nA = 1\n"),
              "t.vol:1:7: error: the body of C++ function 'SHADE' is not closed: its '{' has no matching '}'; add the "
              "missing '}'\n"
              "    float SHADE(Vec3f &p) {\n"
              "          ^~~~~\n"
              "t.vol:1:23: note: the body opens here\n"
              "    float SHADE(Vec3f &p) {\n"
              "                          ^\n"
              "t.vol:4:1: note: parsing resumes at this line; is the '}' missing before it?\n"
              "    A = 1\n"
              "    ^\n");
}

TEST(ParseDiagnostics, CppBlockWithoutClosingBraceAtEndOfFile) {
    EXPECT_EQ(errors_of("Material* M(Vec3f &p) {\n  return Lookup(\"}\");\n"),
              "t.vol:1:11: error: the body of C++ function 'M' is not closed: its '{' has no matching '}'; add the "
              "missing '}'\n"
              "    Material* M(Vec3f &p) {\n"
              "              ^\n"
              "t.vol:1:23: note: the body opens here\n"
              "    Material* M(Vec3f &p) {\n"
              "                          ^\n"
              "t.vol:2:22: note: the file ends here\n"
              "      return Lookup(\"}\");\n"
              "                         ^\n");
}

TEST(ParseDiagnostics, CppFunctionWithoutBody) {
    EXPECT_EQ(errors_of("float F(Vec3f &p);\nA = 1\n"),
              "t.vol:1:7: error: C++ function 'F' has no body: a script must define it, as in 'float F(...) { ... }'\n"
              "    float F(Vec3f &p);\n"
              "          ^\n");
}

TEST(ParseDiagnostics, NulByteMeansNotText) {
    std::string text = "A = 1\nB = ";
    text += '\0';
    text += "\x01\x02 { { {\n";
    EXPECT_EQ(errors_of(text),
              "t.vol:2:5: error: file is not a text file (it contains a NUL byte); a .vol script must be UTF-8 text\n"
              "    B = ??? { { {\n"
              "        ^\n");
}

TEST(ParseDiagnostics, InvalidUtf8MeansNotText) {
    auto p = parse_text("A = caf\xE9.obj\nB = {\n");
    EXPECT_EQ(p->errors(),
              "t.vol:1:8: error: file is not a text file (byte 0xE9 is not valid UTF-8); a .vol script must be UTF-8 "
              "text\n"
              "    A = caf?.obj\n"
              "           ^\n");
    EXPECT_TRUE(p->script.statements.empty());  // nothing parsed
}

TEST(ParseDiagnostics, MissingEqualsAfterKey) {
    EXPECT_EQ(errors_of("M = material { density 1100 }\n"),
              "t.vol:1:24: error: expected '=' after key 'density'\n"
              "    M = material { density 1100 }\n"
              "                           ^~~~\n");
}

TEST(ParseDiagnostics, KeyWithoutValue) {
    EXPECT_EQ(errors_of("M = material {\n  density\n  color = { 1 1 1 } }\n"),
              "t.vol:2:3: error: key 'density' has no value: write 'density = value'\n"
              "      density\n"
              "      ^~~~~~~\n");
}

TEST(ParseDiagnostics, CallWhereAKeyWasExpected) {
    EXPECT_EQ(errors_of("V = volume { surface_mesh { file = a.obj } }\n"),
              "t.vol:1:14: error: expected 'key = value', found a call of 'surface_mesh'; write 'key = surface_mesh "
              "{ ... }'\n"
              "    V = volume { surface_mesh { file = a.obj } }\n"
              "                 ^~~~~~~~~~~~\n");
}

TEST(ParseDiagnostics, ValueExpected) {
    EXPECT_EQ(errors_of("M = material { density = }\n"),
              "t.vol:1:26: error: expected a value after 'density =', found '}'; write a number, name, \"string\", "
              "path, fill, nothing, { list } or call { ... }\n"
              "    M = material { density = }\n"
              "                             ^\n");
}

TEST(ParseDiagnostics, ValueExpectedAtEndOfFile) {
    EXPECT_EQ(errors_of("A = 1\nB =\n"),
              "t.vol:2:4: error: expected a value after 'B =', found the end of the file; write a number, name, "
              "\"string\", path, fill, nothing, { list } or call { ... }\n"
              "    B =\n"
              "       ^\n");
}

TEST(ParseDiagnostics, NotAStatement) {
    EXPECT_EQ(errors_of("FOO 3\nBAR = 1\n"),
              "t.vol:1:5: error: expected '=' or '{' after 'FOO': write 'FOO = value' to define a value or 'FOO { key "
              "= value ... }' to run an operation\n"
              "    FOO 3\n"
              "        ^\n");
    EXPECT_EQ(errors_of("\"text\"\n"),
              "t.vol:1:1: error: expected a definition 'NAME = value' or an operation 'NAME { ... }', found the string "
              "\"text\"\n"
              "    \"text\"\n"
              "    ^~~~~~\n");
}

TEST(ParseDiagnostics, KeyValueInsideAList) {
    EXPECT_EQ(errors_of("A = { x = 1 }\n"),
              "t.vol:1:9: error: a list { ... } holds values, not 'key = value'; is a '}' missing before 'x'?\n"
              "    A = { x = 1 }\n"
              "            ^\n");
}

TEST(ParseDiagnostics, PunctuationInAListIsReportedOnce) {
    EXPECT_EQ(errors_of("A = { (1, 2, 3) }\n"),
              "t.vol:1:7: error: unexpected '(' in a list; a list holds values only, as in { 1 2 3 }\n"
              "    A = { (1, 2, 3) }\n"
              "          ^\n");
}

TEST(ParseDiagnostics, CommandLineValueErrors) {
    DiagnosticEngine d;
    SourceFile f("<-D R>", "1 2");
    EXPECT_FALSE(parse_value(f, d));
    EXPECT_EQ(d.render_to_string(),
              "<-D R>:1:3: error: unexpected '2' after the value; give a single value (quote it if it contains spaces)\n"
              "    1 2\n"
              "      ^\n");
}

// ---------------------------------------------------------------- the renderer

TEST(DiagnosticsRender, NotesWarningsAndUnlocated) {
    SourceFile f("candy.vol", "M = interior_layer {\n  thicknes = fill }\n");
    DiagnosticEngine d;
    Diagnostic& e = d.error({&f, 23, 31}, "unknown key 'thicknes' for 'interior_layer'");
    e.notes.push_back({{&f, 23, 31}, "did you mean 'thickness'?"});
    e.notes.push_back({{}, "the keys of interior_layer are: material, thickness"});
    d.warning({&f, 0, 1}, "'M' is never used");
    d.error({}, "no output requested");
    EXPECT_EQ(d.render_to_string(),
              "candy.vol:2:3: error: unknown key 'thicknes' for 'interior_layer'\n"
              "      thicknes = fill }\n"
              "      ^~~~~~~~\n"
              "candy.vol:2:3: note: did you mean 'thickness'?\n"
              "      thicknes = fill }\n"
              "      ^~~~~~~~\n"
              "strata: note: the keys of interior_layer are: material, thickness\n"
              "candy.vol:1:1: warning: 'M' is never used\n"
              "    M = interior_layer {\n"
              "    ^\n"
              "strata: error: no output requested\n");
    EXPECT_EQ(d.error_count(), 2);
}

TEST(DiagnosticsRender, ExactRepeatsAreSuppressed) {
    SourceFile f("a.vol", "X = Y\n");
    DiagnosticEngine d;
    d.error({&f, 4, 5}, "unknown name 'Y'");
    d.error({&f, 4, 5}, "unknown name 'Y'");
    d.warning({&f, 4, 5}, "unknown name 'Y'");  // other severity: kept
    d.error({&f, 0, 1}, "unknown name 'Y'");    // other place: kept
    d.error({}, "x");
    d.error({}, "x");
    EXPECT_EQ(d.render_to_string(),
              "a.vol:1:5: error: unknown name 'Y'\n"
              "    X = Y\n"
              "        ^\n"
              "a.vol:1:5: warning: unknown name 'Y'\n"
              "    X = Y\n"
              "        ^\n"
              "a.vol:1:1: error: unknown name 'Y'\n"
              "    X = Y\n"
              "    ^\n"
              "strata: error: x\n");
}

TEST(DiagnosticsRender, MultiLineRangeUnderlinesToTheEndOfTheFirstLine) {
    SourceFile f("a.vol", "A = volume {\n  x = 1 }\n");
    DiagnosticEngine d;
    d.error({&f, 4, 22}, "volume needs 'layers'");
    EXPECT_EQ(d.render_to_string(),
              "a.vol:1:5: error: volume needs 'layers'\n"
              "    A = volume {\n"
              "        ^~~~~~~~\n");
}

TEST(DiagnosticsRender, TabsAndUtf8KeepTheCaretAligned) {
    SourceFile f("a.vol", "\tA = \"caf\xC3\xA9\" B\n");
    DiagnosticEngine d;
    d.error({&f, 13, 14}, "here");  // 'B': byte column 14, display column 13
    EXPECT_EQ(d.render_to_string(),
              "a.vol:1:14: error: here\n"
              "    \tA = \"caf\xC3\xA9\" B\n"
              "    \t           ^\n");
}

TEST(DiagnosticsRender, CrLfLinesAndEmptyRangeAtEndOfLine) {
    SourceFile f("a.vol", "A = 1\r\nB =\r\n");
    DiagnosticEngine d;
    d.error({&f, 10, 10}, "expected a value");
    EXPECT_EQ(d.render_to_string(),
              "a.vol:2:4: error: expected a value\n"
              "    B =\n"
              "       ^\n");
}

TEST(DiagnosticsRender, VeryLongLinesAreShownAsAWindow) {
    std::string text = "A = { " + std::string(300, '1') + " x }\n";
    SourceFile f("a.vol", text);
    DiagnosticEngine d;
    std::size_t x = text.find('x');
    d.error({&f, x, x + 1}, "bad");
    std::string out = d.render_to_string();
    std::size_t l1 = out.find('\n');
    std::size_t l2 = out.find('\n', l1 + 1);
    std::string shown = out.substr(l1 + 1, l2 - l1 - 1);
    std::string caret = out.substr(l2 + 1, out.size() - l2 - 2);
    EXPECT_LE(shown.size(), 4u + 3u + 160u + 3u);
    EXPECT_EQ(shown.substr(0, 7), "    ...");
    ASSERT_EQ(caret.back(), '^');
    EXPECT_EQ(shown[caret.size() - 1], 'x');  // the caret is under the 'x'
}

TEST(DiagnosticsRender, Json) {
    SourceFile f("dir/\"q\".vol", "A = \\\nB\n");
    DiagnosticEngine d;
    Diagnostic& e = d.error({&f, 4, 5}, "bad \"char\" \\ here\tnow");
    e.notes.push_back({{&f, 6, 7}, "note one"});
    e.notes.push_back({{}, "unlocated\n"});
    d.warning({}, "w");
    EXPECT_EQ(d.render_to_string(DiagnosticFormat::Json),
              "[\n"
              " {\"severity\":\"error\",\"file\":\"dir/\\\"q\\\".vol\",\"line\":1,\"column\":5,\"end_line\":1,"
              "\"end_column\":6,\"message\":\"bad \\\"char\\\" \\\\ here\\tnow\",\"notes\":["
              "{\"severity\":\"note\",\"file\":\"dir/\\\"q\\\".vol\",\"line\":2,\"column\":1,\"end_line\":2,"
              "\"end_column\":2,\"message\":\"note one\"},"
              "{\"severity\":\"note\",\"file\":null,\"line\":null,\"column\":null,\"end_line\":null,"
              "\"end_column\":null,\"message\":\"unlocated\\n\"}]},\n"
              " {\"severity\":\"warning\",\"file\":null,\"line\":null,\"column\":null,\"end_line\":null,"
              "\"end_column\":null,\"message\":\"w\",\"notes\":[]}\n"
              "]\n");
    DiagnosticEngine empty;
    EXPECT_EQ(empty.render_to_string(DiagnosticFormat::Json), "[]\n");
}

TEST(DiagnosticsRender, JsonEscapesControlAndNonUtf8Bytes) {
    DiagnosticEngine d;
    d.error({}, std::string("a\x01" "b\xFF" "c\xC3\xA9"));
    EXPECT_EQ(d.render_to_string(DiagnosticFormat::Json),
              "[\n {\"severity\":\"error\",\"file\":null,\"line\":null,\"column\":null,\"end_line\":null,"
              "\"end_column\":null,\"message\":\"a\\u0001b\\ufffdc\xC3\xA9\",\"notes\":[]}\n]\n");
}

// ---------------------------------------------------------------- did you mean

TEST(ClosestMatch, EditDistance) {
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3);
    EXPECT_EQ(edit_distance("", "abc"), 3);
    EXPECT_EQ(edit_distance("abc", ""), 3);
    EXPECT_EQ(edit_distance("flaw", "lawn"), 2);
    EXPECT_EQ(edit_distance("same", "same"), 0);
    EXPECT_EQ(edit_distance("thicknes", "thickness"), 1);
}

TEST(ClosestMatch, AcceptsWithinAThirdOfTheLength) {
    std::vector<std::string> keys = {"material", "thickness", "velocity"};
    EXPECT_EQ(closest_match("thicknes", keys), "thickness");
    EXPECT_EQ(closest_match("materail", keys), "material");  // 2 <= 8/3
    EXPECT_EQ(closest_match("mtrl", keys), "");              // 4 > 1
    EXPECT_EQ(closest_match("abcdef", {"abcxyz"}), "");      // 3 > 2
    EXPECT_EQ(closest_match("abcdef", {"abcdxy"}), "abcdxy");  // 2 <= 2
    EXPECT_EQ(closest_match("ab", {"xy", "ac"}), "ac");      // short words allow 1
    EXPECT_EQ(closest_match("ab", {"ac", "ad"}), "ac");      // ties: first in the list
    EXPECT_EQ(closest_match("x", {}), "");
}
