// The evaluator's diagnostics, each checked against its full rendered text
// (GNU format: file:line:col: severity: message, source line, caret line).
#include <gtest/gtest.h>

#include "eval_test_util.h"
#include "support/test_support.h"

using namespace strata;
using namespace strata::lang;
using strata::test::evaluate_text;
using strata::test::evaluate_texts;

TEST(EvalDiagnostics, UnknownKeyWithDidYouMean) {
    auto e = evaluate_text(
        "L = interior_layer {\n"
        "  material = nothing\n"
        "  thicknes = fill }\n");
    EXPECT_EQ(e->text(),
              "test.vol:3:3: error: unknown key 'thicknes' for 'interior_layer'\n"
              "      thicknes = fill }\n"
              "      ^~~~~~~~\n"
              "test.vol:3:3: note: did you mean 'thickness'?\n"
              "      thicknes = fill }\n"
              "      ^~~~~~~~\n");
    EXPECT_EQ(e->global("L"), nullptr);
}

TEST(EvalDiagnostics, UnknownKeyWithoutCloseMatch) {
    auto e = evaluate_text("S = sphere { colour = 1 }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:14: error: unknown key 'colour' for 'sphere'\n"
              "    S = sphere { colour = 1 }\n"
              "                 ^~~~~~\n");
}

TEST(EvalDiagnostics, MissingRequiredKeyNamesTheSignature) {
    auto e = evaluate_text("L = interior_layer { thickness = 0.5 }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:5: error: missing required key 'material' for 'interior_layer'\n"
              "    L = interior_layer { thickness = 0.5 }\n"
              "        ^~~~~~~~~~~~~~\n"
              "strata: note: interior_layer { material: substance, thickness: thickness = 1.0, velocity: velocity "
              "(optional), accuracy: float (optional) }\n");
}

TEST(EvalDiagnostics, MissingVariadicKey) {
    auto e = evaluate_text("U = union { distance_field_1 = sphere { } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:5: error: missing required key 'distance_field_2' for 'union'\n"
              "    U = union { distance_field_1 = sphere { } }\n"
              "        ^~~~~\n"
              "strata: note: union { distance_field_1 ... distance_field_N: distance_field (N >= 2), velocity: "
              "velocity = 1.0 }\n");
}

TEST(EvalDiagnostics, VariadicKeysMustBeContiguous) {
    auto e = evaluate_text("U = union { distance_field_1 = sphere { } distance_field_3 = box { } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:43: error: 'distance_field_3' is given without 'distance_field_2'\n"
              "    U = union { distance_field_1 = sphere { } distance_field_3 = box { } }\n"
              "                                              ^~~~~~~~~~~~~~~~\n");
}

TEST(EvalDiagnostics, DuplicateKeyPointsAtTheFirst) {
    auto e = evaluate_text("S = sphere { radius = 1 radius = 2 }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:25: error: duplicate key 'radius' for 'sphere'\n"
              "    S = sphere { radius = 1 radius = 2 }\n"
              "                            ^~~~~~\n"
              "test.vol:1:14: note: 'radius' is first given here\n"
              "    S = sphere { radius = 1 radius = 2 }\n"
              "                 ^~~~~~\n");
}

TEST(EvalDiagnostics, WrongType) {
    auto e = evaluate_text("V = volume { distance_field = 0.5 layers = interior_layer { material = nothing } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:31: error: wrong type for 'distance_field' of 'volume': expected distance_field, got float\n"
              "    V = volume { distance_field = 0.5 layers = interior_layer { material = nothing } }\n"
              "                                  ^~~\n");
}

TEST(EvalDiagnostics, WrongTypeThroughANameShowsItsDefinition) {
    auto e = evaluate_text(
        "CHOCOLATE = material { }\n"
        "V = volume { distance_field = CHOCOLATE layers = interior_layer { material = nothing } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:2:31: error: wrong type for 'distance_field' of 'volume': expected distance_field, got "
              "material\n"
              "    V = volume { distance_field = CHOCOLATE layers = interior_layer { material = nothing } }\n"
              "                                  ^~~~~~~~~\n"
              "test.vol:1:1: note: 'CHOCOLATE' is defined here\n"
              "    CHOCOLATE = material { }\n"
              "    ^~~~~~~~~\n");
}

