// Mesh quality and size: lattice vs lattice + improve_mesh vs TetGen vs
// CGAL Mesh_3, all in the same run.
//
//   bench_quality [cells] [armadillo_cells]     (0 skips that model)
//
// Models: three nested spheres r = 1, 0.8, 0.5 (one volume, interior layers)
// sampled with `cells` cells along the box [-1.1, 1.1] (default 40), and,
// if /work/shared/data/meshes/armadillo.obj exists, a layered armadillo
// (a skin of 0.03 over a core, armadillo_cells cells, default 48).
// For each mesher: tets, seconds, min/max dihedral, tets under 10 degrees,
// mean radius ratio, the worst material volume error (spheres: vs the
// analytic volumes; armadillo: vs the lattice model) and the distance from
// the interfaces to the true level sets (max over sampled interface points
// of |distance - level|; spheres: analytic, armadillo: exact mesh
// distance), in units of the lattice spacing h; throughput (tets per wall
// second) and its ratio to CGAL's tets/s in each of two configurations
// (columns /CGAL20 and /CGAL4).
//
// CGAL Mesh_3 (bench/cgal_labeled_mesh.h): a labelled function domain
// (spheres: the analytic radius; armadillo: trilinear interpolation of the
// same samples the lattice mesher cuts, labelled by the same layer ranges),
// every interface seeded, refinement, then perturb + exude, Parallel_tag
// (TBB, every core). facet_size = cell_size = s, facet angle 25, radius-edge
// 3, and facet_distance s/20 (tight, as in bench_lattice) or s/4 (the ratio
// of CGAL's example mesh_implicit_sphere.cpp): quality depends strongly on
// it on the armadillo. For each, s is searched so that the tet count
// matches the lattice+improve row's (up to BENCH_CGAL_RUNS runs, default 3,
// stopping within 5 %; BENCH_CGAL_SIZE=s runs once at s); the run nearest
// the count (marked *) is the reference of its ratio column. CGAL's tets are
// converted to a TetModel and measured by the same functions as ours. The
// armadillo's CGAL seconds include the sampling of the distance field (its
// input), as the lattice rows' do. CGAL's Parallel_tag refinement is not
// deterministic: counts vary by a few % from run to run.
//
// Environment: BENCH_QUALITY_NO_IMPROVE / _NO_SIMPLIFY / _NO_TETGEN / _NO_CGAL
// skip rows; BENCH_CGAL_MATCH=lattice matches CGAL to the lattice row (the
// default pipeline); BENCH_QUALITY_WORST=n prints the n worst tets of each row;
// BENCH_REPEAT=n reruns ours (the whole default pipeline; BENCH_PIPELINE=
// mesher: sampling and meshing only) and CGAL's reference sizes n times
// each, interleaved, for best and median rates (repeat_rates); experiments:
// BENCH_CGAL_RE / BENCH_CGAL_FA override CGAL's radius-edge
// bound and facet angle, BENCH_CGAL_EXACT=1 gives CGAL the exact mesh
// distance instead of the samples (armadillo; far slower); BENCH_NO_FIT=1
// meshes without LatticeOptions::fit_interfaces (the interfaces as cut).
#define CGAL_LINKED_WITH_TBB 1
#define CGAL_CONCURRENT_MESH_3 1
#include "bench/cgal_labeled_mesh.h"

#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "bench/bench_scene.h"
#include "runtime/implicit_fields.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/model_check.h"
#include "runtime/odt_smoothing.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "runtime/tetgen_mesher.h"
#include "bench/bench_timing.h"

// CGAL's concurrent containers allocate through tbb::scalable_allocator;
// bench targets do not link libtbbmalloc, so route it to malloc.
extern "C" void* scalable_malloc(std::size_t n) { return std::malloc(n); }
extern "C" void scalable_free(void* p) { std::free(p); }

