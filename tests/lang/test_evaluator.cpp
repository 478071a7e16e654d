// The evaluator: types and coercions, defaults, lazy (forward) references, one
// environment over several scripts, -D overrides, file resolution, C++ functions.
#include <gtest/gtest.h>

#include <filesystem>

#include "eval_test_util.h"
#include "lang/paths.h"
#include "support/test_support.h"

using namespace strata;
using namespace strata::lang;
using strata::test::evaluate_text;
using strata::test::evaluate_texts;
namespace fs = std::filesystem;

namespace {

using V3 = std::array<double, 3>;

NodePtr node_of(const DValue* v) {
    if (!v) return nullptr;
    auto* n = std::get_if<NodePtr>(&v->data);
    return n ? *n : nullptr;
}

const DList& list_of(const DValue* v) { return std::get<DList>(v->data); }

}  // namespace

TEST(Evaluator, MaterialDefaultsAndItsName) {
    auto e = evaluate_text("CHOCOLATE = material { color = { 0.31 0.17 0.15 } density = 1100 }\n");
    ASSERT_EQ(e->text(), "");
    NodePtr n = e->node("CHOCOLATE");
    ASSERT_TRUE(n);
    EXPECT_EQ(n->builtin, "material");
    EXPECT_EQ(n->type, Type::Material);
    EXPECT_EQ(n->assigned_name, "CHOCOLATE");
    // The name defaults to the assigned name.
    EXPECT_EQ(std::get<std::string>(n->arg("name")->data), "CHOCOLATE");
    // integer -> float
    EXPECT_EQ(n->arg("density")->type, Type::Float);
    EXPECT_EQ(std::get<double>(n->arg("density")->data), 1100.0);
    EXPECT_TRUE(n->arg("density")->range.valid());
    auto color = std::get<V3>(n->arg("color")->data);
    EXPECT_EQ(color, (V3{0.31, 0.17, 0.15}));
    // Every declared parameter is bound; defaults have no source location.
    for (const char* key : {"youngs_modulus", "poisson_ratio", "toughness", "shininess"}) {
        ASSERT_TRUE(n->arg(key)) << key;
        EXPECT_EQ(n->arg(key)->type, Type::Float);
        EXPECT_FALSE(n->arg(key)->range.valid()) << key;
    }
    EXPECT_EQ(std::get<double>(n->arg("poisson_ratio")->data), 0.3);
    EXPECT_EQ(e->program.materials.size(), 1u);
}

TEST(Evaluator, ExplicitAndAnonymousMaterialNames) {
    auto e = evaluate_text(
        "A = material { name = \"dark chocolate\" }\n"
        "L = interior_layer { material = material { density = 5 } }\n");
    ASSERT_EQ(e->text(), "");
    EXPECT_EQ(std::get<std::string>(e->node("A")->arg("name")->data), "dark chocolate");
    NodePtr inner = node_of(e->node("L")->arg("material"));
    ASSERT_TRUE(inner);
    EXPECT_EQ(std::get<std::string>(inner->arg("name")->data), "material_2_33");
}

TEST(Evaluator, LayerDefaultsAndKeywords) {
    auto e = evaluate_text(
        "A = interior_layer { material = nothing }\n"
        "B = interior_layer { material = nothing thickness = fill }\n"
        "C = exterior_layer { material = nothing thickness = 2 velocity = 3 }\n");
    ASSERT_EQ(e->text(), "");
    NodePtr a = e->node("A");
    EXPECT_EQ(a->type, Type::Layer);
    EXPECT_EQ(a->arg("material")->type, Type::Substance);
    EXPECT_TRUE(std::holds_alternative<std::monostate>(a->arg("material")->data));
    EXPECT_EQ(a->arg("thickness")->type, Type::Thickness);
    EXPECT_EQ(std::get<double>(a->arg("thickness")->data), 1.0);
    EXPECT_EQ(a->arg("velocity"), nullptr);  // optional without default: absent
    NodePtr b = e->node("B");
    EXPECT_EQ(b->arg("thickness")->type, Type::Thickness);
    EXPECT_TRUE(std::holds_alternative<std::monostate>(b->arg("thickness")->data));
    NodePtr c = e->node("C");
    EXPECT_EQ(std::get<double>(c->arg("thickness")->data), 2.0);
    EXPECT_EQ(c->arg("velocity")->type, Type::Velocity);
    EXPECT_EQ(std::get<double>(c->arg("velocity")->data), 3.0);
}

