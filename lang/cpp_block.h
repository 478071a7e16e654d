// Top-level C++ function definitions in a .vol script (paper §2.2, §3):
//   Material* STRIPED_CHOCOLATE(Vec3f &p) { ... }
//   void HAMMER(Model *model, Vec3f position = Vec3f(0,0,0), ...) { ... }
// They are not tokenized as .vol: the signature is read with a tiny C++
// tokenizer and the body is kept as a brace-balanced block of raw text,
// skipping braces inside C++ string/char literals and comments.
#pragma once
#include <cstddef>
#include <memory>

#include "lang/ast.h"
#include "lang/source.h"

namespace strata::lang {

struct CppScan {
    enum class Status {
        NotCpp,         // the text at `begin` is not a C++ signature "type name ("
        ParamsUnclosed, // "type name (" without the matching ')'
        NoBody,         // signature without a '{' body after it
        BodyUnclosed,   // body '{' without its matching '}'
        Ok,
    };
    Status status = Status::NotCpp;
    // Filled for every status but NotCpp (params only once the list closed).
    std::unique_ptr<CppFunction> function;
    std::size_t open_paren = 0;   // offset of '(' of the parameter list
    std::size_t close_paren = 0;  // offset just after ')' (ParamsUnclosed: end of text)
    std::size_t body_open = 0;    // offset of the body's '{' (BodyUnclosed, Ok)
    std::size_t end = 0;          // offset just after the definition (Ok)
};

// Reads a C++ function definition starting at byte `begin` of `file`.
CppScan scan_cpp_function(const SourceFile& file, std::size_t begin);

// True if a C++ signature "type name (" starts at `begin` (cheap: reads only
// up to the '(').
bool looks_like_cpp_signature(const SourceFile& file, std::size_t begin);

// Offset just after the ')' or '}' matching the '(' or '{' at `open`, or npos
// if it is not closed. C++ comments and string/char literals are skipped.
std::size_t match_cpp_bracket(const std::string& text, std::size_t open);

}  // namespace strata::lang
