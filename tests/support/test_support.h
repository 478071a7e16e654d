// Helpers shared by the test suites: paths, shared data, running the CLI.
#pragma once
#include <filesystem>
#include <string>

namespace strata::test {

// ../shared/data (or $STRATA_SHARED_DIR/data); empty if the folder is absent.
std::filesystem::path shared_data();
// Calls GTEST_SKIP-worthy check: returns the path of a shared data file, or
// an empty path if absent (callers skip with a clear message).
std::filesystem::path shared_file(const std::string& relative);

struct RunResult {
    int exit_code = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};
// Runs the strata executable with `args` (a shell-quoted string) in `cwd`.
RunResult run_strata(const std::string& args, const std::filesystem::path& cwd = {});
// Runs any shell command, capturing stdout and stderr.
RunResult run_command(const std::string& command, const std::filesystem::path& cwd = {});

// A fresh empty temporary directory, removed at process exit.
std::filesystem::path temp_dir(const std::string& tag);

std::string read_file(const std::filesystem::path& p);
void write_file(const std::filesystem::path& p, const std::string& text);

// The number the regex `pattern`'s first group matches in `json`; NaN if none.
double json_number(const std::string& json, const std::string& pattern);
// The first number after "key": in `strata info MODEL --json` run in dir; NaN
// if the command fails or has no such key.
double info_number(const std::filesystem::path& dir, const std::string& model, const std::string& key);

}  // namespace strata::test

#define STRATA_SKIP_WITHOUT(path_var, relative)                                                     \
    auto path_var = ::strata::test::shared_file(relative);                                          \
    if (path_var.empty())                                                                          \
    GTEST_SKIP() << "shared data file '" << (relative) << "' not found (looked in "                \
                 << STRATA_SHARED_DIR << "/data); put shared/ beside the repo to run this test"
