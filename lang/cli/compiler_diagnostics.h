// Compiler output -> script diagnostics. The generated translation unit puts
// every C++ block under #line and pads it to its column, so the compiler's
// `file:line:col: error: msg` lines already name .vol positions; this turns
// them into DiagnosticEngine errors with carets on the script source, keeps
// a few notes, and drops the noise ("In function ...", long template
// backtraces, "N errors generated", linker chatter).
//
//   candy.vol:34:7: error: 'WHITE' was not declared in this scope
//     if (p.y() < WHITE) return Lookup("WHITE_CHOCOLATE");
//                 ^~~~~
#pragma once
#include <map>
#include <string>
#include <vector>

#include "lang/diagnostics.h"

namespace strata::cli {

struct CompilerMessage {
    std::string file;
    int line = 0, column = 0;  // column 0: none given (linker)
    std::string severity;      // "error", "fatal error", "warning", "note", "context" (required from ...)
    std::string text;
};

// The located lines of a compiler's output, in order; other lines are skipped.
// Linker errors ("undefined reference") come as severity "error" with the
// function named in the preceding "in function" line as `file` = "" and
// text prefixed by nothing; see report_compiler_output.
std::vector<CompilerMessage> parse_compiler_output(const std::string& output);

struct CompilerSources {
    std::map<std::string, const lang::SourceFile*> files;  // path as written in #line -> script
    std::map<std::string, lang::SourceRange> functions;    // C++ function name -> its name in the script
};

// Reports the errors of `output` (with up to two notes each) to diags.
// Returns the number of errors reported; when the compiler failed but nothing
// could be located, reports one error quoting the output.
int report_compiler_output(const std::string& output, const CompilerSources& sources, lang::DiagnosticEngine& diags);

}  // namespace strata::cli
