// Distance extension throughput: from a thin sphere band at 128^3 and 256^3,
// fast marching (runtime/fast_marching.h) and closest-point propagation
// (runtime/closest_point_transform.h, the band's closest points being the
// exact ones on the sphere) over the whole grid, against a brute-force
// baseline (the closed-form sphere distance at every vertex) in the same
// program. Reports wall and CPU seconds (getrusage: the machine is shared)
// and the accuracy of both.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <vector>

#include "runtime/closest_point_transform.h"
#include "bench/bench_timing.h"
#include "runtime/fast_marching.h"
#include "runtime/grid.h"

using namespace strata;

namespace {

using bench::cpu_seconds;
using bench::seconds_since;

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
    std::vector<float> v0 = v;
    const std::vector<std::uint8_t> known0 = known;
    t0 = std::chrono::steady_clock::now();
    double c0 = cpu_seconds();
    fast_march(g, v, known);
    double t_fm = seconds_since(t0);
    // CPU time too: on a shared machine it is steadier than the wall clock.
    double cpu_fm = cpu_seconds() - c0;

    // Closest points from the same band: each band vertex's nearest sphere point.
    std::vector<float> w = v0;
    std::vector<std::int32_t> site(g.size(), -1);
    std::vector<SurfacePoint> points;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                std::size_t idx = g.index(i, j, k);
                if (!known0[idx]) continue;
                Vec3 p = g.point(i, j, k), d = p - c;
                Vec3 q = c + d * (r / length(d)) - g.origin;
                site[idx] = static_cast<std::int32_t>(points.size());
                points.push_back({float(q.x), float(q.y), float(q.z)});
            }
    t0 = std::chrono::steady_clock::now();
    c0 = cpu_seconds();
    propagate_closest_points(g, w, known0, site, points);
    double t_cp = seconds_since(t0), cpu_cp = cpu_seconds() - c0;

    auto errors = [&](const std::vector<float>& a, double& max_err, double& mean_err) {
        max_err = 0;
        double sum = 0;
        for (std::size_t i = 0; i < g.size(); ++i) {
            double e = std::fabs(a[i] - exact[i]);
            max_err = std::max(max_err, e);
            sum += e;
        }
        mean_err = sum / g.size();
    };
    double fm_max, fm_mean, cp_max, cp_mean;
    errors(v, fm_max, fm_mean);
    errors(w, cp_max, cp_mean);
    std::printf("%d^3: %zu vertices (band %zu)\n"
                "  fast marching   %.3f s wall (%.2f Mvoxel/s), %.3f s cpu (%.2f Mvoxel/cpu-s)\n"
                "  closest points  %.3f s wall (%.2f Mvoxel/s), %.3f s cpu (%.2f Mvoxel/cpu-s)\n"
                "  exact sphere distance at every vertex %.4f s\n"
                "  ratio fast marching / closest points %.2fx wall, %.2fx cpu; fast marching / exact %.1fx\n"
                "  error vs exact: fast marching max %.3f h, mean %.4f h; closest points max %.2g h, mean %.2g h\n",
                n, g.size(), band, t_fm, g.size() / t_fm / 1e6, cpu_fm, g.size() / cpu_fm / 1e6, t_cp,
                g.size() / t_cp / 1e6, cpu_cp, g.size() / cpu_cp / 1e6, t_exact, t_fm / t_cp, cpu_fm / cpu_cp,
                t_fm / t_exact, fm_max / g.h, fm_mean / g.h, cp_max / g.h, cp_mean / g.h);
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
