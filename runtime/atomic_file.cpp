#include "runtime/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <sstream>
#include <system_error>

#include "runtime/atomic_output.h"
#include "runtime/errors.h"

namespace strata {

std::string temporary_path_for(const std::string& path) {
    namespace fs = std::filesystem;
    static std::atomic<unsigned> counter{0};
    fs::path target(path);
    fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw RuntimeError(ErrorKind::CannotCreate, path + ": cannot create the file: folder '" + dir.string() +
                                                        "' does not exist");
    std::string name = ".";  // appended, not concatenated: GCC 12's -Wrestrict misfires on "." + string
    name.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid()));
    name.append("_").append(std::to_string(counter++));
    return (dir / name).string();
}

void publish_temporary(const std::string& temporary, const std::string& path) {
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) {
        std::filesystem::remove(temporary, ec);
        throw RuntimeError(ErrorKind::Io, path + ": cannot move the finished file into place: " + ec.message());
    }
}

// Stream writers fill a buffer; AtomicOutput (temp file, fsync, rename) publishes it.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
    std::ostringstream buffer;
    fill(buffer);
    AtomicOutput out(path);
    out << buffer.view();
    out.commit();
}

}  // namespace strata
