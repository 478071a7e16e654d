// The built-in table: every built-in function and tool of the language,
// declared once (lang/builtins.cpp). It drives argument checking in the
// evaluator, `strata doc`, and docs/reference.md.
//
// Two namespaces: values (material, volume, sphere, ...) are called inside
// expressions; operations (HAMMER, save, ...) are top-level statements. The
// same name may exist in both (DIRT is a material in the paper's §5.2 script
// and a tool in §5.3), because user names never clash with operations.
#pragma once
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "lang/description.h"

namespace strata::lang {

enum class Category { Material, Layer, Field, Volume, Substance, Tool, IO };
const char* category_name(Category c);        // "material", "layer", ...
const char* category_title(Category c);       // "Materials", "Layers", ...

enum class ParamKind {
    Required,      // must be given
    Default,       // default_text applies when not given
    Optional,      // may be left out; then absent from Node::args
    AssignedName,  // string defaulting to the name the call is assigned to (material.name)
};

// How a string-typed parameter is interpreted.
enum class StringRole {
    Plain,       // any string
    InputFile,   // resolved against script dir, -I, STRATA_PATH; bound as an absolute path
    OutputFile,  // made absolute against the working directory, not required to exist
    Choice,      // one of `choices`; a bare word is accepted (attribute = gray)
};

struct ParamSpec {
    std::string name;      // for variadic parameters the stem: "distance_field" -> distance_field_1..N
    Type type = Type::Any;
    Type element = Type::Any;  // element type when type == List
    ParamKind kind = ParamKind::Required;
    std::string default_text;  // a literal in the language's syntax (parsed by parse_value)
    std::string doc;           // one line
    StringRole role = StringRole::Plain;
    std::vector<std::string> choices;  // StringRole::Choice
    // Numeric bounds (apply to numbers and to each vec3 component).
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool min_exclusive = false;
    bool max_exclusive = false;
    // Variadic numbered parameter: accepts name_1 .. name_N, contiguous, N >= min_count.
    bool variadic = false;
    int min_count = 0;

    bool has_bounds() const {
        return min != -std::numeric_limits<double>::infinity() || max != std::numeric_limits<double>::infinity();
    }
};

struct BuiltinSpec {
    std::string name;
    Type result = Type::Any;  // Type::Nothing for operations
    Category category = Category::Field;
    std::vector<ParamSpec> params;
    std::string doc;  // one line
    bool operation = false;  // lives in the operation namespace (tools, save)

    const ParamSpec* param(std::string_view key) const;  // exact, non-variadic names only
};

// Every built-in, in documentation order (grouped by category).
const std::vector<BuiltinSpec>& builtins();
// Value namespace (material, volume, sphere, ...). Null when unknown.
const BuiltinSpec* find_builtin(std::string_view name);
// Operation namespace (HAMMER, save, ...). Null when unknown.
const BuiltinSpec* find_operation(std::string_view name);
std::vector<std::string> builtin_value_names();
std::vector<std::string> builtin_operation_names();

// The text a parameter's type is shown with: "distance_field", "list of material",
// "file", "quality | red | green | blue | gray".
std::string param_type_text(const ParamSpec& p);
// "thickness = 1.0", "(required)", "(optional)", "the assigned name".
std::string param_default_text(const ParamSpec& p);
// One parameter as it appears in a signature: "thickness: thickness = 1.0",
// "material: substance", "velocity: velocity (optional)",
// "distance_field_1 ... distance_field_N: distance_field (N >= 2)".
std::string param_signature(const ParamSpec& p);
// "interior_layer { material: substance, thickness: thickness = 1.0, velocity: velocity (optional) }"
std::string signature(const BuiltinSpec& b);

// If `key` names an instance of a variadic parameter of `b` (distance_field_3),
// returns the spec and sets *index (1-based). Null otherwise.
const ParamSpec* variadic_param(const BuiltinSpec& b, std::string_view key, int* index);

}  // namespace strata::lang
