// Atomic output files: write next to the target under a temporary name,
// then rename over it, so a failed or interrupted run never leaves a
// half-written model behind. Writers that produce bytes use AtomicOutput
// (runtime/atomic_output.h); this header adapts it to std::ostream writers
// and to libraries that can only write by file name (OpenVDB).
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace strata {

// Calls fill(stream) on a temporary file beside `path`, then renames it to
// `path`. Throws RuntimeError: CannotCreate if the temporary file cannot be
// created (missing folder, no permission), Io if writing or renaming fails.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& fill);

// For libraries that write by file name: a unique temporary name beside
// `path` (checked to be creatable), and the rename that publishes it.
std::string temporary_path_for(const std::string& path);
void publish_temporary(const std::string& temporary, const std::string& path);

}  // namespace strata
