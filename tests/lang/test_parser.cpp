// Parser: the tree of every script printed in the paper, C++ signatures,
// source ranges, recovery, -D values, and regressions found by fuzzing.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <sstream>

#include "support/test_support.h"
#include "tests/lang/parse_helpers.h"

using namespace strata::lang;
using strata::test::parse_text;

namespace {

const Statement* find(const Script& s, const std::string& name, StatementKind kind, int nth = 0) {
    for (const Statement& st : s.statements)
        if (st.name == name && st.kind == kind && nth-- == 0) return &st;
    return nullptr;
}

const Value* arg(const std::vector<Argument>& args, const std::string& key) {
    for (const Argument& a : args)
        if (a.key == key) return a.value.get();
    return nullptr;
}

std::vector<std::string> keys(const std::vector<Argument>& args) {
    std::vector<std::string> k;
    for (const Argument& a : args) k.push_back(a.key);
    return k;
}

std::unique_ptr<strata::test::Parsed> parse_paper(const std::filesystem::path& p) {
    return parse_text(strata::test::read_file(p), p.string());
}

}  // namespace

TEST(ParserPaper, ParsesWithoutErrorsInto22Statements) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    EXPECT_EQ(p->diags.error_count(), 0) << p->errors();
    int assignments = 0, operations = 0, cpp = 0;
    for (const Statement& st : p->script.statements) {
        assignments += st.kind == StatementKind::Assignment;
        operations += st.kind == StatementKind::Operation;
        cpp += st.kind == StatementKind::CppFunction;
    }
    // Counted by hand from the paper: 9 definitions, 6 C++ functions
    // (STRIPED_CHOCOLATE HAMMER WASH REMOVE_DIRT CLINGING POLISH) and 7 tool
    // runs (HAMMER, DIRT, WASH, HAMMER x2, ERODE, LICHEN).
    EXPECT_EQ(assignments, 9);
    EXPECT_EQ(cpp, 6);
    EXPECT_EQ(operations, 7);
    EXPECT_EQ(p->script.statements.size(), 22u);
}

TEST(ParserPaper, StripedCandyHasThreeLayers) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* st = find(p->script, "STRIPED_CANDY", StatementKind::Assignment);
    ASSERT_TRUE(st);
    const Value& vol = *st->value;
    EXPECT_EQ(vol.kind, ValueKind::Call);
    EXPECT_EQ(vol.text, "volume");
    EXPECT_EQ(keys(vol.args), (std::vector<std::string>{"distance_field", "layers"}));
    const Value* df = arg(vol.args, "distance_field");
    ASSERT_TRUE(df);
    EXPECT_EQ(df->kind, ValueKind::Call);
    EXPECT_EQ(df->text, "surface_mesh");
    const Value* file = arg(df->args, "file");
    ASSERT_TRUE(file);
    EXPECT_EQ(file->kind, ValueKind::Path);
    EXPECT_EQ(file->text, "candy.obj");

    const Value* layers = arg(vol.args, "layers");
    ASSERT_TRUE(layers);
    ASSERT_EQ(layers->kind, ValueKind::List);
    ASSERT_EQ(layers->items.size(), 3u);
    std::vector<std::string> callees, materials;
    for (const ValuePtr& l : layers->items) {
        EXPECT_EQ(l->kind, ValueKind::Call);
        callees.push_back(l->text);
        materials.push_back(arg(l->args, "material")->text);
    }
    EXPECT_EQ(callees, (std::vector<std::string>{"interior_layer", "exterior_layer", "exterior_layer"}));
    EXPECT_EQ(materials, (std::vector<std::string>{"CHOCOLATE", "WHITE_CHOCOLATE", "STRIPED_CHOCOLATE"}));
    EXPECT_EQ(arg(layers->items[0]->args, "thickness")->kind, ValueKind::Fill);
    const Value* t1 = arg(layers->items[1]->args, "thickness");
    EXPECT_EQ(t1->kind, ValueKind::Float);
    EXPECT_DOUBLE_EQ(t1->number, 0.10);
    EXPECT_EQ(t1->text, "0.10");
    EXPECT_DOUBLE_EQ(arg(layers->items[2]->args, "thickness")->number, 0.05);
}

