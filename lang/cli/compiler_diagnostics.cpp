#include "lang/cli/compiler_diagnostics.h"

#include <cctype>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "runtime/native_codegen.h"

namespace strata::cli {
namespace {

bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// "... [-Werror=return-type]" -> "...": the flag is about our command line.
std::string clean(std::string text) {
    static const std::regex flag(R"( \[-W[^\]]*\]$)");
    text = std::regex_replace(text, flag, "");
    return text;
}

// The range at (line, column) of `file`: the identifier there, or one byte.
lang::SourceRange range_at(const lang::SourceFile& file, int line, int column) {
    lang::SourceRange r;
    r.file = &file;
    if (line < 1 || line > file.line_count()) {
        r.begin = r.end = 0;
        return r;
    }
    std::string_view text = file.line_text(line);
    std::size_t start = static_cast<std::size_t>(text.data() - file.text().data());
    std::size_t col = 0;
    if (column <= 0) {  // no column: the first non-blank character
        while (col < text.size() && (text[col] == ' ' || text[col] == '\t')) ++col;
    } else {
        col = static_cast<std::size_t>(column - 1);
    }
    if (col >= text.size()) col = text.empty() ? 0 : text.size() - 1;
    std::size_t end = col;
    while (end < text.size() && ident_char(text[end])) ++end;
    if (end == col) end = std::min(col + 1, text.size());
    r.begin = start + col;
    r.end = start + end;
    return r;
}

// " (strata/script.h)" for a note about the API header, whose lines mean
// nothing to the script's author; other files are left unnamed.
std::string in_header(const std::string& file) {
    const std::string tail = "strata/script.h";
    if (file.size() >= tail.size() && file.compare(file.size() - tail.size(), tail.size(), tail) == 0)
        return " (" + tail + ")";
    return "";
}

}  // namespace

std::vector<CompilerMessage> parse_compiler_output(const std::string& output) {
    static const std::regex located(R"(^(.+?):(\d+):(\d+): (fatal error|error|warning|note): (.*)$)");
    static const std::regex context(R"(^(.+?):(\d+):(\d+):\s+(required from.*|in .*)$)");
    static const std::regex in_function(R"(in function [`'‘]([A-Za-z_][A-Za-z0-9_]*)\()");
    static const std::regex undefined(R"(undefined reference to (.*)$)");
    std::vector<CompilerMessage> out;
    std::istringstream in(output);
    std::string line, linker_function;
    std::smatch m;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (std::regex_match(line, m, located)) {
            out.push_back({m[1].str(), std::stoi(m[2].str()), std::stoi(m[3].str()), m[4].str(), clean(m[5].str())});
        } else if (std::regex_match(line, m, context)) {
            out.push_back({m[1].str(), std::stoi(m[2].str()), std::stoi(m[3].str()), "context", m[4].str()});
        } else if (std::regex_search(line, m, in_function)) {
            linker_function = m[1].str();
        } else if (std::regex_search(line, m, undefined)) {
            // Without debug information the linker names only the function.
            std::string where = linker_function.empty() ? "" : generated_file_name(linker_function, "definition");
            out.push_back({where, 0, 0, "error", "undefined reference to " + m[1].str()});
        }
    }
    return out;
}

int report_compiler_output(const std::string& output, const CompilerSources& sources, lang::DiagnosticEngine& diags) {
    std::vector<CompilerMessage> messages = parse_compiler_output(output);
    int errors = 0;
    lang::Diagnostic* current = nullptr;  // the error notes attach to
    int notes = 0;
    lang::SourceRange pending;  // the script position a template instantiation was required from
    std::vector<CompilerMessage> prototype_errors;
    // A default argument is compiled once per entry point: report each
    // distinct error once.
    std::set<std::tuple<const lang::SourceFile*, std::size_t, std::string>> seen;

    auto script_range = [&](const CompilerMessage& msg, lang::SourceRange* r) {
        auto it = sources.files.find(msg.file);
        if (it == sources.files.end()) return false;
        *r = range_at(*it->second, msg.line, msg.column);
        return true;
    };
    auto function_range = [&](const std::string& fn) {
        auto it = sources.functions.find(fn);
        return it == sources.functions.end() ? lang::SourceRange{} : it->second;
    };

    for (const CompilerMessage& msg : messages) {
        lang::SourceRange r;
        std::string fn, part;
        bool in_script = script_range(msg, &r);
        bool generated = !in_script && parse_generated_file_name(msg.file, &fn, &part);
        if (msg.severity == "context") {
            if (in_script) pending = r;
            continue;
        }
        if (msg.severity == "warning") {
            current = nullptr;
            continue;
        }
        if (msg.severity == "note") {
            if (!current || notes >= 2) continue;
            if (in_script)
                current->notes.push_back({r, msg.text});
            else if (!generated)
                current->notes.push_back({lang::SourceRange{}, msg.text + in_header(msg.file)});
            else
                continue;
            ++notes;
            continue;
        }
        // An error.
        notes = 0;
        if (in_script) {
            if (!seen.insert({r.file, r.begin, msg.text}).second) {
                current = nullptr;
                continue;
            }
            current = &diags.error(r, msg.text);
        } else if (generated && part == "prototype") {
            // The definition repeats any mistake of its signature: keep these
            // only in case nothing else gets reported.
            prototype_errors.push_back(msg);
            current = nullptr;
            continue;
        } else if (generated && !fn.empty()) {
            lang::SourceRange at = function_range(fn);
            if (part == "definition")
                current = &diags.error(at, "'" + fn + "': " + msg.text);
            else
                current = &diags.error(at, "in the code strata generates to call '" + fn + "': " + msg.text);
        } else if (pending.valid()) {
            current = &diags.error(pending, msg.text);
            current->notes.push_back({lang::SourceRange{}, "in " + msg.file + ":" + std::to_string(msg.line)});
            ++notes;
        } else {
            std::string where = msg.file.empty() ? "" : " (" + msg.file + ":" + std::to_string(msg.line) + ")";
            current = &diags.error(lang::SourceRange{}, msg.text + where);
        }
        pending = lang::SourceRange{};
        ++errors;
    }
    if (errors == 0) {
        for (const CompilerMessage& msg : prototype_errors) {
            std::string fn, part;
            parse_generated_file_name(msg.file, &fn, &part);
            diags.error(function_range(fn), msg.text);
            ++errors;
        }
    }
    if (errors == 0) {
        // Nothing we could place: quote the compiler.
        auto& d = diags.error(lang::SourceRange{}, "the script's C++ functions did not compile");
        std::istringstream in(output);
        std::string line;
        int shown = 0;
        while (std::getline(in, line) && shown < 20) {
            if (line.empty()) continue;
            d.notes.push_back({lang::SourceRange{}, line});
            ++shown;
        }
        ++errors;
    }
    return errors;
}

}  // namespace strata::cli
