#include "runtime/errors.h"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace strata {
namespace {
void default_sink(const std::string& message) { std::fprintf(stderr, "strata: warning: %s\n", message.c_str()); }
std::atomic<void (*)(const std::string&)> g_sink{default_sink};
std::mutex g_mutex;
}  // namespace

void warn(const std::string& message) {
    std::lock_guard<std::mutex> lock(g_mutex);
    g_sink.load()(message);
}

void set_warning_sink(void (*sink)(const std::string&)) { g_sink = sink ? sink : default_sink; }

}  // namespace strata
