// ODT smoothing of the vertices on no interface (runtime/odt_smoothing.h),
// the last step of `strata run`'s repair: what it gains on the shape
// measures and what it costs next to the meshing it follows, in the same
// process.
//
//   bench_interior_smoothing [rows=spheres:30,spheres:40,armadillo:36,armadillo:48,armadillo:64,armadillo:144:0.2]
//
// A row is scene:cells[:accuracy in h] (an accuracy > 0 meshes adaptively).
// Each row is sampled, meshed (warped BCC, or the adaptive lattice) and
// repaired as `strata run` does; then smoothed. Columns: the repaired
// model's and the smoothed model's min / max dihedral, min / mean radius
// ratio and tets outside 12..162 degrees; the moves; the smoothing's
// seconds and their ratio to the sampling + meshing + repair before it.
// BENCH_NO_FIT=1: meshed without LatticeOptions::fit_interfaces.
// SW=n: n sweeps; BENCH_SETTLED=r: OdtSmoothingOptions::settled_radius_ratio
// (1: every vertex on no interface is tried).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_scene.h"
#include "bench/bench_timing.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/model_check.h"
#include "runtime/odt_smoothing.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"

namespace {
using namespace strata;

struct Shape {
    QualityStats q;
    std::size_t bad = 0;
};

Shape shape(const TetModel& m) {
    Shape s;
    s.q = measure_quality(m);
    s.bad = survey_bad_tets(m, kGoodMinDihedralDeg, kGoodMaxDihedralDeg).count;
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    std::stringstream rows(argc > 1 ? argv[1]
                                    : "spheres:30,spheres:40,armadillo:36,armadillo:48,armadillo:64,armadillo:144:0.2");
    std::printf("| scene     | cells | acc  |     tets | repaired: min / max dih, min / mean RR, bad | smoothed: min / max dih, min / mean RR, bad | moves / candidates | s (smoothing) | ÷ mesh + repair |\n");
    std::printf("|-----------|-------|------|----------|------|------|------|\n");
    std::string row;
    while (std::getline(rows, row, ',')) {
        std::stringstream rs(row);
        std::string which, cells_s, acc_s;
        std::getline(rs, which, ':');
        std::getline(rs, cells_s, ':');
        std::getline(rs, acc_s, ':');
        const int cells = std::atoi(cells_s.c_str());
        const double acc = acc_s.empty() ? 0 : std::atof(acc_s.c_str());
        Scene scene;
        if (which == "armadillo") {
            if (!std::filesystem::exists(arm)) {
                std::printf("| %s: skipped, %s is absent |\n", row.c_str(), arm.c_str());
                continue;
            }
            scene = bench::layered_armadillo(arm).scene;
        } else if (which == "spheres") {
            scene = bench::nested_spheres();
        } else {
            std::fprintf(stderr, "bench_interior_smoothing: scene is spheres or armadillo, not %s\n", which.c_str());
            return 64;
        }
        const auto t0 = std::chrono::steady_clock::now();
        SamplingOptions so;
        so.resolution = cells;
        LatticeOptions lo;
        lo.progress = false;
        if (std::getenv("BENCH_NO_FIT")) lo.fit_interfaces = false;  // the interfaces as cut
        if (acc > 0) lo.adaptive = true, so.tets_per_cell = 0, lo.max_memory = so.max_memory;
        const SampledScene ss = sample_scene(scene, so);
        if (acc > 0) lo.adaptive_accuracy = acc * ss.grid.h;
        LatticeStats ls;
        TetModel m = mesh_lattice(ss, scene.materials, lo, &ls);
        const ImproveOptions io = default_repair_options(ss.grid.h);  // as `strata run` repairs
        repair_with_tolerance_ladder(m, io, coarsened_repair_tolerance(ls.min_accuracy, ss.grid.h));
        const double before_s = bench::seconds_since(t0);
        const Shape a = shape(m);
        OdtSmoothingOptions oo;
        if (const char* x = std::getenv("SW")) oo.sweeps = std::atoi(x);
        if (const char* x = std::getenv("BENCH_SETTLED")) oo.settled_radius_ratio = std::atof(x);
        const OdtSmoothingStats st = smooth_interior_vertices(m, oo);
        const Shape b = shape(m);
        std::printf("| %-9s | %5d | %4.2f | %8d | %5.2f / %5.1f, %.3f / %.3f, %zu | %5.2f / %5.1f, %.3f / %.3f, %zu | %zu / %zu | %.3f | %.1f %% |\n",
                    which.c_str(), cells, acc, m.num_tets(), a.q.min_dihedral_deg, a.q.max_dihedral_deg,
                    a.q.min_radius_ratio, a.q.mean_radius_ratio, a.bad, b.q.min_dihedral_deg, b.q.max_dihedral_deg,
                    b.q.min_radius_ratio, b.q.mean_radius_ratio, b.bad, st.moves, st.candidates, st.seconds,
                    100 * st.seconds / before_s);
        std::fflush(stdout);
    }
}