TEST(EvalDiagnostics, WrongTypeOfAListElement) {
    auto e = evaluate_text("V = volume { distance_field = sphere { } layers = { interior_layer { material = nothing } 3 } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:91: error: wrong type for 'layers' of 'volume': expected layer, got integer\n"
              "    V = volume { distance_field = sphere { } layers = { interior_layer { material = nothing } 3 } }\n"
              "                                                                                              ^\n");
}

TEST(EvalDiagnostics, Vec3NeedsThreeNumbers) {
    auto e = evaluate_text("S = sphere { center = { 1 2 } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:23: error: wrong type for 'center' of 'sphere': expected vec3, got list of 2 items\n"
              "    S = sphere { center = { 1 2 } }\n"
              "                          ^~~~~~~\n"
              "strata: note: a vec3 is a list of 3 numbers: { x y z }\n");
}

TEST(EvalDiagnostics, ValueOutOfRange) {
    auto e = evaluate_text("M = material { poisson_ratio = 0.7 }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:32: error: value out of range for 'poisson_ratio' of 'material': 0.7 is not in [0, 0.5)\n"
              "    M = material { poisson_ratio = 0.7 }\n"
              "                                   ^~~\n");
}

TEST(EvalDiagnostics, InvalidChoice) {
    auto e = evaluate_text("P = painted { attribute = grey }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:27: error: invalid value 'grey' for 'attribute' of 'painted': expected quality | red | "
              "green | blue | gray\n"
              "    P = painted { attribute = grey }\n"
              "                              ^~~~\n"
              "test.vol:1:27: note: did you mean 'gray'?\n"
              "    P = painted { attribute = grey }\n"
              "                              ^~~~\n");
}

TEST(EvalDiagnostics, UndefinedNameReportedOnceNotAtDependents) {
    auto e = evaluate_text(
        "A = sphere { radius = RADIUS }\n"
        "B = union { distance_field_1 = A distance_field_2 = A }\n"
        "C = sphere { radius = RADIUS }\n"
        "D = volume { distance_field = B layers = interior_layer { material = nothing } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:23: error: undefined name 'RADIUS'\n"
              "    A = sphere { radius = RADIUS }\n"
              "                          ^~~~~~\n");
    EXPECT_EQ(e->diags.error_count(), 1);
}

TEST(EvalDiagnostics, UndefinedNameWithDidYouMean) {
    auto e = evaluate_text(
        "CHOCOLATE = material { }\n"
        "L = interior_layer { material = CHOCOLTE }\n");
    EXPECT_EQ(e->text(),
              "test.vol:2:33: error: undefined name 'CHOCOLTE'\n"
              "    L = interior_layer { material = CHOCOLTE }\n"
              "                                    ^~~~~~~~\n"
              "test.vol:2:33: note: did you mean 'CHOCOLATE'?\n"
              "    L = interior_layer { material = CHOCOLTE }\n"
              "                                    ^~~~~~~~\n");
}

TEST(EvalDiagnostics, ToolIsNotAValue) {
    auto e = evaluate_text("X = HAMMER\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:5: error: undefined name 'HAMMER'\n"
              "    X = HAMMER\n"
              "        ^~~~~~\n"
              "strata: note: 'HAMMER' is also a tool, but tools are operations, not values\n");
}

TEST(EvalDiagnostics, CyclicDefinitionNotesEveryStep) {
    auto e = evaluate_text(
        "A = union { distance_field_1 = B distance_field_2 = sphere { } }\n"
        "B = offset { distance_field = C }\n"
        "C = A\n"
        "D = A\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:1: error: cyclic definition of 'A'\n"
              "    A = union { distance_field_1 = B distance_field_2 = sphere { } }\n"
              "    ^\n"
              "test.vol:1:32: note: 'A' refers to 'B' here\n"
              "    A = union { distance_field_1 = B distance_field_2 = sphere { } }\n"
              "                                   ^\n"
              "test.vol:2:31: note: 'B' refers to 'C' here\n"
              "    B = offset { distance_field = C }\n"
              "                                  ^\n"
              "test.vol:3:5: note: 'C' refers to 'A' here\n"
              "    C = A\n"
              "        ^\n");
    EXPECT_EQ(e->diags.error_count(), 1);
    EXPECT_TRUE(e->program.globals.empty());
}

TEST(EvalDiagnostics, SelfReference) {
    auto e = evaluate_text("X = { 1 X }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:1: error: cyclic definition of 'X'\n"
              "    X = { 1 X }\n"
              "    ^\n"
              "test.vol:1:9: note: 'X' refers to itself here\n"
              "    X = { 1 X }\n"
              "            ^\n");
}