namespace {

using namespace strata;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using bench::mat;
using bench::table;

struct Row {
    std::string model, mesher;
    std::size_t tets = 0;
    double seconds = 0;
    QualityStats q;
    std::size_t under10 = 0;
    bool conforming = false;
    double volume_error = NAN;  // worst relative material volume error
    double hausdorff_h = NAN;   // interface Hausdorff distance / h
    double vs_cgal[2] = {NAN, NAN};  // (tets/s) / CGAL's tets/s, per configuration, at the matched size
    double cgal_size = 0;            // CGAL rows: the size s run
    double tets_per_second() const { return seconds > 0 ? tets / seconds : NAN; }
};

// The true interfaces of the nested spheres: the interface between
// materials a and b (b = none: outer boundary) is the sphere of radius r.
double sphere_radius_of(MaterialId a, MaterialId b) {
    // materials: 0 crust (0.8..1), 1 mantle (0.5..0.8), 2 core (<0.5)
    if (b == kNoMaterial) return 1.0;
    if ((a == 0 && b == 1) || (a == 1 && b == 0)) return 0.8;
    if ((a == 1 && b == 2) || (a == 2 && b == 1)) return 0.5;
    return NAN;
}

// Max over sampled interface points (vertices, edge midpoints, centroids)
// of | |p| - r |: the distance from the mesh interface to the true sphere.
// (The other direction is bounded by this for a closed surface around the
// centre whose radial projection is onto; sphere meshes here are.)
double sphere_hausdorff(const TetModel& m) {
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        double r = sphere_radius_of(s.a, s.b);
        if (!std::isfinite(r)) return NAN;  // an interface that should not exist
        for (const auto& t : s.mesh.triangles) {
            const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
            for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
                worst = std::max(worst, std::abs(length(p) - r));
        }
    }
    return worst;
}

// Diagnostics (BENCH_QUALITY_WORST=n): the n worst tets by min dihedral,
// with how many of their vertices lie on interfaces and how many faces do.
void print_worst(const TetModel& m, int n) {
    std::vector<int> iface(m.num_vertices(), 0);
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) {
            int32_t o = m.neighbors[t][f];
            if (o >= 0 && m.tet_material[o] == m.tet_material[t]) continue;
            for (int i = 0; i < 3; ++i) iface[m.tets[t][kTetFaces[f][i]]] = 1;
        }
    std::vector<std::pair<double, int32_t>> w;
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        const Tet& k = m.tets[t];
        w.push_back({tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]).min_deg, t});
    }
    std::sort(w.begin(), w.end());
    for (int i = 0; i < n && i < static_cast<int>(w.size()); ++i) {
        int32_t t = w[i].second;
        const Tet& k = m.tets[t];
        int iv = 0, ifc = 0;
        for (int32_t v : k) iv += iface[v];
        double min_face_angle = 180;
        for (int f = 0; f < 4; ++f) {
            int32_t o = m.neighbors[t][f];
            bool on = o < 0 || m.tet_material[o] != m.tet_material[t];
            ifc += on;
            if (!on) continue;
            for (int i = 0; i < 3; ++i) {
                Vec3 a = m.positions[k[kTetFaces[f][i]]], b = m.positions[k[kTetFaces[f][(i + 1) % 3]]],
                     c = m.positions[k[kTetFaces[f][(i + 2) % 3]]];
                double ang = std::acos(std::clamp(dot(normalize(b - a), normalize(c - a)), -1.0, 1.0)) * 180 / M_PI;
                min_face_angle = std::min(min_face_angle, ang);
            }
        }
        DihedralRange d = tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]);
        std::fprintf(stderr, "    tet %d mat %d: dihedral %.2f..%.1f, solid %.4f, %d interface vertices, %d interface faces (min angle %.1f)\n", t,
                     m.tet_material[t], d.min_deg, d.max_deg,
                     tet_min_solid_angle(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]), iv, ifc, min_face_angle);
    }
}

