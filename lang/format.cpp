// Canonical formatting (strata fmt) and structural comparison of scripts.
// The canonical style is described in grammar/vol.ebnf ("Canonical layout"):
// two-space indent, one "key = value" per line, calls and long lists open
// with '{' at the end of the line and close with '}' on a line of its own,
// short lists of plain values inline, C++ functions verbatim.
//
// Comments live beside the tree (Script::comments), so the formatter walks the
// tree in source order and, before each element, emits the comments that
// precede it: a comment that began on the line of the previous element stays
// at the end of that line, any other comment gets a line of its own. Blank
// lines between elements are kept (several collapse into one).
#include <cstdio>
#include <string>
#include <vector>

#include "lang/parser.h"

namespace strata::lang {
namespace {

constexpr std::size_t kLineWidth = 80;  // inline lists must fit in this

std::string quote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        case '\r': out += "\\r"; break;
        default: out += c;
        }
    }
    return out + "\"";
}

std::string scalar(const Value& v) {
    switch (v.kind) {
    case ValueKind::String: return quote(v.text);
    case ValueKind::Fill: return "fill";
    case ValueKind::Nothing: return "nothing";
    case ValueKind::Integer:
        if (!v.text.empty()) return v.text;
        return std::to_string(v.integer);
    case ValueKind::Float:
        if (!v.text.empty()) return v.text;
        {
            char buf[40];
            std::snprintf(buf, sizeof buf, "%.17g", v.number);
            std::string s = buf;
            if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
            return s;
        }
    default: return v.text;
    }
}

bool is_scalar(const Value& v) { return v.kind != ValueKind::List && v.kind != ValueKind::Call; }

class Formatter {
public:
    explicit Formatter(const Script& s) : script_(s) {
        text_ = s.file ? &s.file->text() : nullptr;
    }

    std::string run() {
        for (const Statement& st : script_.statements) statement(st);
        flush_comments(std::string::npos, 0, false);
        end_line();
        return out_;
    }

private:
    // ---- source positions (only meaningful when the script has a file)
    int line_of(std::size_t off) const { return script_.file ? script_.file->line_of(off) : 0; }

    // Offset of the first `c` at or after `from`, skipping space and comments.
    std::size_t find_token(std::size_t from, char c) const {
        if (!text_) return from;
        const std::string& t = *text_;
        std::size_t i = from;
        while (i < t.size()) {
            if (t.compare(i, 2, "//") == 0) {
                std::size_t e = t.find('\n', i);
                i = e == std::string::npos ? t.size() : e;
            } else if (t.compare(i, 2, "/*") == 0) {
                std::size_t e = t.find("*/", i + 2);
                i = e == std::string::npos ? t.size() : e + 2;
            } else if (t[i] == c) {
                return i;
            } else {
                ++i;
            }
        }
        return from;
    }

    void mark(std::size_t begin, std::size_t end) {
        if (!text_) return;
        last_end_ = end;
        last_line_ = line_of(end > begin ? end - 1 : end);
    }

    bool comment_inside(std::size_t b, std::size_t e) const {
        for (std::size_t i = next_comment_; i < script_.comments.size(); ++i) {
            const SourceRange& r = script_.comments[i].range;
            if (r.begin >= e) break;
            if (r.begin >= b) return true;
        }
        return false;
    }

    // ---- output lines
    // Ends the current line with the trailing comments collected for it, in
    // source order. Nothing may follow a line comment on its line, so the
    // comments after one get lines of their own below it.
    void end_line() {
        if (!has_content_) return;
        std::size_t lead = line_.find_first_not_of(' ');
        std::string indent(lead == std::string::npos ? 0 : lead, ' ');
        std::vector<std::string> below;
        bool line_comment = false;
        for (const std::string& c : pending_) {
            if (line_comment) {
                below.push_back(c);
                continue;
            }
            line_ += " " + c;
            line_comment = c.rfind("//", 0) == 0;
        }
        pending_.clear();
        out_ += line_;
        out_ += '\n';
        for (const std::string& c : below) out_ += indent + c + "\n";
        line_.clear();
        has_content_ = false;
    }