TEST(ParserPaper, RangesPointAtTheSource) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* st = find(p->script, "STRIPED_CANDY", StatementKind::Assignment);
    ASSERT_TRUE(st);
    EXPECT_EQ(st->name_range.text(), "STRIPED_CANDY");
    std::string_view text = st->range.text();
    EXPECT_EQ(text.substr(0, 24), "STRIPED_CANDY = volume {");
    EXPECT_EQ(text.substr(text.size() - 5), "} } }");
    const Value& vol = *st->value;
    EXPECT_EQ(vol.name_range.text(), "volume");
    const Argument& df = vol.args[0];
    EXPECT_EQ(df.key_range.text(), "distance_field");
    EXPECT_EQ(df.value->args[0].range.text(), "file = candy.obj");
    EXPECT_EQ(df.value->args[0].value->range.text(), "candy.obj");
    // The line of STRIPED_CANDY in the file, found independently.
    std::string all = strata::test::read_file(path);
    std::size_t off = all.find("STRIPED_CANDY = volume");
    int line = 1 + static_cast<int>(std::count(all.begin(), all.begin() + static_cast<long>(off), '\n'));
    EXPECT_EQ(st->range.line(), line);
    EXPECT_EQ(st->range.column(), 1);
    const Value* layers = arg(vol.args, "layers");
    EXPECT_EQ(layers->range.text().front(), '{');
    EXPECT_EQ(layers->range.text().back(), '}');
}

TEST(ParserPaper, ChocolateMaterial) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* st = find(p->script, "CHOCOLATE", StatementKind::Assignment);
    ASSERT_TRUE(st);
    EXPECT_EQ(st->value->text, "material");
    const Value* color = arg(st->value->args, "color");
    ASSERT_TRUE(color);
    ASSERT_EQ(color->items.size(), 3u);
    EXPECT_DOUBLE_EQ(color->items[0]->number, 0.31);
    EXPECT_DOUBLE_EQ(color->items[1]->number, 0.17);
    EXPECT_DOUBLE_EQ(color->items[2]->number, 0.15);
    const Value* density = arg(st->value->args, "density");
    ASSERT_TRUE(density);
    EXPECT_EQ(density->kind, ValueKind::Integer);
    EXPECT_EQ(density->integer, 1100);
    // The comments beside it are collected.
    bool found = false;
    for (const Comment& c : p->script.comments) found |= c.text == "/* kg/m^3 */";
    EXPECT_TRUE(found);
}

TEST(ParserPaper, StripedChocolateSignature) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* st = find(p->script, "STRIPED_CHOCOLATE", StatementKind::CppFunction);
    ASSERT_TRUE(st);
    ASSERT_TRUE(st->cpp);
    const CppFunction& f = *st->cpp;
    EXPECT_EQ(f.return_type, "Material*");
    EXPECT_EQ(f.name, "STRIPED_CHOCOLATE");
    EXPECT_EQ(f.name_range.text(), "STRIPED_CHOCOLATE");
    ASSERT_EQ(f.params.size(), 1u);
    EXPECT_EQ(f.params[0].type, "Vec3f &");
    EXPECT_EQ(f.params[0].name, "p");
    EXPECT_EQ(f.params[0].default_text, "");
    EXPECT_EQ(f.params[0].range.text(), "Vec3f &p");
    EXPECT_EQ(f.source.substr(0, 38), "Material* STRIPED_CHOCOLATE(Vec3f &p) ");
    EXPECT_EQ(f.source.substr(f.source.size() - 35), "return Lookup(\"WHITE_CHOCOLATE\"); }");
    EXPECT_EQ(f.range.text(), f.source);
    EXPECT_EQ(f.body_range.text().front(), '{');
    EXPECT_EQ(f.body_range.end, f.range.end);
}

TEST(ParserPaper, HammerSignatureHasSixParametersWithDefaults) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* st = find(p->script, "HAMMER", StatementKind::CppFunction);
    ASSERT_TRUE(st);
    const CppFunction& f = *st->cpp;
    EXPECT_EQ(f.return_type, "void");
    ASSERT_EQ(f.params.size(), 6u);
    struct P {
        const char *type, *name, *def;
    } expected[] = {{"Model *", "model", ""},          {"Vec3f", "position", "Vec3f(0,0,0)"},
                    {"Vec3f", "orientation", "Vec3f(1,0,0)"}, {"float", "magnitude", "1.0"},
                    {"float", "size", "1.0"},           {"List<Material*> *", "affects", "NULL"}};
    for (std::size_t i = 0; i < 6; ++i) {
        EXPECT_EQ(f.params[i].type, expected[i].type) << i;
        EXPECT_EQ(f.params[i].name, expected[i].name) << i;
        EXPECT_EQ(f.params[i].default_text, expected[i].def) << i;
    }
}

