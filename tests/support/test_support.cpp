#include "support/test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

namespace strata::test {
namespace fs = std::filesystem;

fs::path shared_data() {
    if (const char* env = std::getenv("STRATA_SHARED_DIR")) {
        fs::path p = fs::path(env) / "data";
        if (fs::is_directory(p)) return p;
    }
    fs::path p = fs::path(STRATA_SHARED_DIR) / "data";
    return fs::is_directory(p) ? p : fs::path();
}

fs::path shared_file(const std::string& relative) {
    fs::path d = shared_data();
    if (d.empty()) return {};
    fs::path p = d / relative;
    return fs::exists(p) ? p : fs::path();
}

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void write_file(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << text;
}

fs::path temp_dir(const std::string& tag) {
    static std::atomic<int> counter{0};
    fs::path p = fs::temp_directory_path() /
                 ("strata-test-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

RunResult run_command(const std::string& command, const fs::path& cwd) {
    fs::path dir = temp_dir("run");
    std::string full = command + " >" + (dir / "out").string() + " 2>" + (dir / "err").string() + " </dev/null";
    if (!cwd.empty()) full = "cd '" + cwd.string() + "' && " + full;
    int status = std::system(full.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_file(dir / "out");
    r.err = read_file(dir / "err");
    fs::remove_all(dir);
    return r;
}

RunResult run_strata(const std::string& args, const fs::path& cwd) {
    return run_command(std::string("'") + STRATA_EXE + "' " + args, cwd);
}

double json_number(const std::string& json, const std::string& pattern) {
    std::smatch m;
    if (!std::regex_search(json, m, std::regex(pattern))) return NAN;
    return std::stod(m[1]);
}

double info_number(const std::filesystem::path& dir, const std::string& model, const std::string& key) {
    const RunResult info = run_strata("info " + model + " --json", dir);
    if (info.exit_code != 0) return NAN;
    return json_number(info.out, "\"" + key + "\": ([0-9.eE+-]+)");
}

}  // namespace strata::test