TEST(EvalDiagnostics, UnknownOperation) {
    auto e = evaluate_text("HAMMR { model = V }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:1: error: unknown operation 'HAMMR'\n"
              "    HAMMR { model = V }\n"
              "    ^~~~~\n"
              "test.vol:1:1: note: did you mean 'HAMMER'?\n"
              "    HAMMR { model = V }\n"
              "    ^~~~~\n");
}

TEST(EvalDiagnostics, ValueBuiltinIsNotAnOperation) {
    auto e = evaluate_text("sphere { radius = 2 }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:1: error: 'sphere' computes a value and is not an operation; assign it to a name: NAME = "
              "sphere { ... }\n"
              "    sphere { radius = 2 }\n"
              "    ^~~~~~\n");
}

TEST(EvalDiagnostics, UnknownFunction) {
    auto e = evaluate_text("S = spher { }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:5: error: unknown function 'spher'\n"
              "    S = spher { }\n"
              "        ^~~~~\n"
              "test.vol:1:5: note: did you mean 'sphere'?\n"
              "    S = spher { }\n"
              "        ^~~~~\n");
}

TEST(EvalDiagnostics, RedefinitionInOneScript) {
    auto e = evaluate_text("R = 1\nR = 2\n");
    EXPECT_EQ(e->text(),
              "test.vol:2:1: error: redefinition of 'R'\n"
              "    R = 2\n"
              "    ^\n"
              "test.vol:1:1: note: previous definition is here\n"
              "    R = 1\n"
              "    ^\n");
}

TEST(EvalDiagnostics, BuiltinNamesCannotBeAssigned) {
    auto e = evaluate_text("sphere = 3\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:1: error: cannot assign to 'sphere': it is the name of a built-in\n"
              "    sphere = 3\n"
              "    ^~~~~~\n");
}

TEST(EvalDiagnostics, FillOnlyForInteriorLayers) {
    auto e = evaluate_text("L = exterior_layer { material = nothing thickness = fill }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:53: error: 'fill' is only allowed for interior layers\n"
              "    L = exterior_layer { material = nothing thickness = fill }\n"
              "                                                        ^~~~\n");
}

TEST(EvalDiagnostics, LayerAfterFillIsNeverReached) {
    auto e = evaluate_text(
        "V = volume { distance_field = sphere { } layers = {\n"
        "  interior_layer { material = nothing thickness = fill }\n"
        "  interior_layer { material = nothing } } }\n");
    EXPECT_EQ(e->text(),
              "test.vol:3:3: warning: this interior layer is never reached\n"
              "      interior_layer { material = nothing } } }\n"
              "      ^~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~\n"
              "test.vol:2:3: note: an earlier interior layer fills the whole interior\n"
              "      interior_layer { material = nothing thickness = fill }\n"
              "      ^~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~\n");
    EXPECT_FALSE(e->diags.has_errors());
}

TEST(EvalDiagnostics, MissingFileNamesEveryPlaceLookedIn) {
    auto dir = test::temp_dir("diag-missing");
    EvalOptions options;
    options.search_dirs = {(dir / "lib").string()};
    std::string script = (dir / "s.vol").string();
    auto e = evaluate_texts({{script, "M = surface_mesh { file = candy.obj }\n"}}, options);
    EXPECT_EQ(e->text(), script +
                             ":1:27: error: cannot find file 'candy.obj'\n"
                             "    M = surface_mesh { file = candy.obj }\n"
                             "                              ^~~~~~~~~\n"
                             "strata: note: looked for " +
                             (dir / "candy.obj").string() + "\nstrata: note: looked for " +
                             (dir / "lib" / "candy.obj").string() + "\n");
}

TEST(EvalDiagnostics, NotAFile) {
    auto dir = test::temp_dir("diag-dir");
    std::filesystem::create_directories(dir / "meshes.d");
    std::string script = (dir / "s.vol").string();
    auto e = evaluate_texts({{script, "M = surface_mesh { file = meshes.d }\n"}});
    EXPECT_EQ(e->text(), script +
                             ":1:27: error: 'meshes.d' is not a file\n"
                             "    M = surface_mesh { file = meshes.d }\n"
                             "                              ^~~~~~~~\n"
                             "strata: note: " +
                             (dir / "meshes.d").string() + " is a directory\n");
}

