#include "lang/cpp_block.h"

#include <string>
#include <vector>

namespace strata::lang {
namespace {

bool ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool ident_char(char c) { return ident_start(c) || (c >= '0' && c <= '9'); }
bool space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// Skips whitespace and C++ comments from i; returns the new offset (text.size()
// on an unterminated block comment).
std::size_t skip_space(const std::string& t, std::size_t i) {
    while (i < t.size()) {
        if (space(t[i])) {
            ++i;
        } else if (t.compare(i, 2, "//") == 0) {
            std::size_t e = t.find('\n', i);
            i = e == std::string::npos ? t.size() : e;
        } else if (t.compare(i, 2, "/*") == 0) {
            std::size_t e = t.find("*/", i + 2);
            i = e == std::string::npos ? t.size() : e + 2;
        } else {
            break;
        }
    }
    return i;
}

// If a string or character literal starts at i, returns the offset just after
// it (a literal cut by a newline ends there); otherwise returns i.
std::size_t skip_literal(const std::string& t, std::size_t i) {
    char q = t[i];
    if (q != '"' && q != '\'') return i;
    // The identifier/number run just before the quote: a prefix (L, u8, R...),
    // or a number with digit separators (1'000).
    std::size_t r = i;
    while (r > 0 && ident_char(t[r - 1])) --r;
    std::string run = t.substr(r, i - r);
    if (q == '\'' && !run.empty() && run[0] >= '0' && run[0] <= '9') return i + 1;  // digit separator
    if (q == '"' && !run.empty() && run.back() == 'R' &&
        (run == "R" || run == "LR" || run == "uR" || run == "UR" || run == "u8R")) {
        // Raw string R"delim( ... )delim"
        std::size_t open = t.find('(', i + 1);
        if (open == std::string::npos || open - i - 1 > 16) return t.size();
        std::string close(1, ')');
        close.append(t, i + 1, open - i - 1).push_back('"');
        std::size_t e = t.find(close, open + 1);
        return e == std::string::npos ? t.size() : e + close.size();
    }
    std::size_t k = i + 1;
    while (k < t.size() && t[k] != q && t[k] != '\n') {
        if (t[k] == '\\' && k + 1 < t.size()) ++k;
        ++k;
    }
    return k < t.size() && t[k] == q ? k + 1 : k;
}

std::string trim(const std::string& s) {
    std::size_t b = 0, e = s.size();
    while (b < e && space(s[b])) ++b;
    while (e > b && space(s[e - 1])) --e;
    return s.substr(b, e - b);
}

// Removes comments and collapses whitespace runs to one space (for types).
std::string normalize_type(const std::string& s) {
    std::string out;
    for (std::size_t i = 0; i < s.size();) {
        std::size_t j = skip_space(s, i);
        if (j != i) {
            if (!out.empty()) out += ' ';
            i = j;
            continue;
        }
        out += s[i++];
    }
    return trim(out);
}

struct Word {
    std::size_t begin, end;
    bool ident;
};

// Splits [b, e) into identifiers and single punctuation characters.
std::vector<Word> words(const std::string& t, std::size_t b, std::size_t e) {
    std::vector<Word> out;
    std::size_t i = skip_space(t, b);
    while (i < e) {
        if (ident_start(t[i])) {
            std::size_t k = i;
            while (k < e && ident_char(t[k])) ++k;
            out.push_back({i, k, true});
            i = k;
        } else {
            out.push_back({i, i + 1, false});
            ++i;
        }
        i = skip_space(t, i);
    }
    return out;
}

// One parameter from its text [b, e) (already split at top-level commas).
CppParam parse_param(const SourceFile& file, std::size_t b, std::size_t e) {
    const std::string& t = file.text();
    CppParam p;
    // Find a top-level '=' (outside <> () [] {}) that starts the default value.
    std::size_t eq = std::string::npos;
    int depth = 0, angle = 0;
    for (std::size_t i = b; i < e;) {
        std::size_t j = skip_space(t, i);
        if (j != i) { i = j; continue; }
        std::size_t k = skip_literal(t, i);
        if (k != i) { i = k; continue; }
        char c = t[i];
        if (c == '(' || c == '[' || c == '{') ++depth;
        else if (c == ')' || c == ']' || c == '}') --depth;
        else if (c == '<') ++angle;
        else if (c == '>') --angle;
        else if (c == '=' && depth == 0 && angle <= 0) { eq = i; break; }
        ++i;
    }
    std::size_t decl_end = eq == std::string::npos ? e : eq;
    if (eq != std::string::npos) p.default_text = trim(t.substr(eq + 1, e - eq - 1));

    std::vector<Word> w = words(t, b, decl_end);
    // The name is the last identifier, unless only a type is written
    // ("float", "Vec3f &") or an array suffix follows it ("int a[3]").
    std::size_t name_index = w.size();
    std::size_t k = w.size();
    if (k > 0 && !w[k - 1].ident && t[w[k - 1].begin] == ']') {
        int d = 0;
        while (k > 0) {
            char c = t[w[k - 1].begin];
            if (c == ']') ++d;
            if (c == '[') --d;
            --k;
            if (d == 0) break;
        }
    }
    if (k >= 2 && w[k - 1].ident) {
        // A lone leading identifier is a type, not a name ("float"); so is a
        // scoped or templated name ("std::string").
        bool after_scope = k >= 2 && !w[k - 2].ident && (t[w[k - 2].begin] == ':');
        if (!after_scope) name_index = k - 1;
    }
    std::string type_text;
    if (name_index < w.size()) {
        p.name = t.substr(w[name_index].begin, w[name_index].end - w[name_index].begin);
        type_text = t.substr(b, w[name_index].begin - b) + t.substr(w[name_index].end, decl_end - w[name_index].end);
    } else {
        type_text = t.substr(b, decl_end - b);
    }
    p.type = normalize_type(type_text);
    // Range: the parameter text without surrounding space.
    std::size_t rb = skip_space(t, b), re = e;
    while (re > rb && space(t[re - 1])) --re;
    p.range = {&file, rb, re};
    return p;
}

}  // namespace

std::size_t match_cpp_bracket(const std::string& t, std::size_t open) {
    char o = t[open];
    char c = o == '(' ? ')' : o == '{' ? '}' : o == '[' ? ']' : '\0';
    int depth = 0;
    for (std::size_t i = open; i < t.size();) {
        if (t.compare(i, 2, "//") == 0 || t.compare(i, 2, "/*") == 0) {
            std::size_t j = skip_space(t, i);
            if (j >= t.size() && t.compare(i, 2, "/*") == 0 && t.find("*/", i + 2) == std::string::npos)
                return std::string::npos;
            i = j;
            continue;
        }
        std::size_t k = skip_literal(t, i);
        if (k != i) { i = k; continue; }
        if (t[i] == o) ++depth;
        else if (t[i] == c && --depth == 0) return i + 1;
        ++i;
    }
    return std::string::npos;
}

namespace {

struct Signature {
    bool ok = false;
    std::size_t name_begin = 0, name_end = 0, open_paren = 0;
};

// Signature: identifiers and * & < > , :: up to '(' ; the last identifier
// before '(' is the name and at least one word (the type) precedes it.
Signature read_signature(const std::string& t, std::size_t begin) {
    Signature sig;
    std::size_t i = skip_space(t, begin);
    std::size_t last_ident_b = 0, last_ident_e = 0;
    int idents = 0, angle = 0;
    bool last_was_ident = false;
    while (true) {
        if (i >= t.size()) return sig;
        char c = t[i];
        if (ident_start(c)) {
            std::size_t k = i;
            while (k < t.size() && ident_char(t[k])) ++k;
            last_ident_b = i;
            last_ident_e = k;
            ++idents;
            last_was_ident = true;
            i = skip_space(t, k);
            continue;
        }
        if (c == '(') break;
        if (c == '*' || c == '&' || c == ':' || c == '<' || c == '>' || (c == ',' && angle > 0)) {
            if (c == '<') ++angle;
            if (c == '>') --angle;
            last_was_ident = false;
            i = skip_space(t, i + 1);
            continue;
        }
        return sig;
    }
    if (!last_was_ident || idents < 2 || angle != 0) return sig;
    sig.ok = true;
    sig.name_begin = last_ident_b;
    sig.name_end = last_ident_e;
    sig.open_paren = i;
    return sig;
}

}  // namespace

bool looks_like_cpp_signature(const SourceFile& file, std::size_t begin) {
    return read_signature(file.text(), begin).ok;
}

CppScan scan_cpp_function(const SourceFile& file, std::size_t begin) {
    const std::string& t = file.text();
    CppScan scan;
    Signature sig = read_signature(t, begin);
    if (!sig.ok) return scan;
    std::size_t last_ident_b = sig.name_begin, last_ident_e = sig.name_end, i = sig.open_paren;

    auto fn = std::make_unique<CppFunction>();
    fn->name = t.substr(last_ident_b, last_ident_e - last_ident_b);
    fn->name_range = {&file, last_ident_b, last_ident_e};
    fn->return_type = normalize_type(t.substr(begin, last_ident_b - begin));
    scan.open_paren = i;
    std::size_t close = match_cpp_bracket(t, i);
    if (close == std::string::npos) {
        scan.status = CppScan::Status::ParamsUnclosed;
        scan.close_paren = t.size();
        scan.function = std::move(fn);
        return scan;
    }
    scan.close_paren = close;

    // Parameters: split at commas outside () [] {} <> and literals.
    std::size_t pb = i + 1, pe = close - 1;
    std::vector<std::pair<std::size_t, std::size_t>> pieces;
    int depth = 0, ang = 0;
    bool in_default = false;
    std::size_t start = pb;
    for (std::size_t k = pb; k < pe;) {
        std::size_t j = skip_space(t, k);
        if (j != k) { k = j; continue; }
        std::size_t l = skip_literal(t, k);
        if (l != k) { k = l; continue; }
        char c = t[k];
        if (c == '(' || c == '[' || c == '{') ++depth;
        else if (c == ')' || c == ']' || c == '}') --depth;
        else if (!in_default && c == '<') ++ang;
        else if (!in_default && c == '>') --ang;
        else if (c == '=' && depth == 0 && ang <= 0) in_default = true;
        else if (c == ',' && depth == 0 && (in_default || ang <= 0)) {
            pieces.push_back({start, k});
            start = k + 1;
            in_default = false;
            ang = 0;
        }
        ++k;
    }
    pieces.push_back({start, pe});
    for (auto [b, e] : pieces) {
        if (skip_space(t, b) >= e) continue;  // "()" or a stray comma
        fn->params.push_back(parse_param(file, b, e));
    }
    if (fn->params.size() == 1 && fn->params[0].name.empty() && fn->params[0].type == "void" &&
        fn->params[0].default_text.empty())
        fn->params.clear();

    std::size_t body = skip_space(t, close);
    scan.function = std::move(fn);
    if (body >= t.size() || t[body] != '{') {
        scan.status = CppScan::Status::NoBody;
        return scan;
    }
    scan.body_open = body;
    std::size_t end = match_cpp_bracket(t, body);
    if (end == std::string::npos) {
        scan.status = CppScan::Status::BodyUnclosed;
        return scan;
    }
    scan.status = CppScan::Status::Ok;
    scan.end = end;
    std::size_t b0 = skip_space(t, begin);
    scan.function->source = t.substr(b0, end - b0);
    scan.function->range = {&file, b0, end};
    scan.function->body_range = {&file, body, end};
    return scan;
}

}  // namespace strata::lang
