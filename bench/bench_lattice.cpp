// Lattice mesher vs CGAL Mesh_3 on the same labelling: three nested spheres
// r = 1, 0.8, 0.5 (three materials). Each side runs in a forked child so its
// peak memory (VmHWM) is its own; both may use every core (TBB).
//
//   bench_lattice [cells] [cgal_cell_size]
//
// cells: lattice cells along the box [-1.1, 1.1] (default 78, about 1 M tets);
// cgal_cell_size: Mesh_3 cell size bound (default 0.028, chosen so CGAL makes
// a comparable number of tets). Reports tets, seconds, tets/s, peak bytes and
// min/max dihedral angles of each, and the ratios.
#define CGAL_LINKED_WITH_TBB 1
#define CGAL_CONCURRENT_MESH_3 1
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/make_mesh_3.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/info.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "bench/bench_timing.h"

// CGAL's concurrent containers allocate through tbb::scalable_allocator;
// bench targets do not link libtbbmalloc, so route it to malloc.
extern "C" void* scalable_malloc(std::size_t n) { return std::malloc(n); }
extern "C" void scalable_free(void* p) { std::free(p); }

namespace {

using namespace strata;

struct Result {
    double tets = 0, seconds = 0, cpu_seconds = 0, peak_bytes = 0, base_bytes = 0, min_dihedral = 0, max_dihedral = 0;
    double volume[3] = {0, 0, 0};
    char error[200] = {0};
};

long status_kb(const char* key) {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
    return 0;
}

// Resets the peak to the current RSS (Linux >= 4.0), so VmHWM measures the phase.
void reset_peak() {
    std::ofstream("/proc/self/clear_refs") << "5";
}

double cpu_now() {
    rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

int label_of(double r) { return r < 0.5 ? 3 : (r < 0.8 ? 2 : (r < 1.0 ? 1 : 0)); }

template <class Job>
Result in_child(Job job) {
    int fd[2];
    if (pipe(fd) != 0) return {};
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        Result r;
        try {
            r = job();
        } catch (const std::exception& e) {
            std::snprintf(r.error, sizeof r.error, "%s", e.what());
        }
        ssize_t w = write(fd[1], &r, sizeof r);
        (void)w;
        _exit(0);
    }
    close(fd[1]);
    Result r;
    ssize_t n = read(fd[0], &r, sizeof r);
    close(fd[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    if (n != sizeof r) std::snprintf(r.error, sizeof r.error, "child failed (status %d)", st);
    return r;
}

Result run_lattice(int cells) {
    SampledScene s;
    Grid& g = s.grid;
    g.h = 2.2 / cells;
    g.nx = g.ny = g.nz = cells + 1;
    g.origin = Vec3{-1.1, -1.1, -1.1};
    SampledVolume v;
    v.name = "planet";
    v.values.resize(g.size());
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) v.values[g.index(i, j, k)] = static_cast<float>(length(g.point(i, j, k)) - 1.0);
    auto sub = [](MaterialId m) {
        Substance x;
        x.material = m;
        return x;
    };
    v.ranges = {{-INFINITY, -0.5, sub(2)}, {-0.5, -0.2, sub(1)}, {-0.2, 0.0, sub(0)}};
    s.volumes.push_back(std::move(v));
    MaterialTable mt;
    for (const char* n : {"crust", "mantle", "core"}) {
        Material m;
        m.name = n;
        mt.add(m);
    }
    Result r;
    r.base_bytes = status_kb("VmRSS:") * 1024.0;
    reset_peak();
    LatticeOptions o;
    o.progress = false;
    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpu_now();
    TetModel model = mesh_lattice(s, mt, o);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpu_seconds = cpu_now() - c0;
    r.peak_bytes = status_kb("VmHWM:") * 1024.0 - r.base_bytes;
    r.tets = model.num_tets();
    QualityStats q = measure_quality(model);
    r.min_dihedral = q.min_dihedral_deg;
    r.max_dihedral = q.max_dihedral_deg;
    for (int32_t t = 0; t < model.num_tets(); ++t) r.volume[model.tet_material[t]] += model.tet_volume(t);
    ModelCheck c = check_model(model);
    if (!c.conforming()) std::snprintf(r.error, sizeof r.error, "not conforming: %s", c.summary().c_str());
    return r;
}

Result run_cgal(double cell_size) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Domain = CGAL::Labeled_mesh_domain_3<K>;
    using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Parallel_tag>::type;
    using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
    using Criteria = CGAL::Mesh_criteria_3<Tr>;
    namespace params = CGAL::parameters;
    Result r;
    r.base_bytes = status_kb("VmRSS:") * 1024.0;
    reset_peak();
    auto t0 = std::chrono::steady_clock::now();
    double c0 = cpu_now();
    std::function<int(const K::Point_3&)> label = [](const K::Point_3& p) {
        return label_of(std::sqrt(CGAL::to_double(p.x() * p.x() + p.y() * p.y() + p.z() * p.z())));
    };
    Domain domain(label, K::Sphere_3(CGAL::ORIGIN, 1.2 * 1.2), 1e-6);
    Criteria criteria(params::facet_angle = 25, params::facet_size = cell_size, params::facet_distance = cell_size / 20,
                      params::cell_radius_edge_ratio = 3, params::cell_size = cell_size);
    // CGAL's default pipeline: refinement, then sliver perturbation and exudation
    C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpu_seconds = cpu_now() - c0;
    r.peak_bytes = status_kb("VmHWM:") * 1024.0 - r.base_bytes;
    r.tets = static_cast<double>(c3t3.number_of_cells_in_complex());
    double dmin = 1e9, dmax = -1e9;
    for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
        Vec3 p[4];
        for (int i = 0; i < 4; ++i) {
            auto q = c->vertex(i)->point().point();
            p[i] = Vec3{q.x(), q.y(), q.z()};
        }
        if (signed_volume(p[0], p[1], p[2], p[3]) < 0) std::swap(p[2], p[3]);
        double ang[6];
        tet_dihedral_angles(p[0], p[1], p[2], p[3], ang);
        for (double a : ang) dmin = std::min(dmin, a), dmax = std::max(dmax, a);
        int sub = c3t3.subdomain_index(c);
        if (sub >= 1 && sub <= 3) r.volume[sub - 1] += std::abs(signed_volume(p[0], p[1], p[2], p[3]));
    }
    r.min_dihedral = dmin * 180 / M_PI;
    r.max_dihedral = dmax * 180 / M_PI;
    return r;
}