TEST(EvalDiagnostics, UndefinedNameInLookup) {
    auto e = evaluate_text("Material* F(Vec3f &p) { return Lookup(\"GOLD\"); }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:39: error: undefined name 'GOLD'\n"
              "    Material* F(Vec3f &p) { return Lookup(\"GOLD\"); }\n"
              "                                          ^~~~~~\n");
}

TEST(EvalDiagnostics, CppFunctionNamedLikeABuiltin) {
    auto e = evaluate_text("float sphere(Vec3f &p) { return 0; }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:7: error: C++ function 'sphere' has the name of a built-in\n"
              "    float sphere(Vec3f &p) { return 0; }\n"
              "          ^~~~~~\n");
}

TEST(EvalDiagnostics, MissingKeyOfACppTool) {
    auto e = evaluate_text(
        "void POLISH(Model *model, float size) { }\n"
        "V = volume { distance_field = sphere { } layers = interior_layer { material = nothing } }\n"
        "POLISH { model = V }\n");
    EXPECT_EQ(e->text(),
              "test.vol:1:6: note: the script's C++ function 'POLISH' replaces the built-in tool\n"
              "    void POLISH(Model *model, float size) { }\n"
              "         ^~~~~~\n"
              "test.vol:3:1: error: missing required key 'size' for 'POLISH'\n"
              "    POLISH { model = V }\n"
              "    ^~~~~~\n"
              "test.vol:1:1: note: 'POLISH' is defined here: void POLISH(Model *model, float size)\n"
              "    void POLISH(Model *model, float size) { }\n"
              "    ^~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~\n");
}

TEST(EvalDiagnostics, DefineWithAWrongType) {
    auto e = evaluate_texts({{"a.vol", "R = 1\nS = sphere { radius = R }\n"}}, {}, {"R=\"big\""});
    EXPECT_EQ(e->text(),
              "a.vol:2:23: error: wrong type for 'radius' of 'sphere': expected float, got string\n"
              "    S = sphere { radius = R }\n"
              "                          ^\n"
              "-D R:1:1: note: 'R' is defined here\n"
              "    \"big\"\n"
              "    ^~~~~\n");
}

TEST(EvalDiagnostics, PathologicalNestingIsAnErrorNotACrash) {
    // A chain of 5000 names, each defined by the next.
    std::string text;
    for (int i = 0; i < 5000; ++i) text.append("A").append(std::to_string(i)).append(" = A").append(std::to_string(i + 1)).append("\n");
    text += "A5000 = 1\n";
    auto e = evaluate_text(text);
    EXPECT_EQ(e->diags.error_count(), 1);
    EXPECT_NE(e->text().find("error: values nested too deeply (more than 1000 levels through names, calls and lists)"),
              std::string::npos);
    // Through calls and names together: 8 names, each 190 calls deep.
    std::string calls;
    for (int i = 0; i < 8; ++i) {
        calls.append("X").append(std::to_string(i)).append(" = ");
        for (int k = 0; k < 190; ++k) calls.append("offset { distance_field = ");
        calls.append("X").append(std::to_string(i + 1));
        for (int k = 0; k < 190; ++k) calls.append(" }");
        calls.append("\n");
    }
    calls.append("X8 = sphere { }\n");
    auto deep = evaluate_text(calls);
    EXPECT_EQ(deep->diags.error_count(), 1) << deep->text().substr(0, 300);
    // Just below the limit evaluates.
    std::string ok;
    for (int i = 0; i < 900; ++i) ok.append("B").append(std::to_string(i)).append(" = B").append(std::to_string(i + 1)).append("\n");
    ok += "B900 = 1\n";
    auto fine = evaluate_text(ok);
    EXPECT_EQ(fine->text(), "");
    EXPECT_EQ(std::get<long long>(fine->global("B0")->data), 1);
}

TEST(EvalDiagnostics, TwoMaterialsWithOneName) {
    auto e = evaluate_text(
        "A = material { name = \"clay\" }\n"
        "B = material { name = \"clay\" density = 2000 }\n"
        "C = A\n");
    EXPECT_EQ(e->text(),
              "test.vol:2:23: warning: two different materials are named 'clay'\n"
              "    B = material { name = \"clay\" density = 2000 }\n"
              "                          ^~~~~~\n"
              "test.vol:1:23: note: the other one is here\n"
              "    A = material { name = \"clay\" }\n"
              "                          ^~~~~~\n");
    EXPECT_FALSE(e->diags.has_errors());
    EXPECT_EQ(e->program.materials.size(), 2u);  // C is A, not a third material
}