// BENCH_TG="Y q1.414 d12 O4" overrides TetGen options (experiments).
TetgenOptions tetgen_env() {
    TetgenOptions o;
    o.progress = false;
    if (const char* e = std::getenv("BENCH_TG")) {
        std::string s = e;
        auto num = [&](char c, double& x) {
            auto p = s.find(c);
            if (p != std::string::npos) x = std::atof(s.c_str() + p + 1);
        };
        if (s.find('Y') != std::string::npos) o.preserve_surfaces = true;
        if (s.find('N') != std::string::npos) o.preserve_surfaces = false;
        if (s.find('R') != std::string::npos) o.remesh_surfaces = false;
        num('t', o.surface_tolerance);
        double opt = o.optimize_level;
        num('q', o.radius_edge);
        num('d', o.min_dihedral_deg);
        num('O', opt);
        o.optimize_level = static_cast<int>(opt);
    }
    return o;
}

Row measure(const std::string& model, const std::string& mesher, const TetModel& m, double seconds) {
    Row r;
    r.model = model;
    r.mesher = mesher;
    r.tets = m.tets.size();
    r.seconds = seconds;
    r.q = measure_quality(m);
    r.under10 = count_tets_below_dihedral(m, 10.0);
    r.conforming = check_model(m).conforming();
    if (const char* e = std::getenv("BENCH_QUALITY_WORST")) print_worst(m, std::atoi(e));
    return r;
}

std::string percent(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f %%", x * 100);
    return b;
}
std::string in_h(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3f h", x);
    return b;
}

void print(std::FILE* out, const Row& r) {
    char ratio[2][32] = {"-", "-"};
    for (int i = 0; i < 2; ++i)
        if (std::isfinite(r.vs_cgal[i])) std::snprintf(ratio[i], sizeof ratio[i], "%.3f", r.vs_cgal[i]);
    std::fprintf(out, "| %-10s | %-26s | %8zu | %7.2f | %7.2f | %7.1f | %7zu | %7.3f | %-4s | %7s | %9s | %8.0f | %7s | %7s |\n",
                 r.model.c_str(), r.mesher.c_str(), r.tets, r.seconds, r.q.min_dihedral_deg, r.q.max_dihedral_deg,
                 r.under10, r.q.mean_radius_ratio, r.conforming ? "yes" : "NO",
                 std::isfinite(r.volume_error) ? percent(r.volume_error).c_str() : "-",
                 std::isfinite(r.hausdorff_h) ? in_h(r.hausdorff_h).c_str() : "-", r.tets_per_second(), ratio[0], ratio[1]);
    std::fflush(out);
}

void header() {
    std::printf("| model      | mesher                     |     tets | seconds | min dih | max dih | <10 deg | mean RR | conf | vol err | Hausdorff |   tets/s | /CGAL20 | /CGAL4  |\n");
    std::printf("|------------|----------------------------|----------|---------|---------|---------|---------|---------|------|---------|-----------|----------|---------|---------|\n");
}

// One CGAL run at size s and facet distance ratio fd: the model and its wall seconds.
using CgalRun = std::function<TetModel(double s, double fd, double& seconds)>;

// The two CGAL configurations: facet_distance = s/20 (tight: bench_lattice's)
// and s/4 (the ratio of CGAL's own Mesh_3 example mesh_implicit_sphere.cpp).
struct CgalConfig {
    const char* tag;
    double facet_distance_ratio;
};
constexpr CgalConfig kCgalConfigs[2] = {{"/20", 1.0 / 20}, {"/4", 1.0 / 4}};

