// Hand-written recursive-descent parser for .vol scripts (grammar/vol.ebnf).
// Recovers after an error (skips to the next top-level statement or the
// closing brace) so one run reports several mistakes.
#pragma once
#include "lang/ast.h"
#include "lang/diagnostics.h"

namespace strata::lang {

// Parses a whole script. Always returns a Script (possibly partial); errors go
// to diags.
Script parse_script(const SourceFile& file, DiagnosticEngine& diags);

// Parses one value (used for -D NAME=VALUE). Returns null on error.
ValuePtr parse_value(const SourceFile& file, DiagnosticEngine& diags);

// Canonical formatting (strata fmt). parse(format(x)) == parse(x) structurally.
std::string format_script(const Script& script);

// Structural equality of two ASTs, ignoring source ranges and comments
// (used by the fmt round-trip test and `strata fmt --check`).
bool same_structure(const Script& a, const Script& b);

}  // namespace strata::lang
