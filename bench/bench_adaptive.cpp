// Adaptive lattice vs the uniform default (warped BCC) at equal interface
// error (issue 6: "adaptive meshes <= 40 % of the uniform tet count at equal
// interface error").
//
//   bench_adaptive [adaptive_cells=96] [uniform_cells=32,40,...] [levels=3,4,5] [accuracies=0,0.02,0.05] [scene=spheres]
//
// scene = spheres: three nested spheres r = 1, 0.8, 0.5 (one volume, interior
// layers) on [-1.1, 1.1]^3; the interface error is the distance from the
// model's interfaces (triangle corners, edge midpoints, centroids) to the
// true spheres. scene = armadillo: the layered armadillo of bench_quality
// (../shared/data), error |d(p) - level| with d the exact mesh distance, at
// the same samples; no volume error (no analytic volume). Both in absolute
// units (so rows at different resolutions compare): the sampled one-sided
// Hausdorff distance and the RMS. Uniform rows (LatticeKind::Bcc,
// warp 0.3: the default) are run at several resolutions; log(tets) and
// log(error) are fitted against log(cells) over them, and each adaptive
// row is compared with the uniform count the fit gives at the adaptive
// row's error ("fit"), and with the smallest uniform row in the run at least
// as accurate ("row"). Rows "+rep" are followed by the repair pass that
// `strata run` makes by default (improve_mesh repair mode, 12 .. 162 degrees,
// then the smoothing of the vertices on no interface).
// On the armadillo the largest error sits at features a few cells thick
// (fingers, ears), about half a cell at any uniform resolution; an adaptive
// model sampled finer with `accuracy` coarsens everywhere else.
//
// BENCH_WARP=x: LatticeOptions::warp for every row (default 0.3).
// BENCH_NO_FIT=1: every row without LatticeOptions::fit_interfaces (the
// interfaces as cut, as before session 14).
// BENCH_LATTICE=bisection|octree: the adaptive rows' background lattice
// (LatticeOptions::adaptive_lattice; default auto: the octree where
// `accuracy` coarsens interfaces); both: every adaptive row on each, in
// this process.
// BENCH_RR=1: each row's tets by volume (powers of 2 of h^3) with their
// mean radius ratio (Kuhn tets of one cell have h^3 / 6 and 0.717, BCC tets
// h^3 / 12 and 0.949; cut tets are smaller).
// BENCH_NO_COMPASS=1, BENCH_NO_SECOND_PASS=1: repair without its compass
// search or its second pass (ImproveOptions), as before session 11.
// BENCH_TARGET=N: the "+rep" rows simplified toward N tets instead of
// repaired, as `strata run --tets N` does (improve_mesh with target_tets,
// then the smoothing): to set simplifying a lattice against a coarser or
// adaptive lattice that has about N tets itself (docs/mesh-quality.md,
// "Getting N tets"). With BENCH_CHOOSE=1 each such row with accuracy 0 is
// followed by the same row meshed by mesh_lattice_for_count (the accuracy
// chosen for N, as `strata run` does with mesher = adaptive, tets = N and no
// accuracy), and the ratio of their seconds.
// BENCH_SAVE=DIR: write each repaired row's model to DIR/LABEL_CELLS.vtu
// (to look at what repair left).
// BENCH_WORST=1: each time a row's largest error grows, print the point,
// its interface, its triangle's edges (in h) and the sampled field there
// (trilinear): is the error the samples' or the mesh's?
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_scene.h"
#include "runtime/grid_field.h"
#include "runtime/implicit_fields.h"
#include "runtime/lattice_for_count.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/model_io.h"
#include "runtime/model_check.h"
#include "runtime/odt_smoothing.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "bench/bench_timing.h"

