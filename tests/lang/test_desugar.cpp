// Desugaring of per-layer velocities (§2.4): the sugared LUMPY_CANDY and the
// form the paper prints as its equivalent must give the same description.
#include <gtest/gtest.h>

#include "eval_test_util.h"
#include "lang/description_util.h"
#include "lang/desugar.h"
#include "support/test_support.h"

using namespace strata;
using namespace strata::lang;
using strata::test::evaluate_texts;

namespace {

// The two forms exactly as §2.4 prints them, plus definitions of what they use.
const char* kSugared =
    "LUMPY_CANDY = volume {\n"
    "  distance_field = surface_mesh {\n"
    "    file = candy.obj }\n"
    "  layers = {\n"
    "    exterior_layer {\n"
    "      material = PINK_FROSTING\n"
    "      thickness = 0.1\n"
    "      velocity = BUMPY }\n"
    "    exterior_layer {\n"
    "      material = FOIL_WRAPPER\n"
    "      thickness = 0.05\n"
    "      velocity = DIAGONAL } } }\n";
const char* kDesugared =
    "LUMPY_CANDY = volume {\n"
    "  distance_field = from_volume_surface {\n"
    "    volume = volume {\n"
    "      distance_field = surface_mesh {\n"
    "        file = candy.obj\n"
    "        velocity = BUMPY }\n"
    "      layers = {\n"
    "        exterior_layer {\n"
    "          material = PINK_FROSTING\n"
    "          thickness = 0.1 } } }\n"
    "    velocity = DIAGONAL }\n"
    "  layers = {\n"
    "    exterior_layer {\n"
    "      material = FOIL_WRAPPER\n"
    "      thickness = 0.05 } } }\n";
const char* kDefinitions =
    "BUMPY = turbulence { octaves = 4 offset = 1 }\n"
    "float DIAGONAL(Vec3f &p) { return 1.0 + p.x() + p.y(); }\n"
    "PINK_FROSTING = material { color = { 0.96 0.62 0.72 } }\n"
    "FOIL_WRAPPER = material { color = { 0.8 0.8 0.83 } }\n";

struct Fixture {
    std::filesystem::path dir = test::temp_dir("desugar");
    Fixture() { test::write_file(dir / "candy.obj", ""); }
    std::unique_ptr<test::Evaluated> eval(const std::string& text, bool desugar = true) {
        EvalOptions options;
        options.desugar = desugar;
        return evaluate_texts({{(dir / "s.vol").string(), text}}, options);
    }
};

NodePtr node_of(const DValue* v) {
    auto* n = v ? std::get_if<NodePtr>(&v->data) : nullptr;
    return n ? *n : nullptr;
}

}  // namespace

TEST(Desugar, LumpyCandyEqualsThePrintedDesugaredForm) {
    Fixture f;
    auto sugared = f.eval(std::string(kSugared) + kDefinitions);
    auto desugared = f.eval(std::string(kDesugared) + kDefinitions);
    ASSERT_FALSE(sugared->diags.has_errors()) << sugared->text();
    ASSERT_FALSE(desugared->diags.has_errors()) << desugared->text();
    NodePtr a = sugared->node("LUMPY_CANDY"), b = desugared->node("LUMPY_CANDY");
    ASSERT_TRUE(a && b);
    EXPECT_TRUE(structurally_equal(*a, *b)) << to_text(*a) << "\n  vs\n" << to_text(*b);
}

