// Invariants of the built-in table, and freshness of docs/reference.md, which
// is generated from it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>

#include "lang/builtins.h"
#include "lang/evaluator.h"
#include "lang/reference_doc.h"
#include "support/test_support.h"

using namespace strata;
using namespace strata::lang;

TEST(Builtins, EveryBuiltinAndParameterIsDocumented) {
    ASSERT_FALSE(builtins().empty());
    for (const BuiltinSpec& b : builtins()) {
        EXPECT_FALSE(b.doc.empty()) << b.name;
        EXPECT_EQ(b.doc.find('\n'), std::string::npos) << b.name << ": doc is one line";
        std::set<std::string> names;
        for (const ParamSpec& p : b.params) {
            EXPECT_FALSE(p.doc.empty()) << b.name << "." << p.name;
            EXPECT_EQ(p.doc.find('\n'), std::string::npos) << b.name << "." << p.name;
            EXPECT_TRUE(names.insert(p.name).second) << b.name << " declares " << p.name << " twice";
            EXPECT_EQ(p.kind == ParamKind::Default, !p.default_text.empty()) << b.name << "." << p.name;
            if (p.type == Type::List) {
                EXPECT_NE(p.element, Type::Any) << b.name << "." << p.name;
            }
            if (p.variadic) {
                EXPECT_GE(p.min_count, 1) << b.name << "." << p.name;
            }
            if (p.role == StringRole::Choice) {
                EXPECT_FALSE(p.choices.empty());
                if (p.kind == ParamKind::Default) {
                    EXPECT_NE(std::find(p.choices.begin(), p.choices.end(), p.default_text), p.choices.end());
                }
            }
        }
    }
}

TEST(Builtins, NamesAreUniqueWithinEachNamespace) {
    std::set<std::string> values, operations;
    for (const BuiltinSpec& b : builtins()) {
        auto& ns = b.operation ? operations : values;
        EXPECT_TRUE(ns.insert(b.name).second) << b.name;
        EXPECT_EQ(b.operation ? find_operation(b.name) : find_builtin(b.name), &b);
    }
    EXPECT_EQ(find_builtin("HAMMER"), nullptr);
    EXPECT_EQ(find_operation("sphere"), nullptr);
}

TEST(Builtins, DefaultsTypeCheck) {
    DiagnosticEngine diags;
    check_builtin_defaults(diags);
    EXPECT_EQ(diags.render_to_string(), "");
}

TEST(Builtins, EveryFieldTakesAVelocity) {
    int fields = 0;
    for (const BuiltinSpec& b : builtins()) {
        if (b.result != Type::DistanceField && b.result != Type::Function) continue;
        ++fields;
        const ParamSpec* v = b.param("velocity");
        ASSERT_TRUE(v) << b.name;
        EXPECT_EQ(v->type, Type::Velocity);
        EXPECT_EQ(v->kind, ParamKind::Default);
        EXPECT_EQ(v->default_text, "1.0") << b.name;
    }
    EXPECT_GE(fields, 20);
}

// Appendix A of the paper: the selected built-in functions and their parameters.
TEST(Builtins, AppendixASignatures) {
    auto expect = [](const char* name, Type result, std::vector<std::tuple<std::string, Type, std::string>> params) {
        const BuiltinSpec* b = find_builtin(name);
        ASSERT_TRUE(b) << name;
        EXPECT_EQ(b->result, result) << name;
        for (auto& [key, type, def] : params) {
            int index = 0;
            const ParamSpec* p = b->param(key);
            if (!p) p = variadic_param(*b, key, &index);
            ASSERT_TRUE(p) << name << "." << key;
            EXPECT_EQ(p->type, type) << name << "." << key;
            if (def.empty()) {
                EXPECT_TRUE(p->kind == ParamKind::Required || p->kind == ParamKind::AssignedName) << name << "." << key;
            } else {
                EXPECT_EQ(p->default_text, def) << name << "." << key;
            }
        }
    };
    expect("material", Type::Material, {{"name", Type::String, ""}, {"density", Type::Float, "1000"}});
    for (const char* layer : {"interior_layer", "exterior_layer"})
        expect(layer, Type::Layer, {{"material", Type::Substance, ""}, {"thickness", Type::Thickness, "1.0"}});
    expect("surface_mesh", Type::DistanceField, {{"file", Type::String, ""}, {"velocity", Type::Velocity, "1.0"}});
    expect("union", Type::DistanceField,
           {{"distance_field_1", Type::DistanceField, ""}, {"distance_field_2", Type::DistanceField, ""},
            {"velocity", Type::Velocity, "1.0"}});
    expect("from_volume_surface", Type::DistanceField,
           {{"volume", Type::Volume, ""}, {"velocity", Type::Velocity, "1.0"}});
    expect("load", Type::Volume, {{"file", Type::String, ""}});
    expect("volume", Type::Volume, {{"distance_field", Type::DistanceField, ""}, {"layers", Type::Layers, ""}});
    expect("precedence", Type::Volume, {{"volume_1", Type::Volume, ""}, {"volume_2", Type::Volume, ""}});
}

