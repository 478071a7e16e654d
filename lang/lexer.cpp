#include "lang/lexer.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace strata::lang {

const char* token_kind_name(TokenKind kind) {
    switch (kind) {
    case TokenKind::Name: return "name";
    case TokenKind::Integer: return "integer";
    case TokenKind::Float: return "number";
    case TokenKind::String: return "string";
    case TokenKind::Path: return "path";
    case TokenKind::LBrace: return "'{'";
    case TokenKind::RBrace: return "'}'";
    case TokenKind::Equals: return "'='";
    case TokenKind::Punct: return "character";
    case TokenKind::Invalid: return "invalid token";
    case TokenKind::End: return "end of file";
    }
    return "token";
}

bool is_word_char(unsigned char c) {
    if (c >= 0x80) return true;  // UTF-8 in paths
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
    switch (c) {
    case '_': case '.': case '-': case '+': case '/': case '~': return true;
    default: return false;
    }
}

static bool is_digit(char c) { return c >= '0' && c <= '9'; }
static bool is_name_char(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || is_digit(c) || c == '_';
}

// Length of the valid UTF-8 sequence at text[i], or 0 if invalid (overlong
// forms, surrogates and code points above U+10FFFF are invalid, RFC 3629).
static std::size_t utf8_length(const std::string& text, std::size_t i) {
    auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    unsigned char c = byte(i);
    std::size_t n;
    unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c < 0x80) return 1;
    if (c >= 0xC2 && c <= 0xDF) n = 2;
    else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0) lo = 0xA0;
        if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0) lo = 0x90;
        if (c == 0xF4) hi = 0x8F;
    } else
        return 0;
    if (i + n > text.size()) return 0;
    if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
    for (std::size_t k = 2; k < n; ++k)
        if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
    return n;
}

std::optional<BinaryByte> find_binary_byte(const std::string& text) {
    char buf[64];
    for (std::size_t i = 0; i < text.size();) {
        unsigned char c = static_cast<unsigned char>(text[i]);
        if (c == 0) return BinaryByte{i, "it contains a NUL byte"};
        if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\v' && c != '\f') || c == 0x7F) {
            std::snprintf(buf, sizeof buf, "it contains the control character 0x%02X", c);
            return BinaryByte{i, buf};
        }
        std::size_t n = utf8_length(text, i);
        if (n == 0) {
            std::snprintf(buf, sizeof buf, "byte 0x%02X is not valid UTF-8", c);
            return BinaryByte{i, buf};
        }
        i += n;
    }
    return std::nullopt;
}

Lexer::Lexer(const SourceFile& file) : file_(file), text_(file.text()) {}

void Lexer::reset(std::size_t offset) { pos_ = std::min(offset, text_.size()); }

std::vector<Comment> Lexer::take_comments() {
    std::stable_sort(comments_.begin(), comments_.end(),
                     [](const Comment& a, const Comment& b) { return a.range.begin < b.range.begin; });
    comments_.erase(std::unique(comments_.begin(), comments_.end(),
                                [](const Comment& a, const Comment& b) { return a.range.begin == b.range.begin; }),
                    comments_.end());
    return std::move(comments_);
}

void Lexer::skip_space_and_comments(std::optional<LexError>& error) {
    const std::size_t n = text_.size();
    while (pos_ < n) {
        char c = text_[pos_];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
            ++pos_;
        } else if (c == '/' && pos_ + 1 < n && text_[pos_ + 1] == '/') {
            std::size_t e = text_.find('\n', pos_);
            if (e == std::string::npos) e = n;
            if (e > pos_ && text_[e - 1] == '\r') --e;  // keep CR out of the comment text
            comments_.push_back({range(pos_, e), text_.substr(pos_, e - pos_)});
            pos_ = e;
        } else if (c == '/' && pos_ + 1 < n && text_[pos_ + 1] == '*') {
            std::size_t e = text_.find("*/", pos_ + 2);
            if (e == std::string::npos) {
                if (!error)
                    error = LexError{range(pos_, pos_ + 2),
                                     "unterminated comment: this '/*' has no closing '*/'; add '*/' where the comment ends"};
                pos_ = n;
                return;
            }
            e += 2;
            comments_.push_back({range(pos_, e), text_.substr(pos_, e - pos_)});
            pos_ = e;
        } else {
            return;
        }
    }
}

Token Lexer::next() {
    std::optional<LexError> comment_error;
    skip_space_and_comments(comment_error);
    Token t;
    if (pos_ >= text_.size()) {
        t.kind = TokenKind::End;
        t.range = range(text_.size(), text_.size());
        t.error = std::move(comment_error);
        return t;
    }
    char c = text_[pos_];
    std::size_t b = pos_;
    if (c == '"') return lex_string();
    if (c == '{' || c == '}' || c == '=') {
        ++pos_;
        t.kind = c == '{' ? TokenKind::LBrace : c == '}' ? TokenKind::RBrace : TokenKind::Equals;
        t.range = range(b, pos_);
        t.text = std::string(1, c);
        return t;
    }
    if (is_word_char(static_cast<unsigned char>(c))) return lex_word();
    ++pos_;
    t.kind = TokenKind::Punct;
    t.range = range(b, pos_);
    t.text = std::string(1, c);
    return t;
}