TEST(Desugar, TheRewriteHasThePaperShape) {
    Fixture f;
    auto e = f.eval(std::string(kSugared) + kDefinitions);
    ASSERT_FALSE(e->diags.has_errors()) << e->text();
    NodePtr outer = e->node("LUMPY_CANDY");
    EXPECT_EQ(outer->assigned_name, "LUMPY_CANDY");
    NodePtr surface = node_of(outer->arg("distance_field"));
    ASSERT_EQ(surface->builtin, "from_volume_surface");
    EXPECT_EQ(std::get<CppFunctionRef>(surface->arg("velocity")->data).name, "DIAGONAL");
    const DList& outer_layers = std::get<DList>(outer->arg("layers")->data);
    ASSERT_EQ(outer_layers.size(), 1u);
    EXPECT_EQ(node_of(&outer_layers[0])->arg("velocity"), nullptr);
    EXPECT_EQ(node_of(node_of(&outer_layers[0])->arg("material"))->assigned_name, "FOIL_WRAPPER");

    NodePtr inner = node_of(surface->arg("volume"));
    ASSERT_EQ(inner->builtin, "volume");
    NodePtr mesh = node_of(inner->arg("distance_field"));
    ASSERT_EQ(mesh->builtin, "surface_mesh");
    NodePtr bumpy = node_of(mesh->arg("velocity"));
    ASSERT_TRUE(bumpy);
    EXPECT_EQ(bumpy.get(), e->node("BUMPY").get());
    const DList& inner_layers = std::get<DList>(inner->arg("layers")->data);
    ASSERT_EQ(inner_layers.size(), 1u);
    EXPECT_EQ(node_of(node_of(&inner_layers[0])->arg("material"))->assigned_name, "PINK_FROSTING");
}

TEST(Desugar, CalledDirectlyOnTheSugaredDescription) {
    Fixture f;
    auto raw = f.eval(std::string(kSugared) + kDefinitions, /*desugar=*/false);
    auto printed = f.eval(std::string(kDesugared) + kDefinitions, /*desugar=*/false);
    ASSERT_FALSE(raw->diags.has_errors()) << raw->text();
    NodePtr sugared = raw->node("LUMPY_CANDY");
    // Without desugaring the layers still carry their velocities.
    const DList& layers = std::get<DList>(sugared->arg("layers")->data);
    ASSERT_TRUE(node_of(&layers[0])->arg("velocity"));
    EXPECT_FALSE(structurally_equal(*sugared, *printed->node("LUMPY_CANDY")));
    DiagnosticEngine diags;
    NodePtr out = desugar_layer_velocities(sugared, diags);
    ASSERT_TRUE(out) << diags.render_to_string();
    EXPECT_TRUE(structurally_equal(*out, *printed->node("LUMPY_CANDY")));
}

TEST(Desugar, PaperScriptFilesAgree) {
    std::filesystem::path dir = std::filesystem::path(STRATA_SOURCE_DIR) / "scripts" / "paper";
    auto read = [&](const char* name) {
        std::filesystem::path p = dir / name;
        return std::make_pair(p.string(), test::read_file(p));
    };
    auto a = evaluate_texts({read("lumpy_candy.vol")});
    auto b = evaluate_texts({read("lumpy_candy_desugared.vol")});
    ASSERT_FALSE(a->diags.has_errors()) << a->text();
    ASSERT_FALSE(b->diags.has_errors()) << b->text();
    EXPECT_TRUE(structurally_equal(*a->node("LUMPY_CANDY"), *b->node("LUMPY_CANDY")));
}

TEST(Desugar, EachVelocityStartsANestedVolume) {
    Fixture f;
    auto e = f.eval(
        "V = volume { distance_field = sphere { } layers = {\n"
        "  interior_layer { material = nothing thickness = fill velocity = 2 }\n"
        "  exterior_layer { material = nothing thickness = 0.1 }\n"
        "  exterior_layer { material = nothing thickness = 0.2 velocity = 3 }\n"
        "  exterior_layer { material = nothing thickness = 0.3 velocity = 4 }\n"
        "  exterior_layer { material = nothing thickness = 0.4 } } }\n");
    ASSERT_FALSE(e->diags.has_errors()) << e->text();
    // Walk inward: (0.3, 0.4) with velocity 4, then (0.2) with 3, then the sphere with 2.
    std::vector<std::vector<double>> groups;
    std::vector<double> velocities;
    NodePtr v = e->node("V");
    while (true) {
        std::vector<double> th;
        for (auto& l : std::get<DList>(v->arg("layers")->data)) {
            const DValue* t = node_of(&l)->arg("thickness");
            th.push_back(std::holds_alternative<double>(t->data) ? std::get<double>(t->data) : -1.0);
            EXPECT_EQ(node_of(&l)->arg("velocity"), nullptr);
        }
        groups.push_back(th);
        NodePtr field = node_of(v->arg("distance_field"));
        velocities.push_back(std::get<double>(field->arg("velocity")->data));
        if (field->builtin != "from_volume_surface") {
            EXPECT_EQ(field->builtin, "sphere");
            break;
        }
        v = node_of(field->arg("volume"));
    }
    EXPECT_EQ(groups, (std::vector<std::vector<double>>{{0.3, 0.4}, {0.2}, {-1.0, 0.1}}));
    EXPECT_EQ(velocities, (std::vector<double>{4, 3, 2}));
}

