// Fast marching throughput: a full march from a thin sphere band at 128^3 and
// 256^3, against a brute-force baseline (the closed-form sphere distance at
// every vertex) in the same program. Also reports the accuracy of the march.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "runtime/fast_marching.h"
#include "runtime/grid.h"

using namespace strata;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void run(int n) {
    Grid g;
    g.nx = g.ny = g.nz = n;
    g.h = 2.0 / (n - 1);
    g.origin = {-1, -1, -1};
    const Vec3 c{0.01, -0.02, 0.03};
    const double r = 0.5;

    // Baseline: exact distance at every vertex (one sqrt per vertex).
    auto t0 = std::chrono::steady_clock::now();
    std::vector<float> exact(g.size());
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) exact[g.index(i, j, k)] = static_cast<float>(length(g.point(i, j, k) - c) - r);
    double t_exact = seconds_since(t0);

    std::vector<float> v(g.size(), 0.f);
    std::vector<std::uint8_t> known(g.size(), 0);
    std::size_t band = 0;
    for (std::size_t i = 0; i < g.size(); ++i)
        if (std::fabs(exact[i]) <= g.h) {
            v[i] = exact[i];
            known[i] = 1;
            ++band;
        }
    t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    fast_march(g, v, known);
    double t_fm = seconds_since(t0);
    // CPU time too: on a shared machine it is steadier than the wall clock.
    double cpu_fm = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;

    double max_err = 0, sum_err = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
        double e = std::fabs(v[i] - exact[i]);
        max_err = std::max(max_err, e);
        sum_err += e;
    }
    std::printf("%d^3: %zu vertices (band %zu)\n  fast marching %.3f s wall (%.2f Mvoxel/s), %.3f s cpu (%.2f Mvoxel/cpu-s)\n"
                "  exact sphere distance at every vertex %.4f s; ratio fast marching / exact %.1fx\n"
                "  error vs exact: max %.3f h, mean %.4f h\n",
                n, g.size(), band, t_fm, g.size() / t_fm / 1e6, cpu_fm, g.size() / cpu_fm / 1e6, t_exact, t_fm / t_exact,
                max_err / g.h, sum_err / g.size() / g.h);
}

}  // namespace

// Usage: bench_fast_marching [N ...] (default: 128 256).
int main(int argc, char** argv) {
    if (argc > 1) {
        for (int a = 1; a < argc; ++a) run(std::atoi(argv[a]));
    } else {
        run(128);
        run(256);
    }
    return 0;
}
