// Recursive-descent parser for .vol scripts (grammar/vol.ebnf).
//
// Error recovery: after an error the parser skips silently to a plausible
// restart point (the next "NAME =" / "NAME {" at top level, the next
// "key =" or '}' inside a block), so one mistake gives one error.
//
// A missing '}' is the one mistake plain recovery handles badly: the block
// swallows everything after it and the error can only be noticed at the end of
// the file. So when a pass ends with an open '{', the parser looks at the
// indentation for the block that most likely lacks its '}' (its body is
// indented, and a later line inside it is indented no deeper than the line of
// its '{'), and parses again with a virtual '}' before that line. A re-parse is
// kept only if it reports no more errors than the pass before it, and only
// files that already have the error are re-parsed, so correct scripts are
// never affected by the heuristic.
#include "lang/parser.h"

#include <algorithm>
#include <deque>
#include <memory>
#include <optional>

#include "lang/cpp_block.h"
#include "lang/lexer.h"

namespace strata::lang {
namespace {

constexpr int kMaxDepth = 200;       // nesting limit for { }, keeps recursion bounded
constexpr int kMaxReparses = 8;      // virtual '}' insertions per file
constexpr std::size_t kNoClose = static_cast<std::size_t>(-1);

const char* const kValueForms = "a number, name, \"string\", path, fill, nothing, { list } or call { ... }";

// A '}' the parser pretends to see before `offset`, closing every block
// opened at or after `brace` (the '{' judged unclosed).
struct ClosePoint {
    std::size_t offset;
    std::size_t brace;
};

struct BraceRecord {
    std::size_t open;
    std::size_t close = kNoClose;
};

std::string describe(const Token& t) {
    switch (t.kind) {
    case TokenKind::End: return "the end of the file";
    case TokenKind::String: {
        std::string s = "the string ";
        return s.append(t.range.text());
    }
    default: {
        std::string s = "'";
        return s.append(t.range.text()) + "'";
    }
    }
}

bool is_value_start(TokenKind k) {
    switch (k) {
    case TokenKind::Name: case TokenKind::Integer: case TokenKind::Float: case TokenKind::String:
    case TokenKind::Path: case TokenKind::LBrace: case TokenKind::Invalid:
        return true;
    default:
        return false;
    }
}

bool is_keyword(const std::string& s) { return s == "fill" || s == "nothing"; }

class Parser {
public:
    Parser(const SourceFile& file, DiagnosticEngine& diags, std::vector<ClosePoint> close_points)
        : file_(file), diags_(diags), lex_(file), close_points_(std::move(close_points)) {}

    Script parse_script();
    ValuePtr parse_single_value();
    // After parse_script: where a virtual '}' would most likely fix an open
    // '{' at the end of the file, if anywhere.
    std::optional<ClosePoint> suggest_close_point() const;

private:
    // --- tokens
    void advance();
    const Token& peek(std::size_t k = 0);
    void restart_at(std::size_t offset);
    SourceRange end_of_text() const;
    SourceRange at(const Token& t) const { return t.kind == TokenKind::End ? end_of_text() : t.range; }

    // --- statements
    void parse_statement(Script& script);
    void parse_assignment(Script& script);
    void parse_operation(Script& script);
    bool try_cpp_function(Script& script);
    void recover_top_level();
    std::optional<std::size_t> find_resume_line(std::size_t after) const;

    // --- blocks and values
    std::size_t parse_args(std::vector<Argument>& args);
    void parse_argument(std::vector<Argument>& args);
    void recover_in_block();
    void skip_group();
    ValuePtr parse_value();
    ValuePtr parse_list();
    void missing_value(const Token& key);

    // --- braces
    bool enter_brace();
    void leave_brace(std::size_t close);
    bool virtually_closed(std::size_t open);
    void report_unclosed_at_end();
    int indent_of_line(int line) const;
    int raw_indent(int line) const;
    std::size_t line_start(int line) const;