namespace {
using namespace strata;

struct Row {
    std::string label;
    int cells = 0;
    double h = 0;
    std::size_t tets = 0;
    double seconds = 0, min_dih = 0, max_dih = 0, mean_rr = 0, vol_err = 0, hausdorff = 0, rms = 0;
    std::size_t below12 = 0;
    bool conforming = false;
};

// What is meshed and how its error is measured.
struct Subject {
    Scene scene;
    // |distance to the true interface| at point p of the interface between
    // materials a and b (b == kNoMaterial: the outer surface)
    std::function<double(const Vec3& p, MaterialId a, MaterialId b)> error;
    std::function<double(const std::vector<double>& volumes)> volume_error;  // null: none known
};

Subject spheres() {
    Subject s;
    s.scene = bench::nested_spheres();
    s.error = [](const Vec3& p, MaterialId a, MaterialId b) {
        const double R = b == kNoMaterial ? 1.0 : ((a == 2 || b == 2) ? 0.5 : 0.8);
        return std::abs(length(p) - R);
    };
    s.volume_error = [](const std::vector<double>& vol) {
        const double want[3] = {4.0 / 3 * M_PI * (1 - 0.512), 4.0 / 3 * M_PI * (0.512 - 0.125), 4.0 / 3 * M_PI * 0.125};
        double e = 0;
        for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(vol[i] - want[i]) / want[i]);
        return e;
    };
    return s;
}

Subject armadillo(const std::string& path) {
    auto model = std::make_shared<bench::LayeredMesh>(bench::layered_armadillo(path));
    Subject s;
    s.scene = model->scene;
    s.error = [model](const Vec3& p, MaterialId, MaterialId b) {
        return std::abs(model->field->eval(p) - (b == kNoMaterial ? 0.0 : -model->skin));
    };
    return s;
}

Row measure(const Subject& subject, const std::string& label, int cells, LatticeOptions lo, bool repair,
            double accuracy_h = -1, bool choose = false) {
    const MaterialTable& mt = subject.scene.materials;
    SamplingOptions so;
    so.resolution = cells;
    if (lo.adaptive) so.tets_per_cell = 0, lo.max_memory = so.max_memory;  // as `strata run` does
    if (const char* w = std::getenv("BENCH_WARP")) lo.warp = std::atof(w);
    if (std::getenv("BENCH_NO_FIT")) lo.fit_interfaces = false;  // the interfaces as cut
    if (const char* l = std::getenv("BENCH_LATTICE"); l && lo.adaptive_lattice == AdaptiveLattice::Auto) {
        const std::string k = l;
        lo.adaptive_lattice = k == "octree" ? AdaptiveLattice::Octree : k == "bisection" ? AdaptiveLattice::Bisection : AdaptiveLattice::Auto;
    }
    SampledScene ss = sample_scene(subject.scene, so);
    Row r;
    r.label = label;
    r.cells = cells;
    r.h = ss.grid.h;
    if (accuracy_h >= 0) lo.adaptive_accuracy = accuracy_h * ss.grid.h;
    auto t0 = std::chrono::steady_clock::now();
    LatticeStats ls;
    CountSearch search;
    const std::size_t target = std::getenv("BENCH_TARGET") ? static_cast<std::size_t>(std::atol(std::getenv("BENCH_TARGET"))) : 0;
    TetModel m = choose ? mesh_lattice_for_count(ss, mt, lo, target, &ls, &search) : mesh_lattice(ss, mt, lo, &ls);
    if (choose)
        std::fprintf(stderr, "  %s: accuracy %.3g h chosen, %zu tets (%zu with every interface fine), %d lattices\n",
                     label.c_str(), search.accuracy / ss.grid.h, m.tets.size(), search.first_tets, search.lattices);
    if (const char* tg = std::getenv("BENCH_TARGET"); repair && tg) {
        // as `strata run --tets N` does: the paper's loop toward N, then the smoothing
        ImproveOptions io;
        io.progress = false;
        io.length_scale = ss.grid.h;
        io.target_tets = static_cast<std::size_t>(std::atol(tg));
        const ImproveStats st = improve_mesh(m, io);
        std::fprintf(stderr, "  %s simplified %zu -> %zu (target %zu%s), %d passes, tol %.2f h, %.2f s\n", label.c_str(),
                     st.tets_before, st.tets_after, io.target_tets, st.target_met ? "" : ", not met", st.passes,
                     st.final_interface_tolerance, st.seconds);
        smooth_interior_vertices(m);
    } else if (repair) {
        ImproveOptions io = default_repair_options(ss.grid.h);  // as `strata run` repairs
        if (std::getenv("BENCH_NO_COMPASS")) io.repair_compass_search = false;
        if (std::getenv("BENCH_NO_SECOND_PASS")) io.repair_second_pass_tolerance = 0;
        const ImproveStats st = repair_with_tolerance_ladder(m, io, coarsened_repair_tolerance(ls.min_accuracy, ss.grid.h));
        std::fprintf(stderr, "  %s repaired at %.2f h (second pass %.2f h): %zu -> %zu bad, min %.2f deg, %.2f s\n",
                     label.c_str(), st.final_interface_tolerance, st.second_pass_tolerance, st.bad_before, st.bad_after,
                     st.min_dihedral_after, st.seconds);
        smooth_interior_vertices(m);  // as `strata run` ends its repair
        if (const char* dir = std::getenv("BENCH_SAVE")) {
            std::string name = label;
            for (char& c : name)
                if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.') c = '_';
            write_vtu(m, std::string(dir) + "/" + name + "_" + std::to_string(cells) + ".vtu");
        }
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.tets = m.tets.size();
    QualityStats q = measure_quality(m);
    r.min_dih = q.min_dihedral_deg, r.max_dih = q.max_dihedral_deg, r.mean_rr = q.mean_radius_ratio;
    r.below12 = count_tets_below_dihedral(m, 12.0);
    if (std::getenv("BENCH_RR")) {
        double sum[40] = {}, cnt[40] = {};
        for (int32_t t = 0; t < m.num_tets(); ++t) {
            const auto& T = m.tets[t];
            const double v = m.tet_volume(t) / (r.h * r.h * r.h);
            int b = std::clamp(static_cast<int>(std::floor(std::log2(std::max(v, 1e-12)))) + 20, 0, 39);
            sum[b] += tet_radius_ratio(m.positions[T[0]], m.positions[T[1]], m.positions[T[2]], m.positions[T[3]]);
            cnt[b] += 1;
        }
        for (int b = 0; b < 40; ++b)
            if (cnt[b]) std::fprintf(stderr, "  vol 2^%d h3: %8.0f tets, mean RR %.3f\n", b - 20, cnt[b], sum[b] / cnt[b]);
    }
    r.conforming = check_model(m).conforming();
    std::vector<double> vol(static_cast<std::size_t>(mt.size()), 0.0);
    for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
    r.vol_err = subject.volume_error ? subject.volume_error(vol) : NAN;
    double sum2 = 0;
    std::size_t n = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        for (const auto& t : s.mesh.triangles) {
            const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
            for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0}) {
                const double e = subject.error(p, s.a, s.b);
                if (std::getenv("BENCH_WORST") && e > r.hausdorff)
                    std::fprintf(stderr, "worst %.3g at (%.4f %.4f %.4f) iface %d|%d, edges %.2f %.2f %.2f h, sampled value %.4g\n",
                                 e, p.x, p.y, p.z, s.a, s.b, length(a - b) / r.h, length(b - c) / r.h, length(c - a) / r.h,
                                 trilinear(ss.grid, ss.volumes[0].values, p));
                r.hausdorff = std::max(r.hausdorff, e);
                sum2 += e * e;
                ++n;
            }
        }
    }
    r.rms = n ? std::sqrt(sum2 / n) : 0;
    return r;
}