// CGAL sizes searched towards `target` tets: the first guess from the
// volume (CGAL made about V / (0.18 s^3) tets for size s on the spheres), then a secant step in log-log (clamped to
// exponents -1.5..-4, surface refinement makes it shallower than -3).
// Returns the index in `rows` of the run nearest the target, or -1.
long run_cgal_rows(const std::string& name, std::size_t target, double volume, const CgalRun& run, int config,
                   const std::function<void(Row&, const TetModel&)>& extra, std::vector<Row>& rows) {
    const CgalConfig& cfg = kCgalConfigs[config];
    int max_runs = 3;
    if (const char* e = std::getenv("BENCH_CGAL_RUNS")) max_runs = std::max(1, std::atoi(e));
    double s = std::cbrt(volume / (0.18 * static_cast<double>(target)));
    if (const char* e = std::getenv("BENCH_CGAL_SIZE")) s = std::atof(e), max_runs = 1;
    std::vector<std::pair<double, double>> tried;  // (s, tets)
    std::size_t best = rows.size();
    for (int run_i = 0; run_i < max_runs; ++run_i) {
        double secs = 0;
        TetModel m;
        try {
            m = run(s, cfg.facet_distance_ratio, secs);
        } catch (const std::exception& e) {
            std::printf("| %-10s | CGAL%s s=%.4f failed: %s\n", name.c_str(), cfg.tag, s, e.what());
            break;
        }
        char label[64];
        std::snprintf(label, sizeof label, "CGAL fd=s%s s=%.4f", cfg.tag, s);
        Row r = measure(name, label, m, secs);
        r.cgal_size = s;
        extra(r, m);
        print(stderr, r);
        rows.push_back(r);
        const double n = static_cast<double>(m.tets.size());
        if (best == rows.size() - 1 ||
            std::abs(std::log(n / target)) < std::abs(std::log(static_cast<double>(rows[best].tets) / target)))
            best = rows.size() - 1;
        tried.push_back({s, n});
        if (std::abs(n / target - 1) < 0.05) break;
        double k = -3;
        if (tried.size() >= 2) {
            auto [s1, n1] = tried[tried.size() - 2];
            k = std::log(n / n1) / std::log(s / s1);
            if (!std::isfinite(k)) k = -3;
            k = std::clamp(k, -4.0, -1.5);
        }
        s *= std::pow(static_cast<double>(target) / n, 1 / k);
    }
    if (best >= rows.size()) return -1;
    rows[best].mesher += " *";
    return static_cast<long>(best);
}

// The rest of `strata run`'s default pipeline after the lattice: repair
// (12..162 degrees, 0.05 h; only where the scan finds a bad tet) and the
// smoothing of the vertices on no interface. BENCH_PIPELINE=mesher leaves
// them out of the repeated runs below (sampling and meshing only, as before
// session 11).
void finish_as_strata_run(TetModel& m, double h) {
    if (const char* p = std::getenv("BENCH_PIPELINE"); p && std::string(p) == "mesher") return;
    const ImproveOptions io = default_repair_options(h);
    TetShapeScan scan = scan_tet_shapes(m, io.repair_below_dihedral_deg, io.repair_above_dihedral_deg);
    if (scan.bad() > 0) repair_with_tolerance_ladder(m, io, io.interface_tolerance);
    OdtSmoothingOptions so;
    so.measure_radius_ratio = false;  // as `strata run` smooths (it measures only for -v)
    smooth_interior_vertices(m, so, std::move(scan));
}

