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

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    SourceFile file("fuzz.vol", text);
    DiagnosticEngine diags;
    Script script = parse_script(file, diags);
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