TEST(ParserPaper, OtherCppFunctions) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* wash = find(p->script, "WASH", StatementKind::CppFunction);
    ASSERT_TRUE(wash);
    ASSERT_EQ(wash->cpp->params.size(), 3u);
    EXPECT_EQ(wash->cpp->params[1].type, "int");
    EXPECT_EQ(wash->cpp->params[1].name, "num_particles");
    EXPECT_EQ(wash->cpp->params[1].default_text, "10000");
    EXPECT_EQ(wash->cpp->params[2].default_text, "1");
    const Statement* rd = find(p->script, "REMOVE_DIRT", StatementKind::CppFunction);
    ASSERT_TRUE(rd);
    ASSERT_EQ(rd->cpp->params.size(), 2u);
    EXPECT_EQ(rd->cpp->params[1].type, "Particle *");
    // The nested for-loop braces of REMOVE_DIRT end inside its body.
    EXPECT_EQ(rd->cpp->source.substr(rd->cpp->source.size() - 3), "} }");
    const Statement* polish = find(p->script, "POLISH", StatementKind::CppFunction);
    ASSERT_TRUE(polish);
    EXPECT_EQ(polish->cpp->params.size(), 3u);
    EXPECT_EQ(polish->cpp->params[2].default_text, "1");
}

TEST(ParserPaper, HammerOperationAndNamespaces) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* op = find(p->script, "HAMMER", StatementKind::Operation);
    ASSERT_TRUE(op);
    EXPECT_EQ(keys(op->args), (std::vector<std::string>{"model", "position", "orientation", "affects"}));
    EXPECT_EQ(arg(op->args, "model")->text, "BRONZE_CAT");
    const Value* orient = arg(op->args, "orientation");
    ASSERT_EQ(orient->items.size(), 3u);
    EXPECT_DOUBLE_EQ(orient->items[0]->number, -0.32);
    const Value* affects = arg(op->args, "affects");
    ASSERT_EQ(affects->items.size(), 1u);
    EXPECT_EQ(affects->items[0]->kind, ValueKind::Name);
    EXPECT_EQ(affects->items[0]->text, "FIRED_CLAY");
    // HAMMER runs three times; the last one on GARGOYLE.
    const Statement* third = find(p->script, "HAMMER", StatementKind::Operation, 2);
    ASSERT_TRUE(third);
    EXPECT_EQ(arg(third->args, "model")->text, "GARGOYLE");
    // DIRT: a material name in URBAN_TREE, a tool in section 5.3.
    EXPECT_TRUE(find(p->script, "DIRT", StatementKind::Operation));
    EXPECT_FALSE(find(p->script, "DIRT", StatementKind::Assignment));
}

TEST(ParserPaper, UrbanTreeDigitLedCall) {
    STRATA_SKIP_WITHOUT_PAPER(path);
    auto p = parse_paper(path);
    const Statement* st = find(p->script, "URBAN_TREE", StatementKind::Assignment);
    ASSERT_TRUE(st);
    EXPECT_EQ(st->value->text, "precedence");
    const Value* v1 = arg(st->value->args, "volume_1");
    const Value* un = arg(v1->args, "distance_field");
    EXPECT_EQ(un->text, "union");
    const Value* trunk = arg(un->args, "distance_field_1");
    EXPECT_EQ(trunk->kind, ValueKind::Name);
    EXPECT_EQ(trunk->text, "TRUNK");
    const Value* ex = arg(un->args, "distance_field_2");
    EXPECT_EQ(ex->kind, ValueKind::Call);
    EXPECT_EQ(ex->text, "2D_EXTRUDE");
    EXPECT_EQ(arg(ex->args, "file")->text, "roots.ppm");
    const Value* v2 = arg(st->value->args, "volume_2");
    EXPECT_EQ(arg(v2->args, "distance_field")->kind, ValueKind::Name);
    const Value* thick = arg(arg(v2->args, "layers")->items[1]->args, "thickness");
    EXPECT_DOUBLE_EQ(thick->number, 1.0);
    EXPECT_EQ(thick->text, "1.00");
}