TEST(Evaluator, ForwardReferencesAreLazyAndShared) {
    // The paper uses CHOCOLATE before the line that defines it.
    auto e = evaluate_text(
        "CANDY = volume {\n"
        "  distance_field = sphere { radius = 2 }\n"
        "  layers = { interior_layer { material = CHOCOLATE thickness = fill } } }\n"
        "CHOCOLATE = material { color = { 0.31 0.17 0.15 } }\n");
    ASSERT_EQ(e->text(), "");
    NodePtr candy = e->node("CANDY");
    ASSERT_TRUE(candy);
    const DList& layers = list_of(candy->arg("layers"));
    ASSERT_EQ(layers.size(), 1u);
    EXPECT_EQ(candy->arg("layers")->type, Type::Layers);
    NodePtr layer = node_of(&layers[0]);
    NodePtr mat = node_of(layer->arg("material"));
    EXPECT_EQ(mat.get(), e->node("CHOCOLATE").get());  // one node, not a copy
    EXPECT_EQ(layer->arg("material")->type, Type::Substance);
    // Globals keep source order.
    ASSERT_EQ(e->program.globals.size(), 2u);
    EXPECT_EQ(e->program.globals[0].first, "CANDY");
    EXPECT_EQ(e->program.globals[1].first, "CHOCOLATE");
    NodePtr sphere = node_of(candy->arg("distance_field"));
    EXPECT_EQ(sphere->builtin, "sphere");
    EXPECT_EQ(std::get<double>(sphere->arg("radius")->data), 2.0);
    EXPECT_EQ(std::get<V3>(sphere->arg("center")->data), (V3{0, 0, 0}));
    EXPECT_EQ(std::get<double>(sphere->arg("velocity")->data), 1.0);
}

TEST(Evaluator, CppFunctionsAsSubstancesFieldsAndVelocities) {
    auto e = evaluate_text(
        "Material* STRIPED(Vec3f &p) { return Lookup(\"A\"); }\n"
        "float BUMPY(Vec3f &p) { return 1.0; }\n"
        "A = material { }\n"
        "L = exterior_layer { material = STRIPED velocity = BUMPY }\n"
        "V = volume { distance_field = BUMPY layers = { L } }\n");
    ASSERT_EQ(e->text(), "");
    NodePtr l = e->node("L");
    const DValue* m = l->arg("material");
    EXPECT_EQ(m->type, Type::Substance);
    EXPECT_EQ(std::get<CppFunctionRef>(m->data).name, "STRIPED");
    EXPECT_EQ(std::get<CppFunctionRef>(m->data).signature, "Material* (Vec3f &p)");
    EXPECT_EQ(l->arg("velocity")->type, Type::Velocity);
    EXPECT_EQ(std::get<CppFunctionRef>(l->arg("velocity")->data).name, "BUMPY");
    // Desugaring moved the first layer's velocity onto the distance field; a C++
    // field has no velocity parameter, so it is carried by a zero offset.
    NodePtr v = e->node("V");
    NodePtr field = node_of(v->arg("distance_field"));
    ASSERT_TRUE(field);
    EXPECT_EQ(field->builtin, "offset");
    EXPECT_EQ(std::get<CppFunctionRef>(field->arg("distance_field")->data).name, "BUMPY");
    EXPECT_EQ(field->arg("distance_field")->type, Type::DistanceField);
    EXPECT_EQ(std::get<double>(field->arg("distance")->data), 0.0);
    EXPECT_EQ(e->program.cpp_functions.size(), 2u);
}

