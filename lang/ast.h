// The abstract syntax tree of a .vol script (grammar/vol.ebnf).
// Every node keeps its SourceRange. The AST is syntax only: no types, no
// resolution (that is the evaluator's job), no geometry.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "lang/source.h"

namespace strata::lang {

struct Value;
using ValuePtr = std::unique_ptr<Value>;

enum class ValueKind {
    Integer,  // 42, -3          (integer, text)
    Float,    // 0.10, -1e-3     (number, text)
    String,   // "quoted"        (text = contents, unescaped)
    Path,     // candy.obj, ../data/x.ply   (text)
    Name,     // CHOCOLATE, 2D_EXTRUDE      (text)
    Fill,     // keyword fill
    Nothing,  // keyword nothing
    List,     // { v v v }       (items)
    Call,     // name { key = value ... }  (text = callee name, args)
};

// key = value, inside a call or an operation.
struct Argument {
    std::string key;
    SourceRange key_range;
    ValuePtr value;
    SourceRange range;  // key through value
};

struct Value {
    ValueKind kind = ValueKind::Name;
    SourceRange range;
    long long integer = 0;    // Integer
    double number = 0.0;      // Float (and Integer, converted)
    std::string text;         // spelling / string contents / name / path / callee
    SourceRange name_range;   // Call: the callee name
    std::vector<ValuePtr> items;  // List
    std::vector<Argument> args;   // Call
};

// A C++ function definition at top level, kept as a brace-balanced block.
struct CppParam {
    std::string type;          // "Vec3f &", "float", "List<Material*> *"
    std::string name;          // "p"
    std::string default_text;  // "Vec3f(0,0,0)" or "" when none
    SourceRange range;
};

struct CppFunction {
    std::string return_type;   // "Material*", "float", "void"
    std::string name;
    SourceRange name_range;
    std::vector<CppParam> params;
    std::string source;        // whole definition text, signature through final '}'
    SourceRange range;         // same span as source
    SourceRange body_range;    // '{' through matching '}'
};

enum class StatementKind { Assignment, Operation, CppFunction };

struct Statement {
    StatementKind kind = StatementKind::Assignment;
    SourceRange range;
    std::string name;          // assigned name, operation (tool) name, or C++ function name
    SourceRange name_range;
    ValuePtr value;                       // Assignment
    std::vector<Argument> args;           // Operation
    std::unique_ptr<CppFunction> cpp;     // CppFunction
};

// Comments are kept beside the tree (not in it) so `strata fmt` can keep them.
struct Comment {
    SourceRange range;
    std::string text;  // including the // or /* */ markers
};

struct Script {
    const SourceFile* file = nullptr;
    std::vector<Statement> statements;
    std::vector<Comment> comments;  // in source order; comments inside C++ functions stay in their source
};

}  // namespace strata::lang
