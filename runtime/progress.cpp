#include "runtime/progress.h"

#include <unistd.h>

#include <cstdio>

namespace strata {
namespace {
std::atomic<int> g_enabled{-1};  // -1: decide by isatty
bool enabled() {
    int e = g_enabled.load();
    if (e < 0) return isatty(STDERR_FILENO) != 0;
    return e != 0;
}
}  // namespace

void Progress::set_enabled(bool on) { g_enabled = on ? 1 : 0; }

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total ? total : 1), start_(std::chrono::steady_clock::now()), active_(enabled()) {}

Progress::~Progress() {
    if (active_) draw(true);
}

void Progress::advance(std::size_t n) {
    std::size_t done = done_.fetch_add(n) + n;
    if (!active_) return;
    long long now = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start_).count();
    long long last = last_draw_ms_.load();
    if (now - last < 100 && done < total_) return;
    if (last_draw_ms_.compare_exchange_strong(last, now)) draw(false);
}

void Progress::draw(bool final) {
    double f = std::min(1.0, static_cast<double>(done_.load()) / static_cast<double>(total_));
    if (final) f = 1.0;
    int width = 30, filled = static_cast<int>(f * width);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fprintf(stderr, "\r%-12s [%.*s%*s] %3d%% %6.1fs%s", label_.c_str(), filled,
                 "==============================", width - filled, "", static_cast<int>(f * 100), secs,
                 final ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace strata