TEST(Evaluator, ScalarBuiltinsAreVelocitiesAndFields) {
    auto e = evaluate_text(
        "N = noise { scale = 0.5 }\n"
        "F = surface_mesh { file = \"" + std::string(STRATA_SOURCE_DIR) + "/scripts/paper/candy.obj\" velocity = N }\n"
        "G = union { distance_field_1 = N distance_field_2 = F distance_field_3 = box { } }\n"
        "P = painted { attribute = red }\n"
        "H = sphere { velocity = P }\n");
    ASSERT_EQ(e->text(), "");
    EXPECT_EQ(e->node("F")->arg("velocity")->type, Type::Velocity);
    NodePtr g = e->node("G");
    EXPECT_EQ(g->arg("distance_field_1")->type, Type::DistanceField);
    EXPECT_EQ(g->arg("distance_field_3")->type, Type::DistanceField);
    EXPECT_EQ(std::get<std::string>(e->node("P")->arg("attribute")->data), "red");
    EXPECT_EQ(std::get<double>(e->node("P")->arg("min")->data), 0.5);
}

TEST(Evaluator, SeveralScriptsShareOneEnvironment) {
    // A base model, then a logged session that uses it.
    auto e = evaluate_texts({{"base.vol",
                              "M = material { }\n"
                              "STATUE = volume { distance_field = sphere { } layers = {\n"
                              "  interior_layer { material = M thickness = fill } } }\n"},
                             {"session.vol",
                              "HAMMER { model = STATUE position = { 1 0 0 } affects = { M } }\n"
                              "POLISH { model = STATUE }\n"}});
    ASSERT_EQ(e->text(), "");
    ASSERT_EQ(e->program.operations.size(), 2u);
    const Operation& h = e->program.operations[0];
    EXPECT_EQ(h.tool, "HAMMER");
    EXPECT_FALSE(h.user_defined);
    EXPECT_EQ(h.args.at("model").type, Type::Model);
    EXPECT_EQ(std::get<NodePtr>(h.args.at("model").data).get(), e->node("STATUE").get());
    EXPECT_EQ(std::get<V3>(h.args.at("position").data), (V3{1, 0, 0}));
    EXPECT_EQ(std::get<V3>(h.args.at("orientation").data), (V3{1, 0, 0}));
    EXPECT_EQ(std::get<double>(h.args.at("magnitude").data), 1.0);
    const DList& affects = std::get<DList>(h.args.at("affects").data);
    ASSERT_EQ(affects.size(), 1u);
    EXPECT_EQ(affects[0].type, Type::Material);
    EXPECT_EQ(e->program.operations[1].tool, "POLISH");
    EXPECT_EQ(std::get<double>(e->program.operations[1].args.at("size").data), 1.0);
}

TEST(Evaluator, LaterScriptRedefinesEarlierOne) {
    auto e = evaluate_texts({{"a.vol", "R = 1\nS = sphere { radius = R }\n"}, {"b.vol", "R = 3\n"}});
    ASSERT_EQ(e->text(), "");
    EXPECT_EQ(std::get<double>(e->node("S")->arg("radius")->data), 3.0);
    EXPECT_EQ(std::get<long long>(e->global("R")->data), 3);
}

TEST(Evaluator, DefineOverridesTheScriptsAssignment) {
    auto e = evaluate_texts({{"a.vol",
                              "R = 1.0\n"
                              "C = { 0 0 0 }\n"
                              "S = sphere { radius = R center = C }\n"
                              "M = material { }\nN = material { density = 7 }\n"
                              "L = interior_layer { material = WHICH }\n"
                              "WHICH = M\n"}},
                            {}, {"R=0.5", "C={1 2 3}", "WHICH=N"});
    ASSERT_EQ(e->text(), "");
    NodePtr s = e->node("S");
    EXPECT_EQ(std::get<double>(s->arg("radius")->data), 0.5);
    EXPECT_EQ(std::get<V3>(s->arg("center")->data), (V3{1, 2, 3}));
    EXPECT_EQ(node_of(e->node("L")->arg("material")).get(), e->node("N").get());
}