    void blank_line_if_any(std::size_t begin) {
        if (!text_ || out_.empty() || begin <= last_end_ || begin > text_->size()) return;
        if (out_.size() >= 2 && out_[out_.size() - 2] == '\n') return;  // already blank
        // A line holding only white space between the previous element and this one.
        int newlines = 0;
        for (std::size_t i = last_end_; i < begin; ++i) {
            char c = (*text_)[i];
            if (c == '\n') {
                if (++newlines >= 2) {
                    out_ += '\n';
                    return;
                }
            } else if (c != ' ' && c != '\t' && c != '\r' && c != '\v' && c != '\f') {
                newlines = 0;
            }
        }
    }

    void start_line(int indent) {
        line_.assign(static_cast<std::size_t>(2 * indent), ' ');
        has_content_ = true;
    }

    // Emits the comments that begin before `upto`. In an inline context the
    // current line continues after them, so they stay on it (block comments)
    // or move to its end (line comments and multi-line block comments).
    void flush_comments(std::size_t upto, int indent, bool inline_context) {
        while (next_comment_ < script_.comments.size() && script_.comments[next_comment_].range.begin < upto) {
            const Comment& c = script_.comments[next_comment_++];
            bool breaks = c.text.rfind("//", 0) == 0 || c.text.find('\n') != std::string::npos;
            if (inline_context && has_content_ && !breaks && pending_.empty()) {
                line_ += c.text + " ";
            } else if (inline_context && has_content_) {
                pending_.push_back(c.text);
            } else if (has_content_ && line_of(c.range.begin) == last_line_) {
                pending_.push_back(c.text);
            } else {
                end_line();
                blank_line_if_any(c.range.begin);
                start_line(indent);
                line_ += c.text;
                end_line();
            }
            mark(c.range.begin, c.range.end);
        }
    }

    void own_line(std::size_t begin, int indent) {
        flush_comments(begin, indent, false);
        end_line();
        blank_line_if_any(begin);
        start_line(indent);
    }

    // ---- tree
    void statement(const Statement& st) {
        own_line(st.range.begin, 0);
        switch (st.kind) {
        case StatementKind::CppFunction:
            line_ += st.cpp ? st.cpp->source : std::string();
            mark(st.range.begin, st.range.end);
            break;
        case StatementKind::Assignment:
            line_ += st.name + " = ";
            mark(st.name_range.begin, st.name_range.end);
            if (st.value) value(*st.value, 0);
            break;
        case StatementKind::Operation:
            line_ += st.name + " ";
            mark(st.name_range.begin, st.name_range.end);
            block(st.args, find_token(st.name_range.end, '{'), st.range.end, 0);
            break;
        }
    }

    // `close_end` is just after the block's '}'.
    void block(const std::vector<Argument>& args, std::size_t open, std::size_t close_end, int indent) {
        std::size_t close = close_end > 0 ? close_end - 1 : close_end;
        if (args.empty() && !comment_inside(open, close)) {
            line_ += "{ }";
            mark(open, close_end);
            return;
        }
        line_ += "{";
        mark(open, open + 1);
        for (const Argument& a : args) {
            own_line(a.key_range.begin, indent + 1);
            line_ += a.key + " = ";
            mark(a.key_range.begin, a.key_range.end);
            if (a.value) value(*a.value, indent + 1);
        }
        flush_comments(close, indent + 1, false);
        own_line(close, indent);
        line_ += "}";
        mark(close, close_end);
    }

    // Inline rendering of a list of plain values (or "" if it has a call).
    static bool inline_text(const Value& v, std::string& out) {
        if (v.kind == ValueKind::Call) return false;
        if (is_scalar(v)) {
            out += scalar(v);
            return true;
        }
        out += "{";
        for (const ValuePtr& item : v.items) {
            out += " ";
            if (!inline_text(*item, out)) return false;
        }
        out += " }";
        return true;
    }

