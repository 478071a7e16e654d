// Resolution of file names written in scripts (surface_mesh { file = candy.obj }).
// A relative name is looked up, in order, in the directory of the script that
// names it, then in each search directory (-I DIR, then STRATA_PATH entries).
#pragma once
#include <string>
#include <vector>

namespace strata::lang {

enum class ResolveStatus { Found, Missing, NotAFile };

struct ResolveResult {
    ResolveStatus status = ResolveStatus::Missing;
    std::string path;                // absolute, normalized (Found, NotAFile)
    std::vector<std::string> tried;  // every candidate looked at, in order
};

// `base_dir` is the directory of the naming script ("" means the working directory).
ResolveResult resolve_input_file(const std::string& name, const std::string& base_dir,
                                 const std::vector<std::string>& search_dirs);

// An absolute, normalized form of an output path, relative to the working directory.
std::string absolute_output_path(const std::string& name);

// The directory holding `script_path`, absolute ("" for a script with no file).
std::string script_directory(const std::string& script_path);

// -I directories followed by the colon-separated entries of $STRATA_PATH
// (empty entries skipped).
std::vector<std::string> search_path(const std::vector<std::string>& include_dirs);

}  // namespace strata::lang