// BENCH_REPEAT=n: after the search, the default pipeline (`rerun`: its
// seconds and tet count: sampling, meshing, repair and smoothing, as
// `strata run` does) and CGAL at each reference size are run n more
// times each, interleaved (ours, CGAL s/20, CGAL s/4, ours, ...) so that they
// share the machine's moods; best and median rates of each, and the ratios
// best to best and median to median. (The table's single runs compare one
// run of each; CGAL's time varies up to 2x run to run, ours as much.)
void repeat_rates(const std::string& name, int n, const std::function<double(std::size_t&)>& rerun, const CgalRun& cgal,
                  const std::vector<Row>& rows, const long ref[2]) {
    std::vector<double> rate[3];
    for (int i = 0; i < n; ++i) {
        std::size_t tets = 0;
        const double secs = rerun(tets);
        rate[0].push_back(static_cast<double>(tets) / secs);
        for (int c = 0; c < 2; ++c) {
            if (ref[c] < 0) continue;
            double cs = 0;
            TetModel m = cgal(rows[ref[c]].cgal_size, kCgalConfigs[c].facet_distance_ratio, cs);
            rate[1 + c].push_back(static_cast<double>(m.tets.size()) / cs);
        }
    }
    auto best = [](std::vector<double> v) { return v.empty() ? double(NAN) : *std::max_element(v.begin(), v.end()); };
    auto median = [](std::vector<double> v) -> double {
        if (v.empty()) return NAN;
        std::sort(v.begin(), v.end());
        return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    };
    std::printf("%s, %d interleaved runs each (tets/s): lattice best %.0f, median %.0f", name.c_str(), n, best(rate[0]),
                median(rate[0]));
    for (int c = 0; c < 2; ++c)
        if (!rate[1 + c].empty())
            std::printf("; CGAL fd=s%s s=%.4f best %.0f, median %.0f: ours / CGAL best/best %.1fx, median/median %.1fx",
                        kCgalConfigs[c].tag, rows[ref[c]].cgal_size, best(rate[1 + c]), median(rate[1 + c]),
                        best(rate[0]) / best(rate[1 + c]), median(rate[0]) / median(rate[1 + c]));
    std::printf("\n");
}

