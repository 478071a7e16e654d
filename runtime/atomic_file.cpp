#include "runtime/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <unistd.h>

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
    return (dir / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                   std::to_string(counter++)))
        .string();
}

void publish_temporary(const std::string& temporary, const std::string& path) {
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) {
        std::filesystem::remove(temporary, ec);
        throw RuntimeError(ErrorKind::Io, path + ": cannot move the finished file into place: " + ec.message());
    }
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill) {
    const std::string tmp = temporary_path_for(path);
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            throw RuntimeError(ErrorKind::CannotCreate,
                               path + ": cannot create the file (" + std::string(std::strerror(errno)) + ")");
        try {
            fill(out);
        } catch (...) {
            out.close();
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw;
        }
        out.flush();
        if (!out) {
            out.close();
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
            throw RuntimeError(ErrorKind::Io, path + ": write failed (disk full?)");
        }
    }
    publish_temporary(tmp, path);
}

}  // namespace strata