    void value(const Value& v, int indent) {
        flush_comments(v.range.begin, indent, true);
        if (is_scalar(v)) {
            line_ += scalar(v);
            mark(v.range.begin, v.range.end);
            return;
        }
        if (v.kind == ValueKind::Call) {
            line_ += v.text + " ";
            mark(v.name_range.begin, v.name_range.end);
            block(v.args, find_token(v.name_range.end, '{'), v.range.end, indent);
            return;
        }
        // List
        std::string flat;
        if (inline_text(v, flat) && !comment_inside(v.range.begin, v.range.end) &&
            line_.size() + flat.size() <= kLineWidth) {
            line_ += flat;
            mark(v.range.begin, v.range.end);
            return;
        }
        std::size_t close = v.range.end > 0 ? v.range.end - 1 : v.range.end;
        line_ += "{";
        mark(v.range.begin, v.range.begin + 1);
        for (const ValuePtr& item : v.items) {
            own_line(item->range.begin, indent + 1);
            value(*item, indent + 1);
        }
        flush_comments(close, indent + 1, false);
        own_line(close, indent);
        line_ += "}";
        mark(close, v.range.end);
    }

    const Script& script_;
    const std::string* text_ = nullptr;
    std::size_t next_comment_ = 0;
    std::string out_, line_;
    bool has_content_ = false;
    std::vector<std::string> pending_;
    std::size_t last_end_ = 0;
    int last_line_ = -1;
};

bool same_value(const Value& a, const Value& b);

bool same_args(const std::vector<Argument>& a, const std::vector<Argument>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i].key != b[i].key) return false;
        if (!a[i].value || !b[i].value) {
            if (a[i].value || b[i].value) return false;
            continue;
        }
        if (!same_value(*a[i].value, *b[i].value)) return false;
    }
    return true;
}

bool same_value(const Value& a, const Value& b) {
    if (a.kind != b.kind || a.text != b.text) return false;
    switch (a.kind) {
    case ValueKind::Integer: return a.integer == b.integer;
    case ValueKind::Float: return a.number == b.number;
    case ValueKind::List:
        if (a.items.size() != b.items.size()) return false;
        for (std::size_t i = 0; i < a.items.size(); ++i)
            if (!same_value(*a.items[i], *b.items[i])) return false;
        return true;
    case ValueKind::Call: return same_args(a.args, b.args);
    default: return true;
    }
}

bool same_cpp(const CppFunction& a, const CppFunction& b) {
    if (a.return_type != b.return_type || a.name != b.name || a.source != b.source ||
        a.params.size() != b.params.size())
        return false;
    for (std::size_t i = 0; i < a.params.size(); ++i)
        if (a.params[i].type != b.params[i].type || a.params[i].name != b.params[i].name ||
            a.params[i].default_text != b.params[i].default_text)
            return false;
    return true;
}

}  // namespace

std::string format_script(const Script& script) { return Formatter(script).run(); }

bool same_structure(const Script& a, const Script& b) {
    if (a.statements.size() != b.statements.size()) return false;
    for (std::size_t i = 0; i < a.statements.size(); ++i) {
        const Statement& x = a.statements[i];
        const Statement& y = b.statements[i];
        if (x.kind != y.kind || x.name != y.name) return false;
        switch (x.kind) {
        case StatementKind::Assignment:
            if (!x.value || !y.value) {
                if (x.value || y.value) return false;
            } else if (!same_value(*x.value, *y.value)) {
                return false;
            }
            break;
        case StatementKind::Operation:
            if (!same_args(x.args, y.args)) return false;
            break;
        case StatementKind::CppFunction:
            if (!x.cpp || !y.cpp) {
                if (x.cpp || y.cpp) return false;
            } else if (!same_cpp(*x.cpp, *y.cpp)) {
                return false;
            }
            break;
        }
    }
    return true;
}

}  // namespace strata::lang