void run_model(const std::string& name, const TetModel& lattice, double lattice_seconds, double h,
               const std::function<void(Row&, const TetModel&)>& extra, const CgalRun& cgal,
               const std::function<double(std::size_t&)>& rerun) {
    std::vector<Row> rows;
    auto add = [&rows](const Row& r) {
        print(stderr, r);
        rows.push_back(r);
    };
    Row base = measure(name, "lattice", lattice, lattice_seconds);
    extra(base, lattice);
    add(base);
    std::size_t improved_tets = lattice.tets.size();

    if (!std::getenv("BENCH_QUALITY_NO_IMPROVE")) {
        TetModel m = lattice;
        ImproveOptions o;
        o.progress = false;
        o.length_scale = h;
        if (const char* e = std::getenv("BENCH_TOL")) o.interface_tolerance = std::atof(e);
        auto t0 = std::chrono::steady_clock::now();
        ImproveStats st = improve_mesh(m, o);
        Row r = measure(name, "lattice+improve", m, lattice_seconds + seconds_since(t0));
        extra(r, m);
        add(r);
        improved_tets = m.tets.size();
        std::fprintf(stderr, "  improve: %zu -> %zu tets, flips 23/32/22/44 %zu/%zu/%zu/%zu, collapses %zu, smooths %zu, passes %d, %.2fs\n",
                     st.tets_before, st.tets_after, st.flips_23, st.flips_32, st.flips_22, st.flips_44, st.collapses,
                     st.smooths, st.passes, st.seconds);
    }
    if (!std::getenv("BENCH_QUALITY_NO_SIMPLIFY")) {
        TetModel m = lattice;
        ImproveOptions o;
        o.progress = false;
        o.length_scale = h;
        o.target_tets = lattice.tets.size() / 2;
        auto t0 = std::chrono::steady_clock::now();
        ImproveStats st = improve_mesh(m, o);
        Row r = measure(name, "lattice+improve 50%", m, lattice_seconds + seconds_since(t0));
        extra(r, m);
        add(r);
        std::fprintf(stderr, "  simplify: %zu -> %zu tets (target %zu, %s), flips 23/32/22/44 %zu/%zu/%zu/%zu, collapses %zu, smooths %zu, passes %d, tol %.3f h, %.2fs\n",
                     st.tets_before, st.tets_after, o.target_tets, st.target_met ? "met" : "NOT met", st.flips_23,
                     st.flips_32, st.flips_22, st.flips_44, st.collapses, st.smooths, st.passes,
                     st.final_interface_tolerance, st.seconds);
    }
    if (!std::getenv("BENCH_QUALITY_NO_TETGEN")) {
        struct Variant {
            const char* label;
            bool remesh, improve;
        };
        for (const Variant& v : {Variant{"tetgen (lattice surfaces)", false, false},
                                 Variant{"tetgen (clean surfaces)", true, false},
                                 Variant{"tetgen (default: +improve)", true, true}}) {
            TetgenOptions o = tetgen_env();
            o.remesh_surfaces = v.remesh;
            o.improve = v.improve;
            o.length_scale = h;
            auto t0 = std::chrono::steady_clock::now();
            try {
                TetgenStats ts;
                TetModel m = mesh_tetgen(lattice, o, &ts);
                Row r = measure(name, v.label, m, lattice_seconds + seconds_since(t0));
                extra(r, m);
                add(r);
                std::fprintf(stderr, "  tetgen: %zu surface triangles, %zu regions, surfaces %s (min angle %.1f -> %.1f deg), %zu tets from TetGen, %.2fs\n",
                             ts.input_triangles, ts.regions, ts.remeshed ? "cleaned" : "as is",
                             ts.surface_min_angle_before_deg, ts.surface_min_angle_deg, ts.tetgen_tets, ts.seconds);
            } catch (const std::exception& e) {
                std::printf("| %-10s | %-26s | failed: %s\n", name.c_str(), v.label, e.what());
            }
        }
    }
    if (!std::getenv("BENCH_QUALITY_NO_CGAL")) {
        double volume = 0;
        for (int32_t t = 0; t < lattice.num_tets(); ++t) volume += lattice.tet_volume(t);
        long ref[2];
        // BENCH_CGAL_MATCH=lattice: match CGAL's count to the lattice row
        // (the default pipeline) instead of lattice+improve's
        const char* match = std::getenv("BENCH_CGAL_MATCH");
        const std::size_t target = (match && std::string(match) == "lattice") ? lattice.tets.size() : improved_tets;
        for (int c = 0; c < 2; ++c) ref[c] = run_cgal_rows(name, target, volume, cgal, c, extra, rows);
        for (int c = 0; c < 2; ++c)
            if (ref[c] >= 0)
                for (Row& r : rows) r.vs_cgal[c] = r.tets_per_second() / rows[ref[c]].tets_per_second();
        for (const Row& r : rows) print(stdout, r);
        if (const char* e = std::getenv("BENCH_REPEAT")) repeat_rates(name, std::max(1, std::atoi(e)), rerun, cgal, rows, ref);
        return;
    }
    for (const Row& r : rows) print(stdout, r);
}

// CGAL Mesh_3 on `label` over the sampling grid's box, seeded from the
// grid's edges; `input_seconds` (producing CGAL's input) is added to its time.
CgalRun cgal_runner(std::function<int(const Vec3&)> label, const Grid& grid, const MaterialTable& materials,
                    double input_seconds) {
    return [=](double s, double fd, double& seconds) {
        bench::CgalMeshOptions o;
        o.size = s;
        o.facet_distance_ratio = fd;
        if (const char* e = std::getenv("BENCH_CGAL_RE")) o.cell_radius_edge_ratio = std::atof(e);
        if (const char* e = std::getenv("BENCH_CGAL_FA")) o.facet_angle_deg = std::atof(e);
        bench::CgalMeshStats st;
        auto t0 = std::chrono::steady_clock::now();
        TetModel m = bench::cgal_mesh_labeled(label, grid.bounds(), grid, materials, o, &st);
        seconds = input_seconds + st.seed_seconds + st.refine_seconds;
        std::fprintf(stderr,
                     "  CGAL s=%.4f fd=%.5f: %zu seeds on %zu patches (%.2fs), refine+perturb+exude %.2fs (%d threads), "
                     "%zu tets, %zu facets in complex (%zu with one label both sides) vs %zu interface triangles in the model, "
                     "%zu cells dropped, "
                     "conversion %.2fs\n",
                     s, s * fd, st.seeds, st.patches_seeded, st.seed_seconds, st.refine_seconds,
                     tbb::info::default_concurrency(), m.tets.size(), st.complex_facets, st.complex_facets_same_label, st.model_interface_triangles,
                     st.cells_outside_table, seconds_since(t0) - st.seed_seconds - st.refine_seconds);
        ModelCheck c = check_model(m);
        if (!c.conforming()) std::fprintf(stderr, "  CGAL s=%.4f: %s\n", s, c.summary().c_str());
        return m;
    };
}

