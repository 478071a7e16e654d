// Graded lattice vs the uniform lattice it replaces: a cubic lattice of n^3
// vertices refined to lattice spacing near a sphere surface (radius r cells,
// centred), for several coarsest levels. Baseline: listing the uniform
// five-tets-per-cell decomposition (what the lattice mesher starts from),
// timed in the same program. Reports tets (and their ratio to 5 and 6 per
// cell), wall and CPU seconds, peak memory (each run in a forked child, so
// its VmHWM is its own), predicate calls.
//
//   bench_graded_lattice [n=257] [r=100] [levels=3,5,8] [threads=all]
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_timing.h"
#include "runtime/graded_lattice.h"

namespace {

using namespace strata;

long status_kb(const char* key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
    return 0;
}

// Runs f in a child process (so the peak memory is f's own) and returns
// the double it reports back through a pipe.
template <class F>
double in_child(F&& f) {
    std::fflush(stdout);
    int fd[2];
    if (pipe(fd) != 0) return 0;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        double x = f();
        std::fflush(stdout);
        if (write(fd[1], &x, sizeof x) != sizeof x) _exit(1);
        _exit(0);
    }
    close(fd[1]);
    double x = 0;
    if (read(fd[0], &x, sizeof x) != sizeof x) x = 0;
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return x;
}

// Five tets per cell (vertex order irrelevant here: only the cost of listing them).
std::vector<Tet> uniform_five(int n) {
    const int c = n - 1;
    std::vector<Tet> tets(static_cast<std::size_t>(c) * c * c * 5);
    tbb::parallel_for(0, c, [&](int k) {
        for (int j = 0; j < c; ++j)
            for (int i = 0; i < c; ++i) {
                int32_t q[8];
                for (int b = 0; b < 8; ++b) q[b] = (i + (b & 1)) + n * ((j + ((b >> 1) & 1)) + n * (k + ((b >> 2) & 1)));
                Tet* t = &tets[((static_cast<std::size_t>(k) * c + j) * c + i) * 5];
                if ((i + j + k) & 1) {
                    t[0] = {q[1], q[2], q[4], q[7]};
                    t[1] = {q[0], q[1], q[2], q[4]};
                    t[2] = {q[3], q[1], q[7], q[2]};
                    t[3] = {q[5], q[1], q[4], q[7]};
                    t[4] = {q[6], q[2], q[7], q[4]};
                } else {
                    t[0] = {q[0], q[3], q[5], q[6]};
                    t[1] = {q[1], q[0], q[5], q[3]};
                    t[2] = {q[2], q[0], q[3], q[6]};
                    t[3] = {q[4], q[0], q[6], q[5]};
                    t[4] = {q[7], q[3], q[6], q[5]};
                }
            }
    });
    return tets;
}

}  // namespace

int main(int argc, char** argv) {
    const int n = argc > 1 ? std::atoi(argv[1]) : 257;
    const double r = argc > 2 ? std::atof(argv[2]) : 100;
    std::vector<int> levels;
    {
        std::stringstream ss(argc > 3 ? argv[3] : "3,5,8");
        std::string item;
        while (std::getline(ss, item, ',')) levels.push_back(std::atoi(item.c_str()));
    }
    std::unique_ptr<tbb::global_control> threads;
    if (argc > 4)
        threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::atoi(argv[4]));
    const double c = 0.5 * (n - 1) + 0.3;  // off the lattice, so no vertex is exactly on the sphere
    const double cells = std::pow(n - 1.0, 3);
    std::printf("lattice %d^3 vertices (%.0f cells), sphere r = %g cells; uniform: 5/cell = %.0f, 6/cell = %.0f tets\n", n,
                cells, r, 5 * cells, 6 * cells);

    const double uni_s = in_child([&] {
        long base_kb = status_kb("VmRSS:");
        auto t0 = std::chrono::steady_clock::now();
        double cpu0 = bench::cpu_seconds();
        auto u = uniform_five(n);
        double s = bench::seconds_since(t0), cpu = bench::cpu_seconds() - cpu0;
        std::printf("%-16s %10zu tets  %6.3f s wall  %6.3f s cpu  peak +%5.0f MB\n", "uniform 5-tet", u.size(), s, cpu,
                    (status_kb("VmHWM:") - base_kb) / 1024.0);
        return s;
    });

    // Refine every tet that may meet the sphere: one meeting the surface has
    // every vertex within its longest edge of it.
    auto near = [&](const LatticeTet& t) {
        double longest = 0, closest = INFINITY;
        for (int a = 0; a < 4; ++a) {
            closest = std::min(closest, std::abs(std::hypot(t.v[a][0] - c, t.v[a][1] - c, t.v[a][2] - c) - r));
            for (int b = a + 1; b < 4; ++b)
                longest = std::max(longest, std::hypot(t.v[a][0] - t.v[b][0], t.v[a][1] - t.v[b][1], t.v[a][2] - t.v[b][2]));
        }
        return closest <= longest ? CellVerdict::Refine : CellVerdict::Keep;
    };
    for (int L : levels)
        in_child([&] {
            GradedLatticeOptions opt;
            opt.coarsest_level = L;
            GradedLatticeStats st;
            long base_kb = status_kb("VmRSS:");
            auto t0 = std::chrono::steady_clock::now();
            double cpu0 = bench::cpu_seconds();
            auto tets = graded_lattice_tets(n, n, n, near, opt, &st);
            double s = bench::seconds_since(t0), cpu = bench::cpu_seconds() - cpu0;
            long kb = status_kb("VmHWM:") - base_kb;
            const double got = static_cast<double>(tets.size());
            char label[64];
            std::snprintf(label, sizeof label, "graded L=%d", st.coarsest_level);
            std::printf("%-16s %10zu tets  %6.3f s wall  %6.3f s cpu  peak +%5.0f MB  = %.4f x 5/cell, %.4f x 6/cell; %.2fx uniform time\n",
                        label, tets.size(), s, cpu, kb / 1024.0, got / (5 * cells), got / (6 * cells), s / uni_s);
            std::printf("%-16s predicate calls %zu, bisections %zu, closure passes %zu; tets per level:", "", st.predicate_calls,
                        st.bisections, st.closure_passes);
            for (int l = 0; l <= st.coarsest_level; ++l) std::printf(" %d:%zu", l, st.per_level[l]);
            std::printf("\n");
            return s;
        });
    return 0;
}
