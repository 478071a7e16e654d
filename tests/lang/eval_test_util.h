// Test helper: parse and evaluate script texts, keeping every source alive.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lang/description.h"
#include "lang/diagnostics.h"
#include "lang/evaluator.h"
#include "lang/parser.h"

namespace strata::test {

struct Evaluated {
    std::vector<std::unique_ptr<lang::SourceFile>> files;
    std::vector<lang::Script> scripts;
    lang::DiagnosticEngine diags;
    lang::EvalOptions options;
    lang::Program program;

    std::string text() const { return diags.render_to_string(); }
    const lang::DValue* global(const std::string& name) const { return program.global(name); }
    lang::NodePtr node(const std::string& name) const {
        const lang::DValue* v = global(name);
        if (!v) return nullptr;
        auto* n = std::get_if<lang::NodePtr>(&v->data);
        return n ? *n : nullptr;
    }
};

// Each pair is (path, text). Syntax errors land in the same engine.
inline std::unique_ptr<Evaluated> evaluate_texts(const std::vector<std::pair<std::string, std::string>>& sources,
                                                 lang::EvalOptions options = {},
                                                 const std::vector<std::string>& defines = {}) {
    auto e = std::make_unique<Evaluated>();
    e->options = std::move(options);
    for (auto& d : defines) {
        lang::Define def;
        if (lang::parse_define(d, def, e->diags)) e->options.defines.push_back(def);
    }
    for (auto& [path, text] : sources) e->files.push_back(std::make_unique<lang::SourceFile>(path, text));
    e->scripts.reserve(sources.size());
    for (auto& f : e->files) e->scripts.push_back(lang::parse_script(*f, e->diags));
    std::vector<const lang::Script*> ptrs;
    for (auto& s : e->scripts) ptrs.push_back(&s);
    e->program = lang::evaluate(ptrs, e->options, e->diags);
    return e;
}

inline std::unique_ptr<Evaluated> evaluate_text(const std::string& text, lang::EvalOptions options = {}) {
    return evaluate_texts({{"test.vol", text}}, std::move(options));
}

}  // namespace strata::test