TEST(Parser, ValuesOfEveryKind) {
    auto p = parse_text(
        "A = 42\nB = -1e-3\nC = \"q \\\"x\\\"\"\nD = ../data/x.ply\nE = 2D_EXTRUDE\nF = fill\nG = nothing\n"
        "H = { 1 NAME f { k = 1 } { 2 3 } }\nI = f { }\nJ = { }\n");
    ASSERT_EQ(p->diags.error_count(), 0) << p->errors();
    const auto& s = p->script.statements;
    ASSERT_EQ(s.size(), 10u);
    EXPECT_EQ(s[0].value->kind, ValueKind::Integer);
    EXPECT_EQ(s[0].value->integer, 42);
    EXPECT_EQ(s[1].value->kind, ValueKind::Float);
    EXPECT_DOUBLE_EQ(s[1].value->number, -0.001);
    EXPECT_EQ(s[2].value->kind, ValueKind::String);
    EXPECT_EQ(s[2].value->text, "q \"x\"");
    EXPECT_EQ(s[3].value->kind, ValueKind::Path);
    EXPECT_EQ(s[4].value->kind, ValueKind::Name);
    EXPECT_EQ(s[4].value->text, "2D_EXTRUDE");
    EXPECT_EQ(s[5].value->kind, ValueKind::Fill);
    EXPECT_EQ(s[6].value->kind, ValueKind::Nothing);
    const Value& h = *s[7].value;
    ASSERT_EQ(h.items.size(), 4u);
    EXPECT_EQ(h.items[1]->kind, ValueKind::Name);
    EXPECT_EQ(h.items[2]->kind, ValueKind::Call);
    EXPECT_EQ(h.items[2]->args.size(), 1u);
    EXPECT_EQ(h.items[3]->kind, ValueKind::List);
    EXPECT_EQ(s[8].value->kind, ValueKind::Call);
    EXPECT_TRUE(s[8].value->args.empty());
    EXPECT_EQ(s[9].value->kind, ValueKind::List);
    EXPECT_TRUE(s[9].value->items.empty());
}

TEST(Parser, StatementsNeedNoSeparators) {
    auto p = parse_text("A = 1 B = { 2 } OP { x = 1 y = 2 } C = D");
    ASSERT_EQ(p->diags.error_count(), 0) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 4u);
    EXPECT_EQ(p->script.statements[2].kind, StatementKind::Operation);
    EXPECT_EQ(p->script.statements[2].args.size(), 2u);
    EXPECT_EQ(p->script.statements[3].value->text, "D");
}

TEST(ParserCpp, LiteralsAndCommentsInsideTheBodyDoNotCount) {
    auto p = parse_text(
        "float F(Vec3f &p) {\n"
        "  const char* s = \"}\\\"}\"; char c = '}'; char d = '\\''; /* } */ // }\n"
        "  auto r = R\"x(})\")x\"; int n = 1'000;\n"
        "  return 1; }\n"
        "A = 1\n");
    ASSERT_EQ(p->diags.error_count(), 0) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 2u);
    const CppFunction& f = *p->script.statements[0].cpp;
    EXPECT_EQ(f.return_type, "float");
    EXPECT_EQ(f.source.substr(f.source.size() - 11), "return 1; }");
    EXPECT_EQ(p->script.statements[1].name, "A");
    EXPECT_TRUE(p->script.comments.empty());  // C++ comments stay in the source
}

TEST(ParserCpp, SignatureForms) {
    auto p = parse_text(
        "std::vector<int> G(const std::map<int, float> &m, int a[3], float = 2, void (*cb)(int) = nullptr) { }\n"
        "static float H(void) { return 0; }\n"
        "Material *\nSPLIT(\n  Vec3f & p /* the point */\n) { return 0; }\n");
    ASSERT_EQ(p->diags.error_count(), 0) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 3u);
    const CppFunction& g = *p->script.statements[0].cpp;
    EXPECT_EQ(g.return_type, "std::vector<int>");
    ASSERT_EQ(g.params.size(), 4u);
    EXPECT_EQ(g.params[0].type, "const std::map<int, float> &");
    EXPECT_EQ(g.params[0].name, "m");
    EXPECT_EQ(g.params[1].name, "a");
    EXPECT_EQ(g.params[1].type, "int [3]");
    EXPECT_EQ(g.params[2].type, "float");
    EXPECT_EQ(g.params[2].name, "");
    EXPECT_EQ(g.params[2].default_text, "2");
    EXPECT_EQ(g.params[3].default_text, "nullptr");
    const CppFunction& h = *p->script.statements[1].cpp;
    EXPECT_EQ(h.return_type, "static float");
    EXPECT_TRUE(h.params.empty());
    const CppFunction& s = *p->script.statements[2].cpp;
    EXPECT_EQ(s.return_type, "Material *");
    EXPECT_EQ(s.name, "SPLIT");
    ASSERT_EQ(s.params.size(), 1u);
    EXPECT_EQ(s.params[0].type, "Vec3f &");
    EXPECT_EQ(s.params[0].name, "p");
}

