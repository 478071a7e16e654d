// Source text and source ranges. Every AST node and every diagnostic carries a
// SourceRange so errors can be reported as file:line:col with a caret line.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace strata::lang {

// One loaded script (or a -D override, or a built-in "file"). Owns its text.
class SourceFile {
public:
    SourceFile(std::string path, std::string text);
    const std::string& path() const { return path_; }
    const std::string& text() const { return text_; }
    // 1-based line and column (columns count bytes; tabs count as one).
    int line_of(std::size_t offset) const;
    int column_of(std::size_t offset) const;
    // The text of a 1-based line, without its newline.
    std::string_view line_text(int line) const;
    int line_count() const { return static_cast<int>(line_starts_.size()); }

private:
    std::string path_;
    std::string text_;
    std::vector<std::size_t> line_starts_;
};

// Half-open byte range [begin, end) in one file. A null file means "no location"
// (built-ins, command line without a file).
struct SourceRange {
    const SourceFile* file = nullptr;
    std::size_t begin = 0;
    std::size_t end = 0;

    bool valid() const { return file != nullptr; }
    int line() const { return file ? file->line_of(begin) : 0; }
    int column() const { return file ? file->column_of(begin) : 0; }
    int end_line() const { return file ? file->line_of(end > begin ? end - 1 : end) : 0; }
    int end_column() const { return file ? file->column_of(end) : 0; }
    std::string_view text() const {
        return file ? std::string_view(file->text()).substr(begin, end - begin) : std::string_view();
    }
    // Smallest range covering both (same file assumed).
    static SourceRange join(const SourceRange& a, const SourceRange& b);
};

}  // namespace strata::lang
