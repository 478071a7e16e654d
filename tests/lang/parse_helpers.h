// Helpers for the lang tests: parse a text and keep its SourceFile alive.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lang/parser.h"

namespace strata::test {

struct Parsed {
    std::unique_ptr<lang::SourceFile> file;
    lang::DiagnosticEngine diags;
    lang::Script script;

    std::string errors() const { return diags.render_to_string(); }
};

inline std::unique_ptr<Parsed> parse_text(const std::string& text, const std::string& path = "t.vol") {
    auto p = std::make_unique<Parsed>();
    p->file = std::make_unique<lang::SourceFile>(path, text);
    p->script = lang::parse_script(*p->file, p->diags);
    return p;
}

// The paper's scripts (shared/spec/paper-scripts.vol), or "" if absent.
inline std::filesystem::path paper_scripts() {
    std::filesystem::path p = std::filesystem::path(STRATA_SHARED_DIR) / "spec" / "paper-scripts.vol";
    return std::filesystem::exists(p) ? p : std::filesystem::path();
}

#define STRATA_SKIP_WITHOUT_PAPER(var)                                                                \
    auto var = ::strata::test::paper_scripts();                                                       \
    if (var.empty())                                                                                  \
    GTEST_SKIP() << "paper-scripts.vol not found in " << STRATA_SHARED_DIR                            \
                 << "/spec; put shared/ beside the repo to run this test"

}  // namespace strata::test
