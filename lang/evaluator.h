// The evaluator: scripts (ASTs) -> a typed description (lang::Program).
//
// Several scripts are evaluated in order in one environment (a base model,
// then a logged session). Names are resolved lazily, so a value may be used
// before the line that defines it (the paper uses CHOCOLATE before defining it);
// cyclic definitions are reported. Calls are checked against the built-in table
// (lang/builtins.h) or against the script's C++ function signatures.
//
// How bound values look in the description (DValue), for the binding layer:
//  * DValue::type is the PARAMETER's type after coercion: `thickness = 0.1` is
//    {Thickness, double}; `thickness = fill` is {Thickness, monostate};
//    `material = nothing` is {Substance, monostate}; `velocity = 2` is
//    {Velocity, double}; `color = {1 0 0}` is {Vec3, array}.
//  * Node-valued types hold a NodePtr (material, stripes, sphere, volume, ...).
//  * A script C++ function used by name holds a CppFunctionRef
//    (`velocity = BUMPY` is {Velocity, CppFunctionRef}); called with arguments,
//    `F { k = v }` it is a Node whose `builtin` is the C++ function's name
//    (find_builtin() returns null for it; see Program::cpp_functions).
//  * Lists are DList; `layers` is {Layers, DList of {Layer, NodePtr}}.
//  * Input files are {String, absolute resolved path}; output files absolute.
//  * Defaults have an invalid range (no source location); explicit values
//    have the range where they are written.
//  * A C++ parameter left out of a call is bound to {Any, std::string C++
//    default text}, unevaluated ("Vec3f(0,0,0)", "NULL", "1.0").
//  * Per-layer velocities are desugared (lang/desugar.h) unless
//    EvalOptions::desugar is false: layers in the Program carry no velocity.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "lang/ast.h"
#include "lang/description.h"
#include "lang/diagnostics.h"

namespace strata::lang {

// -D NAME=VALUE: a typed literal (or a name) that replaces the script's own
// assignment of NAME.
struct Define {
    std::string name;
    std::shared_ptr<SourceFile> file;  // holds VALUE; path "-D NAME"
    std::shared_ptr<Value> value;      // parsed VALUE
};

// Parses "NAME=VALUE" (VALUE with parse_value). Reports to diags and returns
// false on a malformed argument.
bool parse_define(const std::string& argument, Define& out, DiagnosticEngine& diags);

struct EvalOptions {
    std::vector<Define> defines;
    // Where relative file names are looked for after the naming script's own
    // directory: -I DIRs then STRATA_PATH (see lang/paths.h search_path()).
    std::vector<std::string> search_dirs;
    bool desugar = true;  // rewrite per-layer velocities (§2.4)
};

// The scripts (and the option's -D sources) must outlive the Program: its
// ranges point into them.
Program evaluate(const std::vector<const Script*>& scripts, const EvalOptions& options, DiagnosticEngine& diags);

// Evaluates every default of the built-in table and reports any that does not
// parse or type-check (the built-in table's test runs it).
void check_builtin_defaults(DiagnosticEngine& diags);

}  // namespace strata::lang