TEST(ParserRecovery, SeveralErrorsInOneRun) {
    auto p = parse_text(
        "A = 1.2.3\n"                              // bad number
        "B = material { color = { 1 2 3 }\n"       // fine
        "  density 1100 }\n"                       // missing '='
        "C = \n"                                   // value expected
        "}\n"                                      // stray '}' after it: same mistake, no second error
        "D = volume { layers = { x } }\n"          // fine
        "E F G\n"                                  // not a statement
        "H = { 1 2 3 }\n");
    EXPECT_EQ(p->diags.error_count(), 4) << p->errors();
    std::vector<std::string> names;
    for (const Statement& st : p->script.statements) names.push_back(st.name);
    EXPECT_EQ(names, (std::vector<std::string>{"B", "D", "H"}));
    // "density 1100" was read as density = 1100.
    const Value* d = arg(p->script.statements[0].value->args, "density");
    ASSERT_TRUE(d);
    EXPECT_EQ(d->integer, 1100);
}

TEST(ParserRecovery, ErrorsInsideBlocksDoNotCascade) {
    auto p = parse_text(
        "A = volume {\n"
        "  distance_field = surface_mesh { file = (candy.obj, 3) }\n"
        "  layers = { interior_layer { material = X thickness = } }\n"
        "}\n"
        "B = 2\n");
    EXPECT_EQ(p->diags.error_count(), 2) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 2u);
    EXPECT_EQ(p->script.statements[1].name, "B");
}

TEST(ParserRecovery, MissingBraceFoundByIndentation) {
    auto p = parse_text(
        "A = volume {\n"
        "  distance_field = surface_mesh {\n"
        "    file = candy.obj\n"
        "  layers = {\n"
        "    interior_layer {\n"
        "      material = X\n"
        "      thickness = fill } } }\n"
        "B = material { density = 1 }\n");
    EXPECT_EQ(p->diags.error_count(), 1) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 2u);
    // The rest is parsed as if the '}' had been written before "layers".
    const Value& vol = *p->script.statements[0].value;
    EXPECT_EQ(keys(vol.args), (std::vector<std::string>{"distance_field", "layers"}));
    EXPECT_EQ(p->script.statements[1].name, "B");
    EXPECT_EQ(p->diags.diagnostics()[0].range.line(), 2);
}

TEST(ParserRecovery, UnclosedBlockBeforeACppFunction) {
    auto p = parse_text("A = volume {\n  x = 1\nMaterial* F(Vec3f &p) { return 0; }\nB = 2\n");
    EXPECT_EQ(p->diags.error_count(), 1) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 3u);
    EXPECT_EQ(p->script.statements[1].kind, StatementKind::CppFunction);
    EXPECT_EQ(p->script.statements[2].name, "B");
}

TEST(ParserRecovery, UnclosedCppBodyResumesAtNextStatement) {
    auto p = parse_text(
        "float F(Vec3f &p) {\n"
        "  return 1;\n"
        "A = 1\n"
        "B = { 1 2 }\n");
    EXPECT_EQ(p->diags.error_count(), 1) << p->errors();
    ASSERT_EQ(p->script.statements.size(), 2u);
    EXPECT_EQ(p->script.statements[0].name, "A");
}

TEST(ParserRecovery, DeepNestingIsAnErrorNotACrash) {
    std::string deep = "A = " + std::string(5000, '{') + std::string(5000, '}') + "\nB = 1\n";
    auto p = parse_text(deep);
    EXPECT_EQ(p->diags.error_count(), 1) << p->errors().substr(0, 300);
    ASSERT_EQ(p->script.statements.size(), 2u);  // A, cut at the limit, and B
    EXPECT_EQ(p->script.statements[1].name, "B");
}

