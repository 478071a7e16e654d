#include "lang/paths.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace strata::lang {
namespace fs = std::filesystem;

namespace {
std::string normal_absolute(const fs::path& p) {
    std::error_code ec;
    fs::path a = fs::absolute(p, ec);
    if (ec) a = p;
    return a.lexically_normal().string();
}
}  // namespace

ResolveResult resolve_input_file(const std::string& name, const std::string& base_dir,
                                 const std::vector<std::string>& search_dirs) {
    ResolveResult r;
    std::vector<fs::path> candidates;
    fs::path n(name);
    if (n.is_absolute()) {
        candidates.push_back(n);
    } else {
        candidates.push_back(base_dir.empty() ? n : fs::path(base_dir) / n);
        for (auto& d : search_dirs) candidates.push_back(fs::path(d) / n);
    }
    std::string first_not_file;
    for (auto& c : candidates) {
        std::string abs = normal_absolute(c);
        r.tried.push_back(abs);
        std::error_code ec;
        auto st = fs::status(abs, ec);
        if (ec || !fs::exists(st)) continue;
        if (fs::is_directory(st)) {
            if (first_not_file.empty()) first_not_file = abs;
            continue;
        }
        r.status = ResolveStatus::Found;
        r.path = abs;
        return r;
    }
    if (!first_not_file.empty()) {
        r.status = ResolveStatus::NotAFile;
        r.path = first_not_file;
    }
    return r;
}

std::string absolute_output_path(const std::string& name) { return normal_absolute(fs::path(name)); }

std::string script_directory(const std::string& script_path) {
    if (script_path.empty()) return "";
    return fs::path(normal_absolute(script_path)).parent_path().string();
}

std::vector<std::string> search_path(const std::vector<std::string>& include_dirs) {
    std::vector<std::string> out = include_dirs;
    if (const char* env = std::getenv("STRATA_PATH")) {
        std::string s = env;
        std::size_t start = 0;
        while (start <= s.size()) {
            std::size_t colon = s.find(':', start);
            if (colon == std::string::npos) colon = s.size();
            if (colon > start) out.push_back(s.substr(start, colon - start));
            start = colon + 1;
        }
    }
    return out;
}

}  // namespace strata::lang