    const SourceFile& file_;
    DiagnosticEngine& diags_;
    Lexer lex_;
    Token cur_;
    std::deque<Token> ahead_;
    std::size_t prev_end_ = 0;
    bool end_had_error_ = false;

    std::vector<ClosePoint> close_points_;
    std::vector<bool> close_point_reported_;
    std::vector<BraceRecord> braces_;     // of the current top-level statement
    std::vector<std::size_t> open_;       // indices into braces_ of open '{'
    bool unclosed_reported_ = false;
    bool ended_unclosed_ = false;
    std::vector<Comment> final_comments_;
};

// ---------------------------------------------------------------- tokens

void Parser::advance() {
    prev_end_ = cur_.range.end;
    if (!ahead_.empty()) {
        cur_ = std::move(ahead_.front());
        ahead_.pop_front();
    } else {
        cur_ = lex_.next();
    }
    if (cur_.error) {
        diags_.error(cur_.error->range, cur_.error->message);
        if (cur_.kind == TokenKind::End) end_had_error_ = true;
    }
}

const Token& Parser::peek(std::size_t k) {
    while (ahead_.size() <= k) ahead_.push_back(lex_.next());
    return ahead_[k];
}

void Parser::restart_at(std::size_t offset) {
    ahead_.clear();
    lex_.reset(offset);
    cur_.range.end = offset;
    advance();
}

// An empty range just after the last non-blank character: "the end of the
// file" located where the user sees it, not on an empty last line.
SourceRange Parser::end_of_text() const {
    const std::string& t = file_.text();
    std::size_t e = t.size();
    while (e > 0 && (t[e - 1] == ' ' || t[e - 1] == '\t' || t[e - 1] == '\n' || t[e - 1] == '\r' ||
                     t[e - 1] == '\v' || t[e - 1] == '\f'))
        --e;
    return {&file_, e, e};
}

// ---------------------------------------------------------------- script

Script Parser::parse_script() {
    Script script;
    script.file = &file_;
    close_point_reported_.assign(close_points_.size(), false);
    if (auto bad = find_binary_byte(file_.text())) {
        diags_.error({&file_, bad->offset, bad->offset + 1},
                     "file is not a text file (" + bad->reason + "); a .vol script must be UTF-8 text");
        return script;
    }
    cur_.range = {&file_, 0, 0};
    advance();
    while (cur_.kind != TokenKind::End) parse_statement(script);

    // Comments inside C++ blocks belong to the verbatim C++ source.
    final_comments_ = lex_.take_comments();
    // Both lists are in source order: one sweep.
    std::vector<SourceRange> cpp;
    for (const Statement& s : script.statements)
        if (s.kind == StatementKind::CppFunction) cpp.push_back(s.range);
    std::size_t k = 0;
    for (const Comment& c : final_comments_) {
        while (k < cpp.size() && cpp[k].end <= c.range.begin) ++k;
        bool inside = k < cpp.size() && c.range.begin >= cpp[k].begin && c.range.end <= cpp[k].end;
        if (!inside) script.comments.push_back(c);
    }
    return script;
}

void Parser::parse_statement(Script& script) {
    braces_.clear();
    open_.clear();
    switch (cur_.kind) {
    case TokenKind::Name: {
        TokenKind next = peek().kind;
        if (next == TokenKind::Equals) return parse_assignment(script);
        if (next == TokenKind::LBrace) return parse_operation(script);
        if (try_cpp_function(script)) return;
        std::string n = cur_.text;
        diags_.error(at(peek()), "expected '=' or '{' after '" + n + "': write '" + n + " = value' to define a value or '" +
                                     n + " { key = value ... }' to run an operation");
        advance();
        return recover_top_level();
    }
    case TokenKind::RBrace:
        diags_.error(cur_.range, "unexpected '}': there is no open '{' for it to close; remove it");
        return advance();
    case TokenKind::Invalid:
        advance();  // its error is already reported
        return recover_top_level();
    case TokenKind::Equals:
        diags_.error(cur_.range, "expected a name before '=': write 'NAME = value'");
        advance();
        return recover_top_level();
    default:
        diags_.error(cur_.range, "expected a definition 'NAME = value' or an operation 'NAME { ... }', found " +
                                     describe(cur_));
        advance();
        return recover_top_level();
    }
}

// Skips to the next plausible statement start: "NAME =", "NAME {", or a C++
// signature at the start of a line. Skipped tokens get no errors of their own.
void Parser::recover_top_level() {
    while (cur_.kind != TokenKind::End) {
        if (cur_.kind == TokenKind::Name) {
            TokenKind next = peek().kind;
            if (next == TokenKind::Equals || next == TokenKind::LBrace) return;
            if (cur_.range.column() == 1 && looks_like_cpp_signature(file_, cur_.range.begin))
                return;
        }
        if (cur_.kind == TokenKind::LBrace) {
            skip_group();
            continue;
        }
        advance();
    }
}

void Parser::parse_assignment(Script& script) {
    Token name = cur_;
    advance();  // name
    Token eq = cur_;
    advance();  // '='
    bool keyword = is_keyword(name.text);
    if (keyword)
        diags_.error(name.range, "'" + name.text + "' is a keyword and cannot be defined; choose another name");
    if (!is_value_start(cur_.kind)) {
        missing_value(name);
        if (cur_.kind == TokenKind::RBrace) advance();  // "A = }": one error, not two
        else recover_top_level();
        return;
    }
    ValuePtr v = parse_value();
    if (!v || keyword) return;
    Statement st;
    st.kind = StatementKind::Assignment;
    st.name = name.text;
    st.name_range = name.range;
    st.range = SourceRange::join(name.range, v->range);
    st.value = std::move(v);
    script.statements.push_back(std::move(st));
}

void Parser::parse_operation(Script& script) {
    Statement st;
    st.kind = StatementKind::Operation;
    st.name = cur_.text;
    st.name_range = cur_.range;
    advance();  // name; cur_ is '{'
    std::size_t end = parse_args(st.args);
    st.range = {&file_, st.name_range.begin, end};
    script.statements.push_back(std::move(st));
}

// A line after `after` that starts in column 1 with something that begins a
// top-level statement; used to resume after an unclosed C++ block.
std::optional<std::size_t> Parser::find_resume_line(std::size_t after) const {
    int first = file_.line_of(after) + 1;
    for (int line = first; line <= file_.line_count(); ++line) {
        std::string_view lt = file_.line_text(line);
        if (lt.empty() || !is_word_char(static_cast<unsigned char>(lt[0])) || lt[0] == '/') continue;
        std::size_t off = line_start(line);
        Lexer probe(file_);
        probe.reset(off);
        Token a = probe.next();
        Token b = probe.next();
        if (a.kind != TokenKind::Name) continue;
        if (b.kind == TokenKind::Equals || b.kind == TokenKind::LBrace) return off;
        if (looks_like_cpp_signature(file_, off)) return off;
    }
    return std::nullopt;
}

bool Parser::try_cpp_function(Script& script) {
    TokenKind next = peek().kind;
    if (next != TokenKind::Name && next != TokenKind::Punct) return false;
    CppScan scan = scan_cpp_function(file_, cur_.range.begin);
    using S = CppScan::Status;
    if (scan.status == S::NotCpp) return false;
    CppFunction& fn = *scan.function;
    switch (scan.status) {
    case S::Ok: {
        Statement st;
        st.kind = StatementKind::CppFunction;
        st.name = fn.name;
        st.name_range = fn.name_range;
        st.range = fn.range;
        st.cpp = std::move(scan.function);
        script.statements.push_back(std::move(st));
        restart_at(scan.end);
        return true;
    }
    case S::NoBody: {
        Diagnostic& d = diags_.error(fn.name_range, "C++ function '" + fn.name +
                                                        "' has no body: a script must define it, as in '" +
                                                        fn.return_type + " " + fn.name + "(...) { ... }'");
        (void)d;
        restart_at(scan.close_paren);
        if (cur_.kind == TokenKind::Punct && cur_.text == ";") advance();
        return true;
    }
    case S::ParamsUnclosed:
    case S::BodyUnclosed: {
        bool params = scan.status == S::ParamsUnclosed;
        std::size_t open = params ? scan.open_paren : scan.body_open;
        Diagnostic& d = diags_.error(
            fn.name_range, params ? "the parameter list of C++ function '" + fn.name + "' is not closed: add the missing ')'"
                                  : "the body of C++ function '" + fn.name +
                                        "' is not closed: its '{' has no matching '}'; add the missing '}'");
        d.notes.push_back({{&file_, open, open + 1}, params ? "the parameter list opens here" : "the body opens here"});
        std::optional<std::size_t> resume = find_resume_line(open);
        if (resume) {
            d.notes.push_back({{&file_, *resume, *resume}, "parsing resumes at this line; is the '" +
                                                               std::string(params ? ")" : "}") + "' missing before it?"});
            restart_at(*resume);
        } else {
            d.notes.push_back({end_of_text(), "the file ends here"});
            restart_at(file_.text().size());
        }
        return true;
    }
    default:
        return false;
    }
}

// ---------------------------------------------------------------- blocks

bool Parser::enter_brace() {
    if (static_cast<int>(open_.size()) >= kMaxDepth) {
        diags_.error(cur_.range, "blocks are nested too deeply (more than " + std::to_string(kMaxDepth) +
                                     " levels of '{')");
        skip_group();
        return false;
    }
    braces_.push_back({cur_.range.begin});
    open_.push_back(braces_.size() - 1);
    advance();
    return true;
}

void Parser::leave_brace(std::size_t close) {
    if (open_.empty()) return;
    braces_[open_.back()].close = close;
    open_.pop_back();
}

bool Parser::virtually_closed(std::size_t open) {
    for (std::size_t i = 0; i < close_points_.size(); ++i) {
        const ClosePoint& cp = close_points_[i];
        if (open >= cp.brace && open < cp.offset && cur_.range.begin >= cp.offset) {
            if (open == cp.brace && !close_point_reported_[i]) {
                close_point_reported_[i] = true;
                Diagnostic& d = diags_.error({&file_, cp.brace, cp.brace + 1},
                                             "this '{' is never closed; add the matching '}'");
                d.notes.push_back({{&file_, cp.offset, cp.offset},
                                   "the '}' is probably missing before this line (it is indented no deeper than "
                                   "the line of the '{')"});
            }
            return true;
        }
    }
    return false;
}

// Parses "{ key = value ... }" with cur_ at '{'. Returns the end offset.
std::size_t Parser::parse_args(std::vector<Argument>& args) {
    std::size_t open = cur_.range.begin;
    if (!enter_brace()) return prev_end_;
    bool complained = false;  // one "expected a key" per block
    while (true) {
        if (virtually_closed(open)) {
            leave_brace(prev_end_);
            return prev_end_;
        }
        switch (cur_.kind) {
        case TokenKind::RBrace: {
            std::size_t end = cur_.range.end;
            leave_brace(cur_.range.begin);
            advance();
            return end;
        }
        case TokenKind::End:
            report_unclosed_at_end();
            return prev_end_;
        case TokenKind::Name:
            parse_argument(args);
            break;
        case TokenKind::Invalid:
            advance();
            break;
        default:
            if (!complained) {
                diags_.error(at(cur_), "expected 'key = value' or '}', found " + describe(cur_));
                complained = true;
            }
            advance();
            recover_in_block();
            break;
        }
    }
}

void Parser::missing_value(const Token& key) {
    diags_.error(at(cur_), "expected a value after '" + key.text + " =', found " + describe(cur_) + "; write " +
                               kValueForms);
}

void Parser::parse_argument(std::vector<Argument>& args) {
    Token key = cur_;
    auto add = [&](ValuePtr v) {
        if (!v) return;
        Argument a;
        a.key = key.text;
        a.key_range = key.range;
        a.range = SourceRange::join(key.range, v->range);
        a.value = std::move(v);
        args.push_back(std::move(a));
    };
    if (peek().kind == TokenKind::Equals) {
        advance();
        advance();
        if (!is_value_start(cur_.kind)) {
            missing_value(key);
            if (cur_.kind != TokenKind::RBrace && cur_.kind != TokenKind::End) {
                advance();
                recover_in_block();
            }
            return;
        }
        return add(parse_value());
    }
    // No '=' after the key.
    const Token& next = peek();
    if (next.kind == TokenKind::LBrace) {
        // "interior_layer { material = ... }" where a key was expected is a
        // call missing its key; "layers { a b }" is a key missing its '='.
        const Token& inside = peek(1);
        bool call_body = inside.kind == TokenKind::RBrace ||
                         (inside.kind == TokenKind::Name && peek(2).kind == TokenKind::Equals);
        if (call_body) {
            diags_.error(key.range, "expected 'key = value', found a call of '" + key.text + "'; write 'key = " +
                                        key.text + " { ... }'");
            parse_value();  // the call, dropped
            return;
        }
        diags_.error(next.range, "expected '=' after key '" + key.text + "'");
        advance();
        return add(parse_value());
    }
    if (is_value_start(next.kind) && !(next.kind == TokenKind::Name && peek(1).kind == TokenKind::Equals)) {
        diags_.error(next.range, "expected '=' after key '" + key.text + "'");
        advance();
        return add(parse_value());
    }
    if (next.kind == TokenKind::Name) {
        diags_.error(key.range, "key '" + key.text + "' has no value: write '" + key.text + " = value'");
        advance();
        return;
    }
    diags_.error(at(next), "expected '=' after key '" + key.text + "', found " + describe(next));
    advance();
    if (cur_.kind != TokenKind::RBrace && cur_.kind != TokenKind::End) {
        advance();
        recover_in_block();
    }
}

// Skips to the next "key =", '}' or the end, without errors.
void Parser::recover_in_block() {
    while (cur_.kind != TokenKind::End && cur_.kind != TokenKind::RBrace) {
        if (cur_.kind == TokenKind::Name && peek().kind == TokenKind::Equals) return;
        if (cur_.kind == TokenKind::LBrace) {
            skip_group();
            continue;
        }
        advance();
    }
}

// Skips a balanced "{ ... }" group (cur_ at '{'), without errors.
void Parser::skip_group() {
    int depth = 0;
    do {
        if (cur_.kind == TokenKind::LBrace) ++depth;
        if (cur_.kind == TokenKind::RBrace) --depth;
        advance();
    } while (depth > 0 && cur_.kind != TokenKind::End);
}

ValuePtr Parser::parse_value() {
    auto v = std::make_unique<Value>();
    v->range = cur_.range;
    v->text = cur_.text;
    switch (cur_.kind) {
    case TokenKind::Integer:
        v->kind = ValueKind::Integer;
        v->integer = cur_.integer;
        v->number = cur_.number;
        break;
    case TokenKind::Float:
        v->kind = ValueKind::Float;
        v->number = cur_.number;
        break;
    case TokenKind::String: v->kind = ValueKind::String; break;
    case TokenKind::Path: v->kind = ValueKind::Path; break;
    case TokenKind::LBrace: return parse_list();
    case TokenKind::Name:
        if (cur_.text == "fill") v->kind = ValueKind::Fill;
        else if (cur_.text == "nothing") v->kind = ValueKind::Nothing;
        else if (peek().kind == TokenKind::LBrace) {
            v->kind = ValueKind::Call;
            v->name_range = cur_.range;
            advance();
            std::size_t end = parse_args(v->args);
            v->range = {&file_, v->name_range.begin, end};
            return v;
        } else
            v->kind = ValueKind::Name;
        break;
    default:  // Invalid: already reported
        advance();
        return nullptr;
    }
    advance();
    return v;
}

ValuePtr Parser::parse_list() {
    auto v = std::make_unique<Value>();
    v->kind = ValueKind::List;
    std::size_t open = cur_.range.begin;
    v->range = cur_.range;
    if (!enter_brace()) return nullptr;
    bool complained = false;
    while (true) {
        if (virtually_closed(open)) {
            leave_brace(prev_end_);
            v->range.end = prev_end_;
            return v;
        }
        switch (cur_.kind) {
        case TokenKind::RBrace:
            v->range.end = cur_.range.end;
            leave_brace(cur_.range.begin);
            advance();
            return v;
        case TokenKind::End:
            report_unclosed_at_end();
            v->range.end = prev_end_;
            return v;
        case TokenKind::Equals:
        case TokenKind::Punct:
            if (!complained)
                diags_.error(cur_.range, "unexpected " + describe(cur_) + " in a list; a list holds values only, as in "
                                                                          "{ 1 2 3 }");
            complained = true;
            advance();
            break;
        default:
            if (cur_.kind == TokenKind::Name && peek().kind == TokenKind::Equals) {
                diags_.error(peek().range, "a list { ... } holds values, not 'key = value'; is a '}' missing before '" +
                                               cur_.text + "'?");
                complained = true;
                advance();
                advance();
                break;
            }
            if (ValuePtr item = parse_value()) v->items.push_back(std::move(item));
        }
    }
}

// ---------------------------------------------------------------- unclosed '{'

std::size_t Parser::line_start(int line) const {
    std::string_view lt = file_.line_text(line);
    return static_cast<std::size_t>(lt.data() - file_.text().data());
}

int Parser::raw_indent(int line) const {
    std::string_view lt = file_.line_text(line);
    std::size_t i = 0;
    while (i < lt.size() && (lt[i] == ' ' || lt[i] == '\t')) ++i;
    return static_cast<int>(i);
}

// Indentation of a line that starts with code, or -1 for lines that are
// blank, start with '}' or start inside or with a comment.
int Parser::indent_of_line(int line) const {
    std::string_view lt = file_.line_text(line);
    std::size_t i = raw_indent(line);
    if (i >= lt.size() || lt[i] == '}' || lt[i] == '\r') return -1;
    std::size_t off = line_start(line) + i;
    auto it = std::upper_bound(final_comments_.begin(), final_comments_.end(), off,
                               [](std::size_t o, const Comment& c) { return o < c.range.begin; });
    if (it != final_comments_.begin()) {
        const Comment& c = *std::prev(it);
        if (off >= c.range.begin && off < c.range.end) return -1;
    }
    return static_cast<int>(i);
}

void Parser::report_unclosed_at_end() {
    ended_unclosed_ = true;
    if (unclosed_reported_ || end_had_error_ || open_.empty()) return;
    unclosed_reported_ = true;
    const BraceRecord& inner = braces_[open_.back()];
    Diagnostic& d = diags_.error({&file_, inner.open, inner.open + 1}, "this '{' is never closed; add the matching '}'");
    d.notes.push_back({end_of_text(), "the file ends here, with the '{' still open"});
    if (open_.size() > 1) {
        const BraceRecord& outer = braces_[open_.front()];
        std::size_t more = open_.size() - 1;
        d.notes.push_back({{&file_, outer.open, outer.open + 1},
                           more == 1 ? "this '{' is not closed either"
                                     : std::to_string(more) + " '{' before it are not closed either; the outermost is here"});
    }
}

std::optional<ClosePoint> Parser::suggest_close_point() const {
    if (!ended_unclosed_ || end_had_error_ || braces_.empty() || braces_.size() > 20000) return std::nullopt;
    int last_line = file_.line_count();
    std::optional<ClosePoint> best;
    int best_line = 0;
    for (const BraceRecord& b : braces_) {
        int line = file_.line_of(b.open);
        int indent = raw_indent(line);
        int end_line = b.close == kNoClose ? last_line : file_.line_of(b.close);
        bool indented = false, seen_body = false;
        for (int l = line + 1; l <= end_line; ++l) {
            if (best && l >= best_line) break;  // cannot beat the best any more
            int in = indent_of_line(l);
            if (in < 0) continue;
            if (!seen_body) {
                seen_body = true;
                indented = in > indent;
                if (!indented) break;
                continue;
            }
            if (in <= indent) {
                std::size_t off = line_start(l) + static_cast<std::size_t>(in);
                if (b.close != kNoClose && off >= b.close) break;
                if (!best || l < best_line || (l == best_line && b.open > best->brace)) {
                    best = ClosePoint{off, b.open};
                    best_line = l;
                }
                break;
            }
        }
    }
    if (best)
        for (const ClosePoint& cp : close_points_)
            if (cp.offset == best->offset && cp.brace == best->brace) return std::nullopt;
    return best;
}

// ---------------------------------------------------------------- -D values

ValuePtr Parser::parse_single_value() {
    if (auto bad = find_binary_byte(file_.text())) {
        diags_.error({&file_, bad->offset, bad->offset + 1},
                     "value is not text (" + bad->reason + "); write a value like 0.5, NAME, \"text\" or { 1 2 3 }");
        return nullptr;
    }
    cur_.range = {&file_, 0, 0};
    advance();
    if (!is_value_start(cur_.kind)) {
        if (cur_.kind == TokenKind::End && !end_had_error_)
            diags_.error(end_of_text(), std::string("expected a value: write ") + kValueForms);
        else if (cur_.kind != TokenKind::End)
            diags_.error(cur_.range, "expected a value, found " + describe(cur_) + "; write " + kValueForms);
        return nullptr;
    }
    int errors_before = diags_.error_count();
    ValuePtr v = parse_value();
    if (cur_.kind != TokenKind::End) {
        diags_.error(cur_.range, "unexpected " + describe(cur_) +
                                     " after the value; give a single value (quote it if it contains spaces)");
        return nullptr;
    }
    if (diags_.error_count() > errors_before) return nullptr;
    return v;
}

}  // namespace

Script parse_script(const SourceFile& file, DiagnosticEngine& diags) {
    std::vector<ClosePoint> cps;
    auto best_diags = std::make_unique<DiagnosticEngine>();
    auto best = std::make_unique<Parser>(file, *best_diags, cps);
    Script best_script = best->parse_script();
    for (int pass = 0; pass < kMaxReparses; ++pass) {
        std::optional<ClosePoint> cp = best->suggest_close_point();
        if (!cp) break;
        cps.push_back(*cp);
        auto d = std::make_unique<DiagnosticEngine>();
        auto p = std::make_unique<Parser>(file, *d, cps);
        Script s = p->parse_script();
        if (d->error_count() > best_diags->error_count()) break;
        best_diags = std::move(d);
        best = std::move(p);
        best_script = std::move(s);
    }
    for (const Diagnostic& d : best_diags->diagnostics()) {
        Diagnostic& copy = diags.report(d.severity, d.range, d.message);
        copy.notes = d.notes;
    }
    return best_script;
}

ValuePtr parse_value(const SourceFile& file, DiagnosticEngine& diags) {
    Parser p(file, diags, {});
    return p.parse_single_value();
}

}  // namespace strata::lang
