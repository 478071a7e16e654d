// The `strata` command line: check, run, doc, fmt.
//
// Exit codes follow sysexits.h: 0 ok, 1 `fmt --check` found a file not in
// canonical form, 64 usage, 65 script error, 66 missing input, 70 internal
// error, 73 cannot create output, 74 I/O error. Never 0 after an error.
#pragma once
#include <iosfwd>

namespace strata::cli {

enum ExitCode {
    kOk = 0,
    kNotCanonical = 1,
    kUsage = 64,
    kDataError = 65,
    kNoInput = 66,
    kInternal = 70,
    kCannotCreate = 73,
    kIOError = 74,
};

// Runs one command line (argv[0] is the program name). Diagnostics and usage
// errors go to `err`, requested output (doc, fmt --stdout, --version) to `out`.
int run_command_line(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace strata::cli