TEST(ParserRecovery, KeywordsCannotBeDefined) {
    auto p = parse_text("fill = 1\nnothing = 2\nX = fill\n");
    EXPECT_EQ(p->diags.error_count(), 2);
    ASSERT_EQ(p->script.statements.size(), 1u);
}

TEST(ParserRecovery, NoNullValuesInThePartialTree) {
    auto p = parse_text("A = { 1 1.2.3 \"x }\nB = c { k = 1e k2 = 2 }\nC = 1..2\n");
    EXPECT_GE(p->diags.error_count(), 2);
    std::function<void(const Value&)> check = [&](const Value& v) {
        for (const ValuePtr& i : v.items) {
            ASSERT_TRUE(i);
            check(*i);
        }
        for (const Argument& a : v.args) {
            ASSERT_TRUE(a.value);
            check(*a.value);
        }
    };
    for (const Statement& st : p->script.statements)
        if (st.kind == StatementKind::Assignment) {
            ASSERT_TRUE(st.value);
            check(*st.value);
        }
}

TEST(ParseValue, CommandLineValues) {
    auto value = [](const std::string& text, DiagnosticEngine& d) {
        static std::vector<std::unique_ptr<SourceFile>> keep;
        keep.push_back(std::make_unique<SourceFile>("-D", text));
        return parse_value(*keep.back(), d);
    };
    DiagnosticEngine d;
    ValuePtr f = value("0.5", d);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->kind, ValueKind::Float);
    EXPECT_DOUBLE_EQ(f->number, 0.5);
    ValuePtr l = value(" { 1 2 3 } ", d);
    ASSERT_TRUE(l);
    EXPECT_EQ(l->items.size(), 3u);
    ValuePtr n = value("CHOCOLATE", d);
    ASSERT_TRUE(n);
    EXPECT_EQ(n->kind, ValueKind::Name);
    ValuePtr s = value("\"my file.obj\"", d);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->text, "my file.obj");
    ValuePtr c = value("sphere { radius = 2 }", d);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->kind, ValueKind::Call);
    EXPECT_EQ(d.error_count(), 0) << d.render_to_string();

    DiagnosticEngine e;
    EXPECT_FALSE(value("", e));
    EXPECT_FALSE(value("1 2", e));
    EXPECT_FALSE(value("1.2.3", e));
    EXPECT_FALSE(value("{ 1 2", e));
    EXPECT_EQ(e.error_count(), 4) << e.render_to_string();
}

// ---- Regressions found by fuzzing (tests/fuzz/fuzz_parse.cpp). fuzz_check
// makes the same checks as the fuzz target: parsing and rendering never crash;
// for error-free input the formatted text parses without errors into the same
// structure, keeps every comment, and formatting is idempotent.
namespace {

void fuzz_check(const std::string& input) {
    auto p = parse_text(input, "fuzz.vol");
    (void)p->diags.render_to_string(DiagnosticFormat::Text);
    (void)p->diags.render_to_string(DiagnosticFormat::Json);
    if (!p->diags.has_errors()) {
        std::string once = format_script(p->script);
        auto q = parse_text(once, "formatted.vol");
        ASSERT_FALSE(q->diags.has_errors()) << q->errors() << "--- formatted:\n" << once;
        EXPECT_TRUE(same_structure(p->script, q->script)) << once;
        EXPECT_EQ(format_script(q->script), once);
        EXPECT_EQ(q->script.comments.size(), p->script.comments.size()) << once;
    }
    DiagnosticEngine d;
    (void)parse_value(*p->file, d);
    (void)d.render_to_string();
}

}  // namespace

TEST(ParserFuzzRegressions, SmallInputs) {
    for (std::string input : {std::string("{"), std::string("}"), std::string("A"), std::string("A ="),
                              std::string("a b("), std::string("\""), std::string("/*"), std::string("A = {"),
                              std::string("float F() {"), std::string("float F("), std::string("A = \"\\")})
        fuzz_check(input);
}

// A multi-line block comment before a value was moved to the end of the line
// after a line comment, which then swallowed it (crash-fdc3fc76...).
TEST(ParserFuzzRegressions, DeferredCommentAfterLineComment) {
    fuzz_check("//=)x\"{ a = 1 } // t{\n//own\nY = /* in(/ 4n\n\r\nY =S/* in*/ 4 // two\n //2Vec3f &p { }\n");
    fuzz_check("A = // c1\n 1 // c2\n");
}
