// Tokens of the .vol language (grammar/vol.ebnf, "Lexical structure").
// The lexer is pull-based and restartable (reset) because top-level C++
// function definitions are not tokenized: the parser hands their raw text to
// scan_cpp_function (lang/cpp_block.h) and resumes lexing after the block.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "lang/ast.h"
#include "lang/source.h"

namespace strata::lang {

enum class TokenKind {
    Name,     // CHOCOLATE, 2D_EXTRUDE, fill, nothing (keywords are names here)
    Integer,  // 42, -3, +7
    Float,    // 0.10, -1e-3, .5, 1.
    String,   // "quoted" (text = unescaped contents)
    Path,     // candy.obj, ../data/x.ply, /abs/x.off
    LBrace,   // {
    RBrace,   // }
    Equals,   // =
    Punct,    // any other single character: ( ) , ; * & < > ...
    Invalid,  // a malformed word, number or string; carries an error
    End,      // end of input
};

const char* token_kind_name(TokenKind kind);

// A lexical error, reported by the parser when the token is consumed (not when
// it is merely looked ahead at), so look-ahead past a C++ signature is silent.
struct LexError {
    SourceRange range;
    std::string message;
};

struct Token {
    TokenKind kind = TokenKind::End;
    SourceRange range;
    std::string text;         // spelling; for String the unescaped contents
    long long integer = 0;    // Integer
    double number = 0.0;      // Integer and Float
    std::optional<LexError> error;  // Invalid tokens and unterminated comments
};

class Lexer {
public:
    explicit Lexer(const SourceFile& file);

    // Next token; skips whitespace and collects comments.
    Token next();
    // Continue lexing at `offset` (after a C++ block).
    void reset(std::size_t offset);
    std::size_t offset() const { return pos_; }

    // Every comment seen so far, in source order, without duplicates.
    std::vector<Comment> take_comments();

private:
    void skip_space_and_comments(std::optional<LexError>& error);
    Token lex_string();
    Token lex_word();
    SourceRange range(std::size_t b, std::size_t e) const { return {&file_, b, e}; }

    const SourceFile& file_;
    const std::string& text_;
    std::size_t pos_ = 0;
    std::vector<Comment> comments_;
};

// First byte that makes `text` not a text file (NUL, other C0 control
// characters except tab/newline/CR/VT/FF, invalid UTF-8), with the reason.
struct BinaryByte {
    std::size_t offset;
    std::string reason;
};
std::optional<BinaryByte> find_binary_byte(const std::string& text);

// Characters that may appear in a bare word (name, number or path).
bool is_word_char(unsigned char c);

}  // namespace strata::lang
