// Throughput of the default lattice pipeline (sample_scene + mesh_lattice,
// warped BCC lattice) on the three nested spheres of bench_quality and the
// layered armadillo: best and median wall seconds of several runs, tets per
// second, and a hash of the whole model (positions, tets, materials,
// neighbours, boundary) computed at every thread count tried, so a speed-up
// can be checked to leave the output unchanged and independent of threads.
//
// Only the first run of a process meets fresh memory (later ones reuse what
// the allocator kept), as bench_quality's single run does: for its figures
// run with runs = 1 several times and take the best.
//
//   bench_lattice_speed [runs] [cells...]      (cells < 0: armadillo at -cells)
//   default: 5 runs, spheres at 30 and 60 cells, armadillo at 36 cells
// BENCH_SPEED_THREADS=1,2 (default: 1 and the machine's concurrency).
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_scene.h"
#include "bench/bench_timing.h"
#include "runtime/implicit_fields.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/sampled_scene.h"

namespace {
using namespace strata;
using bench::mat;
using bench::table;

// FNV-1a over raw bytes.
struct Hash {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, std::size_t n) {
        const unsigned char* c = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
    }
    template <class T>
    void vec(const std::vector<T>& v) {
        const std::size_t n = v.size();
        bytes(&n, sizeof n);
        if (n) bytes(v.data(), n * sizeof(T));
    }
};

uint64_t model_hash(const TetModel& m) {
    Hash h;
    h.vec(m.positions);
    h.vec(m.tets);
    h.vec(m.tet_material);
    h.vec(m.neighbors);
    h.vec(m.colors);
    for (const BoundaryTriangle& b : m.boundary) {
        h.bytes(&b.tet, sizeof b.tet);
        h.bytes(&b.face, sizeof b.face);
        h.bytes(b.v.data(), sizeof b.v);
        h.bytes(b.normal.data(), sizeof b.normal);
        h.bytes(b.uv.data(), sizeof b.uv);
    }
    return h.h;
}

Scene spheres() { return bench::nested_spheres(); }

Scene armadillo(const std::string& path) { return bench::layered_armadillo(path).scene; }

void run(const std::string& name, const Scene& scene, int cells, int runs, const std::vector<int>& threads) {
    SamplingOptions so;
    so.resolution = cells;
    LatticeOptions lo;
    lo.progress = false;
    for (int nt : threads) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(nt));
        std::vector<double> wall, sample, cpu;
        long faults = 0;
        std::size_t tets = 0;
        uint64_t hash = 0;
        for (int r = 0; r < runs; ++r) {
            rusage u0;
            getrusage(RUSAGE_SELF, &u0);
            const double c0 = bench::cpu_seconds();
            auto t0 = std::chrono::steady_clock::now();
            SampledScene ss = sample_scene(scene, so);
            const double ts = bench::seconds_since(t0);
            TetModel m = mesh_lattice(ss, scene.materials, lo);
            wall.push_back(bench::seconds_since(t0));
            cpu.push_back(bench::cpu_seconds() - c0);
            rusage u1;
            getrusage(RUSAGE_SELF, &u1);
            if (r == 0) faults = u1.ru_minflt - u0.ru_minflt;
            sample.push_back(ts);
            tets = m.tets.size();
            const uint64_t h = model_hash(m);
            if (r > 0 && h != hash) std::printf("  !! run %d gave a different model\n", r);
            hash = h;
        }
        std::vector<double> sorted = wall;
        std::sort(sorted.begin(), sorted.end());
        const double best = sorted.front(), median = sorted[sorted.size() / 2];
        std::printf("%-10s %4d cells  %d thr  %9zu tets  best %7.4f s (sampling %6.4f, cpu %7.4f s)  median %7.4f s  "
                    "%6.2f Mtets/s  first run %ld page faults  hash %016llx\n",
                    name.c_str(), cells, nt, tets, best, *std::min_element(sample.begin(), sample.end()),
                    *std::min_element(cpu.begin(), cpu.end()), median, tets / best * 1e-6, faults,
                    static_cast<unsigned long long>(hash));
        std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    std::vector<int> cells;
    for (int i = 2; i < argc; ++i) cells.push_back(std::atoi(argv[i]));
    if (cells.empty()) cells = {30, 60, -36};
    std::vector<int> threads;
    if (const char* e = std::getenv("BENCH_SPEED_THREADS")) {
        std::stringstream s(e);
        std::string t;
        while (std::getline(s, t, ',')) threads.push_back(std::max(1, std::atoi(t.c_str())));
    } else {
        threads = {1, tbb::info::default_concurrency()};
    }
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    for (int c : cells) {
        if (c > 0) run("spheres", spheres(), c, runs, threads);
        else if (std::filesystem::exists(arm)) run("armadillo", armadillo(arm), -c, runs, threads);
        else std::printf("(armadillo skipped: %s not found)\n", arm.c_str());
    }
    return 0;
}
