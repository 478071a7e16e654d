// A buffered output file that appears atomically: data goes to
// `path.tmp-XXXXXX` beside the target; commit() flushes, fsyncs and renames
// it into place. Destroying an uncommitted output removes the temporary, so
// a failed write leaves nothing behind. Numbers are formatted with
// std::to_chars (shortest round-trip form) for fast ASCII formats.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace strata {

class AtomicOutput {
public:
    explicit AtomicOutput(std::string path);  // throws RuntimeError CannotCreate naming the path
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    void write(const void* data, std::size_t n);
    AtomicOutput& operator<<(std::string_view s) { write(s.data(), s.size()); return *this; }
    AtomicOutput& operator<<(const char* s) { return *this << std::string_view(s); }
    AtomicOutput& operator<<(const std::string& s) { return *this << std::string_view(s); }
    AtomicOutput& operator<<(char c) { write(&c, 1); return *this; }
    AtomicOutput& operator<<(int v) { return num(static_cast<long long>(v)); }
    AtomicOutput& operator<<(long v) { return num(static_cast<long long>(v)); }
    AtomicOutput& operator<<(long long v) { return num(v); }
    AtomicOutput& operator<<(unsigned v) { return num(static_cast<long long>(v)); }
    AtomicOutput& operator<<(unsigned long v) { return num(static_cast<long long>(v)); }
    AtomicOutput& operator<<(double v);
    AtomicOutput& operator<<(float v);

    // Flush + fsync + close (no rename yet); then publish() renames. commit()
    // does both. Several outputs that must appear together (.node + .ele) are
    // all sync()ed before any is published.
    void sync();
    void publish();
    void commit() { sync(); publish(); }
    const std::string& path() const { return path_; }

private:
    AtomicOutput& num(long long v);
    void flush();
    [[noreturn]] void fail(const char* what);
    std::string path_, tmp_;
    int fd_ = -1;
    bool published_ = false;
    std::vector<char> buf_;
};

}  // namespace strata
