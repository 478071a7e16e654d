// What the evaluator knows of a C++ function defined in a script: its role
// (procedural substance, scalar function, tool) and its parameters mapped to
// language types, read from the signature alone (the body is never parsed).
#pragma once
#include <string>
#include <vector>

#include "lang/ast.h"
#include "lang/description.h"

namespace strata::lang {

enum class CppKind {
    Substance,  // Material* F(Vec3f &p, ...)      -- usable as a substance
    Scalar,     // float F(Vec3f &p, ...)          -- a distance field or velocity
    Tool,       // void F(Model *model, ...)       -- an operation
    Other,      // anything else (helpers such as CLINGING); only a `function`
};

struct CppParamInfo {
    std::string name;
    Type type = Type::Any;     // mapped from the C++ type (Any when unknown)
    Type element = Type::Any;  // for List<...>
    std::string default_text;  // C++ text, "" when none
    SourceRange range;
};

struct CppSignature {
    CppKind kind = CppKind::Other;
    CppFunctionRef ref;
    std::string text;  // "void HAMMER(Model *model, Vec3f position = Vec3f(0,0,0))"
    // Parameters bound by key in a call. For Substance and Scalar functions the
    // leading point parameter is implicit and left out.
    std::vector<CppParamInfo> params;
};

CppSignature analyze_cpp_function(const CppFunction& f);
// Maps a C++ parameter type ("Vec3f &", "List<Material*> *") to a language type.
Type cpp_type(const std::string& cpp, Type* element);
// The bound value of a parameter left out of a call: {Any, its C++ default text}.
DValue cpp_default_value(const CppParamInfo& p);

}  // namespace strata::lang
