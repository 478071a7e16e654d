// Sliver repair (improve_mesh's repair mode, runtime/sliver_repair.h) vs the
// lattice mesher and vs the quality-only improve_mesh loop, each model in
// the same run.
//
//   bench_repair [cells] [armadillo_cells]
//   bench_repair MODEL.vtu...     (saved models, e.g. `strata run X.vol -o X.vtu`)
//
// Models (h = 2.2 / cells for the spheres):
//  * spheres: r = 1, 0.8, 0.5 in one volume (interior layers), cut without
//    warping (lattice warp 0: the stress case, many slivers) and with the
//    mesher's default warping;
//  * thin: the same with a crust of 0.05 (about one cell at 40 cells),
//    warped: a layer too thin for warping everywhere;
//  * spheres/ad: the warped spheres on the adaptive (graded) lattice;
//  * lens: two spheres r = 0.6 at x = -+0.3 in precedence (material 0 over
//    1): their interfaces meet along a circle, warped;
//  * armadillo (if /work/shared/data is there): a skin of 3 % of its size
//    over a core, `armadillo_cells` cells (default 48; 0 = skip), warped.
// Rows: the lattice, + repair (dihedral 12..162), + improve (quality only;
// BENCH_REPAIR_NO_IMPROVE=1 skips it: minutes at 40 cells). Columns: tets,
// seconds of the step and its ratio to the lattice's, end-to-end tets/s
// (sampling + lattice + step), dihedral range, tets under 10 degrees and
// outside 12..162, mean radius ratio, conformity, the worst material
// volume error (analytic for spheres and lens, against the lattice for the
// armadillo) and the interfaces' largest distance to the true surfaces in
// units of h (sampled: vertices, edge midpoints, centroids; armadillo:
// exact mesh distance, every 7th triangle). Repair's setup, write-back and
// CPU seconds (all threads) go to stderr. BENCH_REPAIR_ONLY=lens,thin runs
// only the models named; BENCH_REPAIR_IPV=1 turns the volume-preserving
// placement on in the improve loop (improve_preserve_volume and
// collapse_preserve_volume).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_scene.h"
#include "runtime/implicit_fields.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/model_check.h"
#include "runtime/model_io.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "bench/bench_timing.h"