TEST(Builtins, ToolsHaveThePapersDefaults) {
    const BuiltinSpec* h = find_operation("HAMMER");
    ASSERT_TRUE(h);
    EXPECT_EQ(h->param("model")->kind, ParamKind::Required);
    EXPECT_EQ(h->param("position")->default_text, "{ 0 0 0 }");
    EXPECT_EQ(h->param("orientation")->default_text, "{ 1 0 0 }");
    EXPECT_EQ(h->param("magnitude")->default_text, "1.0");
    EXPECT_EQ(h->param("size")->default_text, "1.0");
    EXPECT_EQ(h->param("affects")->kind, ParamKind::Optional);
    EXPECT_EQ(find_operation("WASH")->param("num_particles")->default_text, "10000");
    EXPECT_EQ(find_operation("WASH")->param("particle_life")->default_text, "1.0");
    EXPECT_EQ(find_operation("POLISH")->param("size")->default_text, "1.0");
    for (const char* t : {"DIRT", "ERODE", "LICHEN", "save"}) {
        ASSERT_TRUE(find_operation(t)) << t;
        EXPECT_EQ(find_operation(t)->param("model")->type, Type::Model);
    }
}

TEST(Builtins, SignatureText) {
    EXPECT_EQ(signature(*find_builtin("interior_layer")),
              "interior_layer { material: substance, thickness: thickness = 1.0, velocity: velocity (optional), accuracy: float (optional) }");
    EXPECT_EQ(signature(*find_builtin("precedence")), "precedence { volume_1 ... volume_N: volume (N >= 2) }");
    EXPECT_EQ(signature(*find_builtin("convex_hull")), "convex_hull { file: file, velocity: velocity = 1.0 }");
}

TEST(Builtins, TextDocNamesEveryParameter) {
    for (const BuiltinSpec& b : builtins()) {
        std::string text = builtin_text(b);
        EXPECT_EQ(text.rfind(signature(b), 0), 0u) << b.name;
        for (const ParamSpec& p : b.params) EXPECT_NE(text.find("  " + p.name), std::string::npos) << b.name << "." << p.name;
    }
    std::string list = builtin_list_text();
    for (const BuiltinSpec& b : builtins()) EXPECT_NE(list.find("  " + b.name + " "), std::string::npos) << b.name;
}

// docs/reference.md is generated; regenerate with
//   STRATA_UPDATE_REFERENCE=1 test_lang --gtest_filter=Builtins.ReferenceIsFresh
// or `strata doc --markdown > docs/reference.md`.
TEST(Builtins, ReferenceIsFresh) {
    std::filesystem::path path = std::filesystem::path(STRATA_SOURCE_DIR) / "docs" / "reference.md";
    std::string generated = reference_markdown();
    if (std::getenv("STRATA_UPDATE_REFERENCE")) test::write_file(path, generated);
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_TRUE(test::read_file(path) == generated)
        << "docs/reference.md is stale: run `strata doc --markdown > docs/reference.md`";
    for (const BuiltinSpec& b : builtins()) EXPECT_NE(generated.find("### `" + b.name + "`"), std::string::npos);
}
