// libFuzzer target for the .vol front end (see docs/fuzzing.md).
//
// For every input: parse it, render the diagnostics (text and JSON), parse
// it as a -D value too. For inputs that parse without errors it also checks
// the formatter's promises, trapping when one is broken: the formatted text
// parses without errors into the same structure, and formatting it again
// changes nothing. If the evaluator is part of the build, error-free scripts
// are evaluated as well (it must report, never crash).
#include <cstddef>
#include <cstdint>
#include <string>

#include "lang/parser.h"
#if __has_include("lang/evaluator.h")
#include "lang/evaluator.h"
#define STRATA_FUZZ_EVALUATE 1
#endif

using namespace strata::lang;

namespace {

// Every range the parser produces lies inside its file, in order.
void check_range(const SourceRange& r, const SourceFile& f) {
    if (r.file != &f || r.begin > r.end || r.end > f.text().size()) __builtin_trap();
}

void check_value(const Value& v, const SourceFile& f) {
    check_range(v.range, f);
    for (const ValuePtr& item : v.items) {
        if (!item) __builtin_trap();  // the tree never holds null values
        check_value(*item, f);
    }
    for (const Argument& a : v.args) {
        if (!a.value) __builtin_trap();
        check_range(a.range, f);
        check_range(a.key_range, f);
        if (a.key_range.text() != a.key) __builtin_trap();
        check_value(*a.value, f);
    }
}

void check_tree(const Script& s, const SourceFile& f) {
    for (const Statement& st : s.statements) {
        check_range(st.range, f);
        check_range(st.name_range, f);
        if (st.name_range.text() != st.name) __builtin_trap();
        if (st.kind == StatementKind::Assignment && !st.value) __builtin_trap();
        if (st.value) check_value(*st.value, f);
        for (const Argument& a : st.args) {
            if (!a.value) __builtin_trap();
            check_value(*a.value, f);
        }
        if (st.kind == StatementKind::CppFunction && (!st.cpp || st.cpp->range.text() != st.cpp->source))
            __builtin_trap();
    }
    for (const Comment& c : s.comments) {
        check_range(c.range, f);
        if (c.range.text() != c.text) __builtin_trap();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    SourceFile file("fuzz.vol", text);
    DiagnosticEngine diags;
    Script script = parse_script(file, diags);
    check_tree(script, file);
    for (const Diagnostic& d : diags.diagnostics())
        if (d.range.valid()) check_range(d.range, file);
    (void)diags.render_to_string(DiagnosticFormat::Text);
    (void)diags.render_to_string(DiagnosticFormat::Json);

    if (!diags.has_errors()) {
        std::string once = format_script(script);
        SourceFile formatted("formatted.vol", once);
        DiagnosticEngine again;
        Script reparsed = parse_script(formatted, again);
        if (again.has_errors()) __builtin_trap();                 // format produced invalid syntax
        if (!same_structure(script, reparsed)) __builtin_trap();  // format changed the meaning
        if (format_script(reparsed) != once) __builtin_trap();    // format is not idempotent
        if (reparsed.comments.size() != script.comments.size()) __builtin_trap();  // a comment was lost
#ifdef STRATA_FUZZ_EVALUATE
        DiagnosticEngine eval_diags;
        EvalOptions options;
        Program program = evaluate({&script}, options, eval_diags);
        (void)program;
        (void)eval_diags.render_to_string();
#endif
    }

    DiagnosticEngine value_diags;
    ValuePtr value = parse_value(file, value_diags);
    (void)value_diags.render_to_string();
    return 0;
}