TEST(Desugar, NoLayerVelocityLeavesTheVolumeAlone) {
    Fixture f;
    auto e = f.eval("V = volume { distance_field = sphere { velocity = 2 } layers = {\n"
                    "  exterior_layer { material = nothing } } }\n",
                    false);
    ASSERT_FALSE(e->diags.has_errors()) << e->text();
    DiagnosticEngine diags;
    NodePtr v = e->node("V");
    EXPECT_EQ(desugar_layer_velocities(v, diags).get(), v.get());
}

TEST(Desugar, StructuralEqualityNoticesDifferences) {
    Fixture f;
    auto a = f.eval("V = sphere { radius = 1 }\nW = sphere { radius = 1 }\nX = sphere { radius = 1.5 }\n");
    ASSERT_FALSE(a->diags.has_errors());
    EXPECT_TRUE(structurally_equal(*a->node("V"), *a->node("W")));
    EXPECT_FALSE(structurally_equal(*a->node("V"), *a->node("X")));
}

TEST(Desugar, InteriorLayerWithItsOwnVelocityAfterTheFirstIsAnError) {
    Fixture f;
    auto e = f.eval(
        "V = volume { distance_field = sphere { } layers = {\n"
        "  interior_layer { material = nothing thickness = 0.1 }\n"
        "  interior_layer { material = nothing thickness = fill velocity = 2 } } }\n");
    std::string path = (f.dir / "s.vol").string();
    EXPECT_EQ(e->text(), path +
                             ":3:67: error: cannot desugar a velocity on an interior layer that is not the first "
                             "layer\n"
                             "      interior_layer { material = nothing thickness = fill velocity = 2 } } }\n"
                             "    " + std::string(66, ' ') + "^\n"
                             "strata: note: a per-layer velocity starts a volume grown outward from the outer surface "
                             "of the layers before it, so only exterior layers can follow it; give the velocity to "
                             "the distance field instead\n");
}

TEST(Desugar, InteriorLayerAfterAVelocityLayerIsAnError) {
    Fixture f;
    auto e = f.eval(
        "V = volume { distance_field = sphere { } layers = {\n"
        "  exterior_layer { material = nothing velocity = 2 }\n"
        "  exterior_layer { material = nothing velocity = 3 }\n"
        "  interior_layer { material = nothing thickness = fill } } }\n");
    std::string path = (f.dir / "s.vol").string();
    EXPECT_EQ(e->text(), path +
                             ":4:3: error: cannot desugar an interior layer that follows a layer with its own "
                             "velocity\n"
                             "      interior_layer { material = nothing thickness = fill } } }\n"
                             "      ^~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~~\n" +
                             path +
                             ":3:50: note: the velocity that starts a nested volume is given here\n"
                             "      exterior_layer { material = nothing velocity = 3 }\n"
                             "                                                     ^\n");
}

TEST(Desugar, VelocityOnBothTheFieldAndTheFirstLayerIsAnError) {
    Fixture f;
    auto e = f.eval(
        "V = volume { distance_field = sphere { velocity = 2 } layers = {\n"
        "  exterior_layer { material = nothing velocity = 3 } } }\n");
    std::string path = (f.dir / "s.vol").string();
    EXPECT_EQ(e->text(), path +
                             ":2:50: error: velocity given both on this layer and on its distance field\n"
                             "      exterior_layer { material = nothing velocity = 3 } } }\n"
                             "                                                     ^\n" +
                             path +
                             ":1:51: note: the distance field's velocity is given here\n"
                             "    V = volume { distance_field = sphere { velocity = 2 } layers = {\n"
                             "                                                      ^\n");
}