void print(const Row& r, const std::string& vs) {
    std::printf("| %-22s | %4d | %8zu | %6.2f | %6.2f | %6.1f | %5zu | %5.3f | %6.3f %% | %.2e | %.2e | %-3s | %s\n",
                r.label.c_str(), r.cells, r.tets, r.seconds, r.min_dih, r.max_dih, r.below12, r.mean_rr, 100 * r.vol_err,
                r.hausdorff, r.rms, r.conforming ? "yes" : "NO", vs.c_str());
    std::fflush(stdout);
}

std::vector<double> parse(const char* s) {
    std::vector<double> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(std::atof(item.c_str()));
    return out;
}

// Least-squares line y = a + b x.
std::pair<double, double> fit(const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    return {(sy - b * sx) / n, b};
}

}  // namespace

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    const int cells = argc > 1 ? std::atoi(argv[1]) : 96;
    const std::vector<double> ucells = parse(argc > 2 ? argv[2] : "32,40,48,56,64,72");
    const std::vector<double> levels = parse(argc > 3 ? argv[3] : "3,4,5");
    const std::vector<double> accs = parse(argc > 4 ? argv[4] : "0,0.02,0.05");
    const std::string which = argc > 5 ? argv[5] : "spheres";
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (which == "armadillo" && !std::filesystem::exists(arm)) {
        std::printf("skipped: %s is absent\n", arm.c_str());
        return 0;
    }
    if (which != "armadillo" && which != "spheres") {
        std::fprintf(stderr, "bench_adaptive: scene is spheres or armadillo, not %s\n", which.c_str());
        return 64;
    }
    const Subject subject = which == "armadillo" ? armadillo(arm) : spheres();

    std::printf("| lattice                | cells|     tets |      s | min dih| max dih| <12 d | mean RR| vol err  | Hausdorff| RMS err  | conf | vs uniform BCC at equal Hausdorff: fit | row | at equal RMS\n");
    std::printf("|------------------------|------|----------|--------|--------|--------|-------|--------|----------|----------|----------|------|------\n");
    std::vector<Row> uni;
    for (double c : ucells) {
        LatticeOptions lo;
        lo.progress = false;
        uni.push_back(measure(subject, "uniform BCC (default)", static_cast<int>(c), lo, false));
        print(uni.back(), "");
    }
    std::vector<double> lx, le, lr, lt;
    for (const Row& u : uni)
        lx.push_back(std::log(u.cells)), le.push_back(std::log(u.hausdorff)), lr.push_back(std::log(u.rms)),
            lt.push_back(std::log(u.tets));
    const auto fe = fit(lx, le), fr = fit(lx, lr), ft = fit(lx, lt);
    std::printf("fit over the uniform rows: Hausdorff ~ cells^%.2f, RMS ~ cells^%.2f, tets ~ cells^%.2f\n", fe.second,
                fr.second, ft.second);
    auto compare = [&](const Row& a) {
        // uniform resolution with the adaptive row's error, by the fit
        const double x = (std::log(a.hausdorff) - fe.first) / fe.second;
        const double tets = std::exp(ft.first + ft.second * x);
        const Row* best = nullptr;
        for (const Row& u : uni)
            if (u.hausdorff <= a.hausdorff && (!best || u.tets < best->tets)) best = &u;
        // the same at equal RMS error
        const double xr = (std::log(a.rms) - fr.first) / fr.second;
        const double tets_r = std::exp(ft.first + ft.second * xr);
        char b[200], row[64] = "none as accurate";
        if (best) std::snprintf(row, sizeof row, "%5.1f %% of %d cells", 100.0 * a.tets / best->tets, best->cells);
        std::snprintf(b, sizeof b, "%5.1f %% of %.0f (%.0f cells) | %s | RMS: %5.1f %% (%.0f cells)", 100.0 * a.tets / tets,
                      tets, std::exp(x), row, 100.0 * a.tets / tets_r, std::exp(xr));
        return std::string(b);
    };
    // BENCH_LATTICE=both: each adaptive row on the bisection lattice, then on
    // the octree, in this process (the seconds compare)
    const char* which_lattice = std::getenv("BENCH_LATTICE");
    const bool both = which_lattice && std::string(which_lattice) == "both";
    for (double L : levels)
        for (double acc : accs)
            for (bool repair : {false, true})
                for (AdaptiveLattice kind : {AdaptiveLattice::Bisection, AdaptiveLattice::Octree}) {
                    if (!both && kind == AdaptiveLattice::Octree) continue;
                    LatticeOptions lo;
                    lo.progress = false;
                    lo.adaptive = true;
                    lo.adaptive_levels = static_cast<int>(L);
                    if (both) lo.adaptive_lattice = kind;
                    char label[64];
                    std::snprintf(label, sizeof label, "adaptive L%d %.2fh%s%s", static_cast<int>(L), acc,
                                  both ? (kind == AdaptiveLattice::Octree ? " oct" : " bis") : "", repair ? " +rep" : "");
                    Row a = measure(subject, label, cells, lo, repair, acc);
                    print(a, compare(a));
                    // BENCH_CHOOSE=1 with BENCH_TARGET: the row again with the
                    // accuracy chosen for the target (as `strata run` does for
                    // mesher = adaptive, tets = N and no accuracy), after the
                    // row it replaces: the ratio of their seconds is the gain
                    if (repair && acc == 0 && std::getenv("BENCH_TARGET") && std::getenv("BENCH_CHOOSE")) {
                        Row c = measure(subject, std::string(label) + " chosen", cells, lo, repair, acc, true);
                        print(c, compare(c));
                        std::printf("accuracy chosen for the target: %.2fx faster\n", a.seconds / c.seconds);
                    }
                }
    return 0;
}
