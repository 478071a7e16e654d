// Errors raised by the runtime. The CLI turns them into located diagnostics
// (the binding layer knows which script value produced the failing object)
// and sysexits codes.
#pragma once
#include <stdexcept>
#include <string>

namespace strata {

enum class ErrorKind {
    BadInput,       // bad data in an input file or parameter -> EX_DATAERR (65)
    MissingInput,   // file absent or unreadable -> EX_NOINPUT (66)
    CannotCreate,   // output cannot be created -> EX_CANTCREAT (73)
    Io,             // read/write failure -> EX_IOERR (74)
    Resource,       // over --max-memory and similar -> EX_DATAERR (65)
    Internal,       // a bug -> EX_SOFTWARE (70)
};

class RuntimeError : public std::runtime_error {
public:
    RuntimeError(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    ErrorKind kind() const { return kind_; }

private:
    ErrorKind kind_;
};

// Non-fatal problems (a mesh with holes, ...) go through a warning sink the
// CLI installs; default prints "strata: warning: ..." to stderr.
void warn(const std::string& message);
void set_warning_sink(void (*sink)(const std::string&));

}  // namespace strata
