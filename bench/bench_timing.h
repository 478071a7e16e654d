// Wall and CPU clocks shared by the benchmarks (the machine is shared, so
// every bench reports CPU time beside wall time).
#pragma once
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>

#include "runtime/huge_pages.h"

namespace strata::bench {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// User + system CPU seconds of this process so far.
inline double cpu_seconds() {
    rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Memory as `strata run` has it (lang/cli/main.cpp): freed blocks kept for
// reuse. BENCH_RETURN_FREED=1 leaves glibc's defaults, to measure the gain.
inline void allocate_as_strata_run() {
    if (!std::getenv("BENCH_RETURN_FREED")) keep_freed_memory();
}

}  // namespace strata::bench