namespace {

using namespace strata;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU seconds of the process, all threads (a companion to the wall times
// on a shared machine)
double cpu_now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

using bench::mat;
using bench::table;

// Errors of a model (lattice spacing h): worst relative volume error, interface distance / h.
using Errors = std::function<std::pair<double, double>(const TetModel&, double h)>;

struct Model {
    std::string name;
    Scene scene;
    int cells = 40;
    LatticeOptions lattice;
    Errors errors;
};

struct Measure {
    std::size_t tets = 0, under10 = 0, bad = 0;
    QualityStats q;
    bool conforming = false;
    double volume_error = 0, distance_h = 0;
};

Measure measure(const TetModel& m, const Errors& errors, double h) {
    Measure r;
    r.tets = m.tets.size();
    r.q = measure_quality(m);
    r.under10 = count_tets_below_dihedral(m, 10);
    for (const Tet& k : m.tets) {
        DihedralRange d = tet_dihedral_range(m.positions[k[0]], m.positions[k[1]], m.positions[k[2]], m.positions[k[3]]);
        r.bad += d.min_deg < 12 || d.max_deg > 162;
    }
    r.conforming = check_model(m).conforming();
    std::tie(r.volume_error, r.distance_h) = errors(m, h);
    return r;
}

void header() {
    std::printf("| model      | step            |    tets | seconds | x lattice | k tets/s e2e | min dih | max dih | <10 deg |   bad | mean RR | conf | vol err | distance |\n");
    std::printf("|------------|-----------------|---------|---------|-----------|--------------|---------|---------|---------|-------|---------|------|---------|----------|\n");
}

void row(const std::string& model, const std::string& step, const Measure& m, double secs, double lattice_secs,
         double e2e_secs) {
    char ratio[32] = "";
    if (step != "lattice") std::snprintf(ratio, sizeof ratio, "%.2f", secs / lattice_secs);
    std::printf("| %-10s | %-15s | %7zu | %7.3f | %9s | %12.0f | %7.2f | %7.1f | %7zu | %5zu | %7.3f | %4s | %5.3f %% | %6.3f h |\n",
                model.c_str(), step.c_str(), m.tets, secs, ratio, m.tets / e2e_secs / 1000.0, m.q.min_dihedral_deg,
                m.q.max_dihedral_deg, m.under10, m.bad, m.q.mean_radius_ratio, m.conforming ? "yes" : "NO",
                m.volume_error * 100, m.distance_h);
    std::fflush(stdout);
}

std::vector<double> material_volumes(const TetModel& m, std::size_t n) {
    std::vector<double> v(n, 0.0);
    for (int32_t t = 0; t < m.num_tets(); ++t) v[m.tet_material[t]] += m.tet_volume(t);
    return v;
}

double worst_relative(const std::vector<double>& got, const std::vector<double>& want) {
    double w = 0;
    for (std::size_t i = 0; i < want.size(); ++i) w = std::max(w, std::abs(got[i] - want[i]) / want[i]);
    return w;
}

// max over sampled interface points of dist(p) (each interface its own function)
double interface_distance(const TetModel& m, const std::function<double(const InterfaceSurface&, const Vec3&)>& dist,
                          std::size_t stride = 1) {
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces())
        for (std::size_t i = 0; i < s.mesh.triangles.size(); i += stride) {
            const auto& t = s.mesh.triangles[i];
            const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
            for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
                worst = std::max(worst, dist(s, p));
        }
    return worst;
}

double ball(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

Model nested_spheres(const std::string& name, int cells, double crust, double warp) {
    Model md;
    md.name = name;
    md.cells = cells;
    md.scene = bench::nested_spheres(crust);
    md.lattice.progress = false;
    md.lattice.warp = warp;
    const double r1 = 1 - crust, r2 = r1 - 0.3;
    const std::vector<double> want{ball(1) - ball(r1), ball(r1) - ball(r2), ball(r2)};
    md.errors = [want, r1, r2](const TetModel& m, double h) {
        const double d = interface_distance(m, [&](const InterfaceSurface& s, const Vec3& p) {
            const double r = s.b == kNoMaterial ? 1.0 : (std::min(s.a, s.b) == 0 ? r1 : r2);
            return std::abs(length(p) - r);
        });
        return std::make_pair(worst_relative(material_volumes(m, 3), want), d / h);
    };
    return md;
}

Model lens(int cells) {
    Model md;
    md.name = "lens";
    md.cells = cells;
    md.scene.materials = table({"a", "b"});
    const double r = 0.6, d = 0.6;
    const Vec3 ca{-0.3, 0, 0}, cb{0.3, 0, 0};
    for (const char* name : {"a", "b"}) {
        const int i = name[0] - 'a';
        LayeredVolume v;
        v.name = name;
        v.field = make_sphere(i == 0 ? ca : cb, r);
        v.interior = {LayerSpec{mat(i), 0, true}};
        md.scene.precedence.push_back(v);
    }
    md.lattice.progress = false;
    const double lens_volume = M_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
    const std::vector<double> want{ball(r), ball(r) - lens_volume};
    md.errors = [want, ca, cb, r](const TetModel& m, double h) {
        const double dist = interface_distance(m, [&](const InterfaceSurface& s, const Vec3& p) {
            // a|air and a|b lie on sphere a (a has precedence), b|air on sphere b
            const bool on_b = s.b == kNoMaterial && s.a == 1;
            return std::abs(length(p - (on_b ? cb : ca)) - r);
        });
        return std::make_pair(worst_relative(material_volumes(m, 2), want), dist / h);
    };
    return md;
}

void run(const Model& md) {
    // BENCH_REPAIR_ONLY=name,name: only these models
    if (const char* only = std::getenv("BENCH_REPAIR_ONLY")) {
        const std::string list = std::string(",") + only + ",";
        if (list.find("," + md.name + ",") == std::string::npos) return;
    }
    SamplingOptions so;
    so.resolution = md.cells;
    auto t0 = std::chrono::steady_clock::now();
    SampledScene ss = sample_scene(md.scene, so);
    TetModel lattice = mesh_lattice(ss, md.scene.materials, md.lattice);
    const double lattice_secs = seconds_since(t0), h = ss.grid.h;
    std::fprintf(stderr, "%s: %d cells, h = %.4f, %zu tets\n", md.name.c_str(), md.cells, h, lattice.tets.size());
    const Errors& errors = md.errors;
    row(md.name, "lattice", measure(lattice, errors, h), lattice_secs, lattice_secs, lattice_secs);
    {
        TetModel m = lattice;  // (the copy has no vertex -> tet index: repair builds it, as it would not have to after mesh_lattice)
        ImproveOptions o;
        o.progress = false;
        o.length_scale = h;
        o.repair_below_dihedral_deg = 12;
        o.repair_above_dihedral_deg = 162;
        auto t1 = std::chrono::steady_clock::now();
        const double c1 = cpu_now();
        ImproveStats st = improve_mesh(m, o);
        const double secs = seconds_since(t1), cpu = cpu_now() - c1;
        row(md.name, "+repair", measure(m, errors, h), secs, lattice_secs, lattice_secs + secs);
        std::fprintf(stderr,
                     "  repair: bad %zu -> %zu, min dihedral %.2f -> %.2f, max %.1f -> %.1f; tries %zu, flips "
                     "23/32/22/44 %zu/%zu/%zu/%zu, removals %zu, collapses %zu, smooths %zu; setup %.3f s, write %.3f s, "
                     "total %.3f s (cpu %.3f s)\n",
                     st.bad_before, st.bad_after, st.min_dihedral_before, st.min_dihedral_after, st.max_dihedral_before,
                     st.max_dihedral_after, st.repair_tries, st.flips_23, st.flips_32, st.flips_22, st.flips_44,
                     st.edge_removals, st.collapses, st.smooths, st.setup_seconds, st.write_seconds, st.seconds, cpu);
    }
    if (!std::getenv("BENCH_REPAIR_NO_IMPROVE")) {
        TetModel m = lattice;
        ImproveOptions o;
        o.progress = false;
        o.length_scale = h;
        if (std::getenv("BENCH_REPAIR_IPV")) o.improve_preserve_volume = o.collapse_preserve_volume = true;
        auto t1 = std::chrono::steady_clock::now();
        improve_mesh(m, o);
        const double secs = seconds_since(t1);
        row(md.name, "+improve (qual)", measure(m, errors, h), secs, lattice_secs, lattice_secs + secs);
    }
}

}  // namespace

// Saved models: repair vs reading them (no lattice time here), volumes against the model's own.
void run_saved(const std::string& path) {
    auto t0 = std::chrono::steady_clock::now();
    TetModel model = read_model(path);
    const double read_secs = seconds_since(t0);
    std::string name = std::filesystem::path(path).stem().string();
    if (name.size() > 10) name.resize(10);
    // h: BENCH_REPAIR_CELLS=n gives the lattice's (longest side / n, as --resolution n), else estimated
    double h = lattice_spacing_estimate(model);
    if (const char* e = std::getenv("BENCH_REPAIR_CELLS")) {
        const Vec3 size = model.bounds().size();
        h = std::max({size.x, size.y, size.z}) / std::atof(e);
    }
    const auto vol0 = material_volumes(model, model.materials.size());
    const Errors errors = [&](const TetModel& m, double) {
        return std::make_pair(worst_relative(material_volumes(m, vol0.size()), vol0), 0.0);
    };
    std::fprintf(stderr, "%s: %zu tets, %zu materials, h = %.4f (estimated unless BENCH_REPAIR_CELLS), read in %.2f s\n", name.c_str(),
                 model.tets.size(), vol0.size(), h, read_secs);
    row(name, "model", measure(model, errors, h), read_secs, read_secs, read_secs);
    TetModel m = model;
    ImproveOptions o;
    o.progress = false;
    o.repair_below_dihedral_deg = 12;
    o.length_scale = h;
    auto t1 = std::chrono::steady_clock::now();
    ImproveStats st = improve_mesh(m, o);
    const double secs = seconds_since(t1);
    row(name, "+repair", measure(m, errors, h), secs, read_secs, secs);
    if (const ModelCheck c = check_model(m); !c.conforming()) std::fprintf(stderr, "  NOT CONFORMING: %s\n", c.summary().c_str());
    std::fprintf(stderr,
                 "  repair: bad %zu -> %zu, min dihedral %.2f -> %.2f, max %.1f -> %.1f; tries %zu, flips 23/32/22/44 "
                 "%zu/%zu/%zu/%zu, removals %zu, collapses %zu, smooths %zu; %.3f s\n",
                 st.bad_before, st.bad_after, st.min_dihedral_before, st.min_dihedral_after, st.max_dihedral_before,
                 st.max_dihedral_after, st.repair_tries, st.flips_23, st.flips_32, st.flips_22, st.flips_44,
                 st.edge_removals, st.collapses, st.smooths, st.seconds);
}

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    if (argc > 1 && std::string(argv[1]).find(".vtu") != std::string::npos) {
        header();
        for (int i = 1; i < argc; ++i) run_saved(argv[i]);
        return 0;
    }
    const int cells = argc > 1 ? std::atoi(argv[1]) : 40;
    const int arm_cells = argc > 2 ? std::atoi(argv[2]) : 48;
    header();
    run(nested_spheres("spheres/0", cells, 0.2, 0.0));
    run(nested_spheres("spheres", cells, 0.2, LatticeOptions{}.warp));
    run(nested_spheres("thin", cells, 0.05, LatticeOptions{}.warp));
    {
        Model md = nested_spheres("spheres/ad", cells, 0.2, LatticeOptions{}.warp);
        md.lattice.adaptive = true;
        run(md);
    }
    run(lens(cells));

    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (arm_cells > 0 && std::filesystem::exists(arm)) {
        Model md;
        md.name = "armadillo";
        md.cells = arm_cells;
        md.scene.materials = table({"skin", "flesh"});
        TriangleMesh mesh = read_mesh(arm);
        MeshFieldOptions mo;
        mo.warn = false;
        auto field = std::make_shared<MeshField>(std::move(mesh), "armadillo.obj", mo);
        const Box b = field->bounds();
        const double size = std::max({b.size().x, b.size().y, b.size().z}), skin = 0.03 * size;
        LayeredVolume v;
        v.name = "armadillo";
        v.field = field;
        v.interior = {LayerSpec{mat(0), skin, false}, LayerSpec{mat(1), 0, true}};
        md.scene.precedence.push_back(v);
        md.lattice.progress = false;
        // volumes against the lattice's; interfaces against the exact distance (skin|air, flesh|air at 0, skin|flesh at -skin)
        std::shared_ptr<std::vector<double>> vol0 = std::make_shared<std::vector<double>>();
        md.errors = [vol0, field, skin](const TetModel& m, double h) {
            const auto vol = material_volumes(m, 2);
            if (vol0->empty()) *vol0 = vol;
            const double d = interface_distance(
                m,
                [&](const InterfaceSurface& s, const Vec3& p) {
                    return std::abs(field->eval(p) - (s.b == kNoMaterial ? 0.0 : -skin));
                },
                7);
            return std::make_pair(worst_relative(vol, *vol0), d / h);
        };
        run(md);
    } else {
        std::printf("(armadillo skipped)\n");
    }
    return 0;
}