TEST(Evaluator, DefineOfAnUnassignedNameWarns) {
    auto e = evaluate_texts({{"a.vol", "S = sphere { }\n"}}, {}, {"RADIUS=2"});
    EXPECT_EQ(e->text(),
              "-D RADIUS:1:1: warning: -D RADIUS: no script assigns 'RADIUS'\n"
              "    2\n"
              "    ^\n");
    EXPECT_FALSE(e->diags.has_errors());
}

TEST(Evaluator, MalformedDefine) {
    DiagnosticEngine diags;
    Define d;
    EXPECT_FALSE(parse_define("RADIUS", d, diags));
    EXPECT_FALSE(parse_define("=3", d, diags));
    EXPECT_EQ(diags.render_to_string(),
              "strata: error: malformed -D 'RADIUS': expected NAME=VALUE\n"
              "strata: error: malformed -D '=3': expected NAME=VALUE\n");
}

TEST(Evaluator, FilesResolveBesideTheScriptThenInSearchDirs) {
    auto dir = test::temp_dir("eval-files");
    test::write_file(dir / "scripts" / "near.obj", "");
    test::write_file(dir / "lib1" / "far.obj", "");
    test::write_file(dir / "lib2" / "far.obj", "");
    test::write_file(dir / "lib2" / "only2.obj", "");
    EvalOptions options;
    options.search_dirs = {(dir / "lib1").string(), (dir / "lib2").string()};
    std::string script = (dir / "scripts" / "s.vol").string();
    auto e = evaluate_texts({{script,
                              "A = surface_mesh { file = near.obj }\n"
                              "B = surface_mesh { file = far.obj }\n"
                              "C = convex_hull { file = \"only2.obj\" }\n"}},
                            options);
    ASSERT_EQ(e->text(), "");
    EXPECT_EQ(std::get<std::string>(e->node("A")->arg("file")->data), (dir / "scripts" / "near.obj").string());
    EXPECT_EQ(std::get<std::string>(e->node("B")->arg("file")->data), (dir / "lib1" / "far.obj").string());
    EXPECT_EQ(std::get<std::string>(e->node("C")->arg("file")->data), (dir / "lib2" / "only2.obj").string());
}

TEST(Evaluator, StrataPathIsSearchedAfterIncludeDirs) {
    auto dir = test::temp_dir("eval-path");
    ::setenv("STRATA_PATH", ((dir / "p1").string() + "::" + (dir / "p2").string()).c_str(), 1);
    auto dirs = search_path({"inc"});
    ::unsetenv("STRATA_PATH");
    EXPECT_EQ(dirs, (std::vector<std::string>{"inc", (dir / "p1").string(), (dir / "p2").string()}));
}

TEST(Evaluator, UserDefinedToolsBindToTheirCppParameters) {
    auto e = evaluate_text(
        "void HAMMER(Model *model, Vec3f position = Vec3f(0,0,0), float magnitude = 1.0,\n"
        "            List<Material*> *affects = NULL, Gadget g = Gadget(2)) { }\n"
        "M = material { }\n"
        "V = volume { distance_field = sphere { } layers = { interior_layer { material = M } } }\n"
        "HAMMER { model = V magnitude = 2 affects = { M } }\n");
    // The script's HAMMER replaces the built-in one, with a note.
    EXPECT_EQ(e->diags.error_count(), 0) << e->text();
    ASSERT_EQ(e->diags.diagnostics().size(), 1u);
    EXPECT_EQ(e->diags.diagnostics()[0].severity, Severity::Note);
    ASSERT_EQ(e->program.operations.size(), 1u);
    const Operation& op = e->program.operations[0];
    EXPECT_TRUE(op.user_defined);
    EXPECT_EQ(op.args.at("model").type, Type::Model);
    EXPECT_EQ(op.args.at("magnitude").type, Type::Float);
    EXPECT_EQ(std::get<double>(op.args.at("magnitude").data), 2.0);
    EXPECT_EQ(std::get<DList>(op.args.at("affects").data).size(), 1u);
    EXPECT_EQ(std::get<DList>(op.args.at("affects").data)[0].type, Type::Material);
    // Left-out parameters keep their C++ default text, unevaluated.
    EXPECT_EQ(op.args.at("position").type, Type::Any);
    EXPECT_EQ(std::get<std::string>(op.args.at("position").data), "Vec3f(0,0,0)");
    EXPECT_EQ(std::get<std::string>(op.args.at("g").data), "Gadget(2)");
    EXPECT_FALSE(op.args.at("g").range.valid());
}