Token Lexer::lex_string() {
    const std::size_t n = text_.size();
    std::size_t b = pos_++;
    Token t;
    t.kind = TokenKind::String;
    std::optional<LexError> escape_error;
    while (true) {
        if (pos_ >= n || text_[pos_] == '\n' || text_[pos_] == '\r') {
            std::size_t e = pos_;
            t.kind = TokenKind::Invalid;
            t.range = range(b, e);
            t.text = text_.substr(b, e - b);
            t.error = LexError{range(b, e), "unterminated string: add a closing '\"' before the end of the line"};
            return t;
        }
        char c = text_[pos_];
        if (c == '"') {
            ++pos_;
            break;
        }
        if (c == '\\') {
            char d = pos_ + 1 < n ? text_[pos_ + 1] : '\0';
            switch (d) {
            case '\\': t.text += '\\'; break;
            case '"': t.text += '"'; break;
            case 'n': t.text += '\n'; break;
            case 't': t.text += '\t'; break;
            case 'r': t.text += '\r'; break;
            case '\n': case '\r': case '\0':
                ++pos_;  // the backslash; the next round reports the unterminated string
                continue;
            default:
                if (!escape_error) {
                    std::size_t len = utf8_length(text_, pos_ + 1);
                    std::string seq(1, '\\');
                    seq += text_.substr(pos_ + 1, len ? len : 1);
                    escape_error = LexError{range(pos_, pos_ + 1 + (len ? len : 1)),
                                            "unknown escape sequence '" + seq +
                                                "' in string; the escapes are \\\\ \\\" \\n \\t \\r (write \\\\ for a backslash)"};
                }
                break;
            }
            pos_ += 2;
            continue;
        }
        t.text += c;
        ++pos_;
    }
    t.range = range(b, pos_);
    if (escape_error) {
        t.kind = TokenKind::Invalid;
        t.error = std::move(escape_error);
    }
    return t;
}

// Why `w` (made only of digits . e E + -) is not a number, or "" if it is one.
static std::string number_problem(const std::string& w) {
    std::size_t i = 0;
    if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
    if (i < w.size() && (w[i] == '+' || w[i] == '-')) return "more than one sign";
    std::size_t mantissa_digits = 0;
    while (i < w.size() && is_digit(w[i])) ++i, ++mantissa_digits;
    if (i < w.size() && w[i] == '.') {
        ++i;
        while (i < w.size() && is_digit(w[i])) ++i, ++mantissa_digits;
    }
    if (mantissa_digits == 0) return "it has no digits";
    if (i < w.size() && (w[i] == 'e' || w[i] == 'E')) {
        ++i;
        if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
        std::size_t exp_digits = 0;
        while (i < w.size() && is_digit(w[i])) ++i, ++exp_digits;
        if (exp_digits == 0) return "the exponent has no digits";
        if (i < w.size() && w[i] == '.') return "the exponent must be a whole number";
    }
    if (i == w.size()) return "";
    if (w[i] == '.') return "more than one decimal point";
    if (w[i] == 'e' || w[i] == 'E') return "more than one exponent";
    return "a sign in the middle";
}

Token Lexer::lex_word() {
    const std::size_t n = text_.size();
    std::size_t b = pos_;
    while (pos_ < n && is_word_char(static_cast<unsigned char>(text_[pos_]))) {
        // A comment starts here: the word ends (so "a.obj// note" works).
        if (text_[pos_] == '/' && pos_ + 1 < n && (text_[pos_ + 1] == '/' || text_[pos_ + 1] == '*') && pos_ > b) break;
        ++pos_;
    }
    Token t;
    t.range = range(b, pos_);
    t.text = text_.substr(b, pos_ - b);
    const std::string& w = t.text;

    bool numberish = std::all_of(w.begin(), w.end(), [](char c) {
        return is_digit(c) || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
    });
    bool number_start = is_digit(w[0]) || w[0] == '+' || w[0] == '-' ||
                        (w[0] == '.' && w.size() > 1 && is_digit(w[1]));
    if (numberish && number_start) {
        std::string problem = number_problem(w);
        if (!problem.empty()) {
            t.kind = TokenKind::Invalid;
            t.error = LexError{t.range, "invalid number '" + w + "' (" + problem +
                                            "); numbers look like 42, -0.5, .5 or 1e-3"};
            return t;
        }
        std::size_t s = w[0] == '+' ? 1 : 0;
        bool is_float = w.find_first_of(".eE") != std::string::npos;
        const char* first = w.data() + s;
        const char* last = w.data() + w.size();
        if (!is_float) {
            long long v = 0;
            auto r = std::from_chars(first, last, v);
            if (r.ec == std::errc() && r.ptr == last) {
                t.kind = TokenKind::Integer;
                t.integer = v;
                t.number = static_cast<double>(v);
                return t;
            }
            t.kind = TokenKind::Invalid;
            t.error = LexError{t.range, "integer '" + w + "' is too large; integers must lie between "
                                                          "-9223372036854775808 and 9223372036854775807"};
            return t;
        }
        double v = 0;
        auto r = std::from_chars(first, last, v);
        if (r.ec == std::errc::result_out_of_range && r.ptr == last) {
            // from_chars leaves v unset when out of range: underflow to a tiny
            // or zero value is fine, overflow is not.
            v = std::strtod(std::string(first, last).c_str(), nullptr);
            if (std::isfinite(v)) r.ec = std::errc();
        }
        if (r.ec == std::errc() && r.ptr == last && std::isfinite(v)) {
            t.kind = TokenKind::Float;
            t.number = v;
            return t;
        }
        t.kind = TokenKind::Invalid;
        t.error = LexError{t.range, "number '" + w + "' is too large for a floating-point value"};
        return t;
    }
    if (std::all_of(w.begin(), w.end(), is_name_char)) {
        t.kind = TokenKind::Name;
        return t;
    }
    if (w.find_first_of("./") != std::string::npos) {
        t.kind = TokenKind::Path;
        return t;
    }
    t.kind = TokenKind::Invalid;
    t.error = LexError{t.range, "'" + w + "' is not a valid name, number or path (names use letters, digits and '_'); "
                                          "put it in quotes if it is a string"};
    return t;
}

}  // namespace strata::lang