void print(const char* name, const Result& r) {
    if (r.error[0]) std::printf("%-8s ERROR: %s\n", name, r.error);
    const double ball[3] = {4.0 / 3 * M_PI * (1 - 0.512), 4.0 / 3 * M_PI * (0.512 - 0.125), 4.0 / 3 * M_PI * 0.125};
    double err = 0;
    for (int i = 0; i < 3; ++i) err = std::max(err, std::abs(r.volume[i] - ball[i]) / ball[i]);
    std::printf("%-8s %10.0f tets %8.2f s (cpu %6.2f s) %10.0f tets/s  peak %7.1f MB (%6.1f B/tet)  dihedral %6.2f..%6.2f deg  "
                "max volume error %.3f%%\n",
                name, r.tets, r.seconds, r.cpu_seconds, r.tets / r.seconds, r.peak_bytes / 1e6, r.peak_bytes / std::max(1.0, r.tets),
                r.min_dihedral, r.max_dihedral, 100 * err);
}

}  // namespace

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    int cells = argc > 1 ? std::atoi(argv[1]) : 78;
    double cgal_size = argc > 2 ? std::atof(argv[2]) : 0.028;
    std::printf("three nested spheres, %d threads; lattice %d^3 cells, CGAL cell size %g\n",
                tbb::info::default_concurrency(), cells, cgal_size);
    Result a = in_child([&] { return run_lattice(cells); });
    print("lattice", a);
    Result b = in_child([&] { return run_cgal(cgal_size); });
    print("CGAL", b);
    if (a.seconds > 0 && b.seconds > 0 && !a.error[0] && !b.error[0])
        std::printf("ratio    lattice/CGAL: %.1fx tets/s (wall), %.1fx tets per cpu-second, %.2fx peak bytes per tet\n",
                    (a.tets / a.seconds) / (b.tets / b.seconds), (a.tets / a.cpu_seconds) / (b.tets / b.cpu_seconds),
                    (a.peak_bytes / a.tets) / (b.peak_bytes / b.tets));
    return (a.error[0] || b.error[0]) ? 1 : 0;
}