TEST(Evaluator, CallsOfCppSubstancesWithParameters) {
    auto e = evaluate_text(
        "Material* RINGS(Vec3f &p, float period = 0.2, int count = 3) { return 0; }\n"
        "L = interior_layer { material = RINGS { period = 0.5 } }\n");
    ASSERT_EQ(e->text(), "");
    NodePtr call = node_of(e->node("L")->arg("material"));
    ASSERT_TRUE(call);
    EXPECT_EQ(call->builtin, "RINGS");
    EXPECT_EQ(call->type, Type::Substance);
    EXPECT_EQ(std::get<double>(call->arg("period")->data), 0.5);
    EXPECT_EQ(call->arg("period")->type, Type::Float);
    EXPECT_EQ(std::get<std::string>(call->arg("count")->data), "3");
    EXPECT_EQ(call->arg("p"), nullptr);  // the point is implicit
}

TEST(Evaluator, ValuesAndOperationsAreSeparateNamespaces) {
    // DIRT is a material in the paper's §5.2 and a tool in §5.3.
    auto e = evaluate_text(
        "DIRT = material { color = { 0.35 0.27 0.18 } }\n"
        "G = volume { distance_field = plane { } layers = { interior_layer { material = DIRT } } }\n"
        "DIRT { model = G color = { 0.5 0.5 0.5 } }\n");
    ASSERT_EQ(e->text(), "");
    ASSERT_EQ(e->program.operations.size(), 1u);
    EXPECT_EQ(e->program.operations[0].tool, "DIRT");
    EXPECT_EQ(e->node("DIRT")->builtin, "material");
}

TEST(Evaluator, MaterialsInFirstDefinitionOrder) {
    auto e = evaluate_texts({{"a.vol",
                              "V = volume { distance_field = sphere { } layers = {\n"
                              "  interior_layer { material = B } interior_layer { material = A } } }\n"
                              "A = material { }\n"
                              "B = material { }\n"
                              "UNUSED = material { }\n"},
                             {"b.vol", "C = material { }\n"}});
    ASSERT_FALSE(e->diags.has_errors()) << e->text();
    std::vector<std::string> names;
    for (auto& m : e->program.materials) names.push_back(m->assigned_name);
    EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "UNUSED", "C"}));
}

TEST(Evaluator, BareBuiltinNameIsACallWithDefaults) {
    auto e = evaluate_text("V = volume { distance_field = sphere layers = { interior_layer { material = nothing } } }\n");
    ASSERT_EQ(e->text(), "");
    NodePtr s = node_of(e->node("V")->arg("distance_field"));
    EXPECT_EQ(s->builtin, "sphere");
    EXPECT_EQ(std::get<double>(s->arg("radius")->data), 1.0);
}

TEST(Evaluator, TopLevelValuesWithoutModelMeaningAreFine) {
    auto e = evaluate_text("X = 3\nY = \"text\"\nZ = { 1 2 }\nW = X\n");
    ASSERT_EQ(e->text(), "");
    EXPECT_EQ(e->global("X")->type, Type::Integer);
    EXPECT_EQ(e->global("Y")->type, Type::String);
    EXPECT_EQ(e->global("Z")->type, Type::List);
    EXPECT_EQ(std::get<long long>(e->global("W")->data), 3);
}

TEST(Evaluator, SaveResolvesItsOutputAgainstTheWorkingDirectory) {
    auto e = evaluate_text(
        "V = volume { distance_field = sphere { } layers = { interior_layer { material = nothing } } }\n"
        "save { model = V file = out/model.vtu }\n");
    ASSERT_EQ(e->text(), "");
    ASSERT_EQ(e->program.operations.size(), 1u);
    EXPECT_EQ(std::get<std::string>(e->program.operations[0].args.at("file").data),
              (fs::current_path() / "out" / "model.vtu").string());
}