// Trilinear interpolation of a volume's samples, labelled material + 1 by
// its layer ranges (value in (lo, hi]), 0 outside them or off the grid.
std::function<int(const Vec3&)> sampled_label(const Grid& g, const SampledVolume& v) {
    return [&g, &v](const Vec3& p) {
        const Vec3 q = (p - g.origin) / g.h;
        if (!(q.x >= 0 && q.y >= 0 && q.z >= 0 && q.x <= g.nx - 1 && q.y <= g.ny - 1 && q.z <= g.nz - 1)) return 0;
        const int i = std::min(static_cast<int>(q.x), g.nx - 2), j = std::min(static_cast<int>(q.y), g.ny - 2),
                  k = std::min(static_cast<int>(q.z), g.nz - 2);
        const double fx = q.x - i, fy = q.y - j, fz = q.z - k;
        auto at = [&](int di, int dj, int dk) { return static_cast<double>(v.values[g.index(i + di, j + dj, k + dk)]); };
        auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
        const double value =
            lerp(lerp(lerp(at(0, 0, 0), at(1, 0, 0), fx), lerp(at(0, 1, 0), at(1, 1, 0), fx), fy),
                 lerp(lerp(at(0, 0, 1), at(1, 0, 1), fx), lerp(at(0, 1, 1), at(1, 1, 1), fx), fy), fz);
        for (const LayerRange& r : v.ranges)
            if (value > r.lo && value <= r.hi) return r.substance.material == kNoMaterial ? 0 : r.substance.material + 1;
        return 0;
    };
}

}  // namespace

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    const int cells = argc > 1 ? std::atoi(argv[1]) : 40;
    const int arm_cells = argc > 2 ? std::atoi(argv[2]) : 48;
    std::printf("(%d threads: TetGen and improve_mesh sequential, lattice and CGAL Mesh_3 parallel; * = the CGAL run "
                "nearest the lattice+improve tet count in each configuration, the reference of its ratio column)\n",
                tbb::info::default_concurrency());
    header();
    std::fflush(stdout);

    // --- three nested spheres ------------------------------------------------
    if (cells > 0) {
        Scene scene = bench::nested_spheres();
        SamplingOptions so;
        so.resolution = cells;
        auto t0 = std::chrono::steady_clock::now();
        SampledScene ss = sample_scene(scene, so);
        LatticeOptions lo;
        lo.progress = false;
        if (std::getenv("BENCH_NO_FIT")) lo.fit_interfaces = false;  // the interfaces as cut
        TetModel lattice = mesh_lattice(ss, scene.materials, lo);
        const double secs = seconds_since(t0), h = ss.grid.h;
        const double want[3] = {4.0 / 3 * M_PI * (1 - 0.512), 4.0 / 3 * M_PI * (0.512 - 0.125), 4.0 / 3 * M_PI * 0.125};
        std::fprintf(stderr, "nested spheres: %d cells, h = %.4f\n", cells, h);
        run_model("spheres", lattice, secs, h, [&](Row& r, const TetModel& m) {
            std::vector<double> vol(3, 0.0);
            for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
            r.volume_error = 0;
            for (int i = 0; i < 3; ++i) r.volume_error = std::max(r.volume_error, std::abs(vol[i] - want[i]) / want[i]);
            r.hausdorff_h = sphere_hausdorff(m) / h;
        }, cgal_runner([](const Vec3& p) {
            const double r = length(p);  // crust 1, mantle 2, core 3, 0 outside
            return r < 0.5 ? 3 : (r < 0.8 ? 2 : (r < 1.0 ? 1 : 0));
        }, ss.grid, scene.materials, 0.0), [&](std::size_t& tets) {
            auto t1 = std::chrono::steady_clock::now();
            SampledScene again = sample_scene(scene, so);
            TetModel m = mesh_lattice(again, scene.materials, lo);
            finish_as_strata_run(m, again.grid.h);
            tets = m.tets.size();
            return seconds_since(t1);
        });
    }

    // --- layered armadillo -----------------------------------------------------
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (arm_cells > 0 && std::filesystem::exists(arm)) {
        bench::LayeredMesh arm_model = bench::layered_armadillo(arm);
        Scene& scene = arm_model.scene;
        const auto field = arm_model.field;
        SamplingOptions so;
        so.resolution = arm_cells;
        auto t0 = std::chrono::steady_clock::now();
        SampledScene ss = sample_scene(scene, so);
        const double sample_seconds = seconds_since(t0);
        LatticeOptions lo;
        lo.progress = false;
        if (std::getenv("BENCH_NO_FIT")) lo.fit_interfaces = false;  // the interfaces as cut
        TetModel lattice = mesh_lattice(ss, scene.materials, lo);
        const double h = ss.grid.h, skin = arm_model.skin;
        std::fprintf(stderr, "armadillo: %d cells, h = %.4f, skin %.4f\n", arm_cells, h, skin);
        std::vector<double> vol0(2, 0.0);
        for (int32_t t = 0; t < lattice.num_tets(); ++t) vol0[lattice.tet_material[t]] += lattice.tet_volume(t);
        run_model("armadillo", lattice, seconds_since(t0), h, [&](Row& r, const TetModel& m) {
            // volume error against the lattice model (no analytic volume here)
            std::vector<double> vol(2, 0.0);
            for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
            r.volume_error = std::max(std::abs(vol[0] - vol0[0]) / vol0[0], std::abs(vol[1] - vol0[1]) / vol0[1]);
            // interfaces vs the true level sets of the exact mesh distance:
            // skin|air at 0, skin|flesh at -skin, flesh|air (where the skin
            // vanishes) at 0; every 7th triangle's samples
            double worst = 0;
            for (const InterfaceSurface& is : m.interface_surfaces()) {
                const double level = is.b == kNoMaterial ? 0.0 : -skin;
                for (std::size_t i = 0; i < is.mesh.triangles.size(); i += 7) {
                    const auto& t = is.mesh.triangles[i];
                    const Vec3 &a = is.mesh.positions[t[0]], &b = is.mesh.positions[t[1]], &c = is.mesh.positions[t[2]];
                    for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
                        worst = std::max(worst, std::abs(field->eval(p) - level));
                }
            }
            r.hausdorff_h = worst / h;
        }, std::getenv("BENCH_CGAL_EXACT")
               ? cgal_runner([field, skin](const Vec3& p) {
                     const double d = field->eval(p);
                     return d > 0 ? 0 : (d > -skin ? 1 : 2);
                 }, ss.grid, scene.materials, 0.0)
               : cgal_runner(sampled_label(ss.grid, ss.volumes[0]), ss.grid, scene.materials, sample_seconds),
           [&](std::size_t& tets) {
               auto t1 = std::chrono::steady_clock::now();
               SampledScene again = sample_scene(scene, so);
               TetModel m = mesh_lattice(again, scene.materials, lo);
               finish_as_strata_run(m, again.grid.h);
               tets = m.tets.size();
               return seconds_since(t1);
           });
    } else {
        if (arm_cells > 0) std::printf("(armadillo skipped: %s not found)\n", arm.c_str());
    }
    return 0;
}
