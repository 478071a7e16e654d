// A progress bar on stderr, shown only when stderr is a terminal (and not
// under -q). Thread-safe: workers call advance() from TBB tasks.
#pragma once
#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>

namespace strata {

class Progress {
public:
    Progress(std::string label, std::size_t total);
    ~Progress();  // finishes the line
    void advance(std::size_t n = 1);
    static void set_enabled(bool enabled);  // -q disables; default: isatty(stderr)

private:
    void draw(bool final);
    std::string label_;
    std::size_t total_;
    std::atomic<std::size_t> done_{0};
    std::atomic<long long> last_draw_ms_{0};
    std::chrono::steady_clock::time_point start_;
    bool active_;
};

}  // namespace strata
