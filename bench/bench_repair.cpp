// Sliver repair (improve_mesh's repair mode) vs the lattice mesher and vs
// the quality-only improve_mesh loop, on the same model in the same run.
//
//   bench_repair [cells] [snap...]
//
// Model: three nested spheres r = 1, 0.8, 0.5 (one volume, interior
// layers), `cells` cells along [-1.1, 1.1] (default 40: ~300 k tets).
// Lattices: the mesher's defaults (the stress case: many slivers), and
// each `snap` given (default 0.1 0.2: snapping moves the interfaces through
// lattice vertices near them, which removes most slivers, as warping does).
// For each: the lattice's time and quality, then repair's (setup, total,
// write-back), its ratio to the lattice time, and the end-to-end tets/s.
// BENCH_REPAIR_IMPROVE=1 also runs the quality-only improve_mesh on the
// default lattice (minutes at 40 cells).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "runtime/implicit_fields.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/model_check.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"

namespace {

using namespace strata;

// CPU seconds of the process (all threads): a load-independent companion to the wall times
double cpu_now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Substance mat(MaterialId m) {
    Substance s;
    s.material = m;
    return s;
}

struct Measure {
    std::size_t tets = 0, under10 = 0, bad = 0;
    QualityStats q;
    bool conforming = false;
    double volume_error = 0, hausdorff_h = 0;
};

// Worst relative error of the three materials' volumes against the
// analytic shells, and the largest | |p| - r | over interface samples (in h).
Measure measure(const TetModel& m, double h) {
    Measure r;
    r.tets = m.tets.size();
    r.q = measure_quality(m);
    r.under10 = count_tets_below_dihedral(m, 10);
    for (const Tet& k : m.tets) {
        DihedralRange d = tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]);
        r.bad += d.min_deg < 12 || d.max_deg > 162;
    }
    r.conforming = check_model(m).conforming();
    const double want[3] = {4.0 / 3 * M_PI * (1 - 0.512), 4.0 / 3 * M_PI * (0.512 - 0.125), 4.0 / 3 * M_PI * 0.125};
    std::vector<double> vol(3, 0.0);
    for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
    for (int i = 0; i < 3; ++i) r.volume_error = std::max(r.volume_error, std::abs(vol[i] - want[i]) / want[i]);
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        const double rad = s.b == kNoMaterial ? 1.0 : (std::min(s.a, s.b) == 0 ? 0.8 : 0.5);
        for (const auto& t : s.mesh.triangles) {
            const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
            for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
                worst = std::max(worst, std::abs(length(p) - rad));
        }
    }
    r.hausdorff_h = worst / h;
    return r;
}

void header() {
    std::printf("| lattice  | step            |    tets | seconds | x lattice | k tets/s e2e | min dih | max dih | <10 deg | bad (<12/>162) | mean RR | conf | vol err | Hausdorff |\n");
    std::printf("|----------|-----------------|---------|---------|-----------|--------------|---------|---------|---------|----------------|---------|------|---------|-----------|\n");
}

void row(const std::string& lattice, const std::string& step, const Measure& m, double secs, double lattice_secs,
         double e2e_secs) {
    char ratio[32] = "", rate[32] = "";
    if (step != "lattice") std::snprintf(ratio, sizeof ratio, "%.2f", secs / lattice_secs);
    std::snprintf(rate, sizeof rate, "%.0f", m.tets / e2e_secs / 1000.0);
    std::printf("| %-8s | %-15s | %7zu | %7.3f | %9s | %12s | %7.2f | %7.1f | %7zu | %14zu | %7.3f | %4s | %6.3f %% | %7.3f h |\n",
                lattice.c_str(), step.c_str(), m.tets, secs, ratio, rate, m.q.min_dihedral_deg, m.q.max_dihedral_deg,
                m.under10, m.bad, m.q.mean_radius_ratio, m.conforming ? "yes" : "NO", m.volume_error * 100, m.hausdorff_h);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    const int cells = argc > 1 ? std::atoi(argv[1]) : 40;
    std::vector<double> snaps{0};
    if (argc > 2) {
        for (int i = 2; i < argc; ++i) snaps.push_back(std::atof(argv[i]));
    } else {
        snaps.push_back(0.1);
        snaps.push_back(0.2);
    }
    Scene scene;
    for (const char* n : {"crust", "mantle", "core"}) {
        Material m;
        m.name = n;
        scene.materials.add(m);
    }
    LayeredVolume v;
    v.name = "ball";
    v.field = make_sphere({0, 0, 0}, 1.0);
    v.interior = {LayerSpec{mat(0), 0.2, false}, LayerSpec{mat(1), 0.3, false}, LayerSpec{mat(2), 0, true}};
    scene.precedence.push_back(v);
    SamplingOptions so;
    so.resolution = cells;
    std::fprintf(stderr, "nested spheres, %d cells\n", cells);
    header();
    for (double snap : snaps) {
        auto t0 = std::chrono::steady_clock::now();
        SampledScene ss = sample_scene(scene, so);
        LatticeOptions lo;
        lo.progress = false;
        lo.snap = snap;
        TetModel lattice = mesh_lattice(ss, scene.materials, lo);
        const double lattice_secs = seconds_since(t0), h = ss.grid.h;
        char name[32];
        std::snprintf(name, sizeof name, snap > 0 ? "snap %.2f" : "default", snap);
        row(name, "lattice", measure(lattice, h), lattice_secs, lattice_secs, lattice_secs);
        for (double below : {12.0}) {
            TetModel m = lattice;
            ImproveOptions o;
            o.progress = false;
            o.length_scale = h;
            o.repair_below_dihedral_deg = below;
            auto t1 = std::chrono::steady_clock::now();
            const double c1 = cpu_now();
            ImproveStats st = improve_mesh(m, o);
            const double secs = seconds_since(t1), cpu = cpu_now() - c1;
            row(name, "+repair", measure(m, h), secs, lattice_secs, lattice_secs + secs);
            std::fprintf(stderr,
                         "  repair %s: bad %zu -> %zu, min dihedral %.2f -> %.2f, max %.1f -> %.1f; tries %zu, flips 23/32/22/44 %zu/%zu/%zu/%zu, "
                         "removals %zu, collapses %zu, smooths %zu; setup %.3f s, write %.3f s, total %.3f s (cpu %.3f s)\n",
                         name, st.bad_before, st.bad_after, st.min_dihedral_before, st.min_dihedral_after,
                         st.max_dihedral_before, st.max_dihedral_after, st.repair_tries, st.flips_23, st.flips_32,
                         st.flips_22, st.flips_44, st.edge_removals, st.collapses, st.smooths, st.setup_seconds,
                         st.write_seconds, st.seconds, cpu);
            // a second repair of the repaired model: what is left costs only the setup
            auto t2 = std::chrono::steady_clock::now();
            ImproveStats st2 = improve_mesh(m, o);
            std::fprintf(stderr, "  repair again: bad %zu -> %zu, %.3f s\n", st2.bad_before, st2.bad_after, seconds_since(t2));
        }
        if (snap == 0 && std::getenv("BENCH_REPAIR_IMPROVE")) {
            TetModel m = lattice;
            ImproveOptions o;
            o.progress = false;
            o.length_scale = h;
            auto t1 = std::chrono::steady_clock::now();
            improve_mesh(m, o);
            const double secs = seconds_since(t1);
            row(name, "+improve (qual)", measure(m, h), secs, lattice_secs, lattice_secs + secs);
        }
    }
    return 0;
}
