// Warping lattice vertices onto levels (runtime/lattice_warp.h) vs plain
// cutting, same scene, same run: tets, seconds (and the ratio to warp 0),
// dihedral range, tets under 10 degrees, mean radius ratio, conformity,
// volume error and interface distance.
//
//   bench_warp [cells] [armadillo_cells] [alphas...]
//
// Spheres: r = 1, 0.8, 0.5 in one volume (interior layers), `cells` along
// [-1.1, 1.1] (default 64), then a BCC row at (5/12)^(1/3) of the
// resolution (about the tet count of the five-tet lattice; Hausdorff in
// units of the finer spacing, times against the five-tet "warp 0.30" row
// if it ran). Rows "bcc": LatticeKind::Bcc, centres warping or fixed.
// Armadillo (if /work/shared/data is there): a
// skin of 3 % of its size over a core, `armadillo_cells` (default 96).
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
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "bench/bench_timing.h"

namespace {
using namespace strata;

using bench::mat;
using bench::table;

double last_seconds = 0;  // of the five-tet "warp 0.30" row (else the first): the coarse BCC row's baseline
std::size_t last_tets = 0;

// error(model) -> {volume error, interface distance / h}
using Errors = std::function<std::pair<double, double>(const TetModel&)>;

struct Config {
    std::string label;
    LatticeOptions options;
    double repair_deg = 0;  // then improve_mesh in repair mode
};

std::vector<Config> configs(const std::vector<double>& alphas, double h) {
    std::vector<Config> out;
    for (double a : alphas) {
        LatticeOptions lo;
        lo.progress = false;
        lo.warp = a;
        char b[64];
        std::snprintf(b, sizeof b, "warp %.2f", a);
        out.push_back({b, lo});
    }
    {
        LatticeOptions lo;
        lo.progress = false;
        out.push_back({"warp+repair 12", lo, 12.0});
        lo.adaptive = true;
        lo.adaptive_accuracy = 0.02 * h;
        out.push_back({"adapt.02+rep12", lo, 12.0});
    }
    {
        // body-centred cubic background lattice (12 tets a cell), same warp
        LatticeOptions lo;
        lo.progress = false;
        lo.kind = LatticeKind::Bcc;
        out.push_back({"bcc warp 0.30", lo});
        lo.warp_centres = false;
        out.push_back({"bcc, fixed ctr", lo});
    }
    for (double acc : {0.0, 0.02, 0.05, 0.1}) {
        LatticeOptions lo;
        lo.progress = false;
        lo.adaptive = true;
        lo.adaptive_accuracy = acc * h;
        char b[64];
        std::snprintf(b, sizeof b, "adaptive %.2fh", acc);
        out.push_back({b, lo});
    }
    return out;
}

void run(const char* name, const SampledScene& ss, const MaterialTable& mt, const std::vector<Config>& cfgs,
         const Errors& errors, double base = 0, std::size_t base_tets = 0) {
    for (const Config& cfg : cfgs) {
        const LatticeOptions& lo = cfg.options;
        LatticeStats st;
        auto t0 = std::chrono::steady_clock::now();
        TetModel m = mesh_lattice(ss, mt, lo, &st);
        if (cfg.repair_deg > 0) {
            ImproveOptions io;
            io.progress = false;
            io.repair_below_dihedral_deg = cfg.repair_deg;
            io.length_scale = ss.grid.h;
            improve_mesh(m, io);
        }
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (base == 0) base = s, base_tets = m.tets.size();
        QualityStats q = measure_quality(m);
        auto [ve, hd] = errors(m);
        std::printf("| %-9s | %-14s | %8zu (%5.1f %%) | %6.3f | %5.2fx | %6.2f | %6.1f | %6zu | %5.3f | %-3s | %6.3f %% | %5.3f h | %zu/%zu warped, refused %zu pinch %zu inv %zu open |\n",
                    name, cfg.label.c_str(), m.tets.size(), 100.0 * m.tets.size() / base_tets, s, s / base, q.min_dihedral_deg, q.max_dihedral_deg,
                    count_tets_below_dihedral(m, 10.0), q.mean_radius_ratio, check_model(m).conforming() ? "yes" : "NO",
                    100 * ve, hd, st.warped, st.warp_candidates, st.warp_refused_pinch, st.warp_refused_inversion,
                    st.warp_refused_incomplete);
        std::fflush(stdout);
        if (cfg.label == "warp 0.30" || last_tets == 0) last_seconds = s, last_tets = m.tets.size();
    }
}

}  // namespace

int main(int argc, char** argv) {
    strata::bench::allocate_as_strata_run();
    const int cells = argc > 1 ? std::atoi(argv[1]) : 64;
    const int arm_cells = argc > 2 ? std::atoi(argv[2]) : 96;
    std::vector<double> alphas;
    for (int i = 3; i < argc; ++i) alphas.push_back(std::atof(argv[i]));
    if (alphas.empty()) alphas = {0, 0.2, 0.25, 0.3, 0.35};
    std::printf("| model     | lattice        |     tets (vs first) |      s | vs first | min dih | max dih | <10 deg | mean RR | conf | vol err | Hausdorff | warps |\n");
    std::printf("|-----------|----------------|---------------------|--------|----------|---------|---------|---------|---------|------|---------|-----------|-------|\n");
    double fine_h = 0;  // interface distances in units of the first spheres run's spacing
    auto spheres = [&](int n, const char* name, const std::vector<Config>& cfgs, double base, std::size_t base_tets) {
        Scene scene = bench::nested_spheres();
        SamplingOptions so;
        so.resolution = n;
        SampledScene ss = sample_scene(scene, so);
        if (fine_h == 0) fine_h = ss.grid.h;
        const double want[3] = {4.0 / 3 * M_PI * (1 - 0.512), 4.0 / 3 * M_PI * (0.512 - 0.125), 4.0 / 3 * M_PI * 0.125};
        run(name, ss, scene.materials, cfgs.empty() ? configs(alphas, ss.grid.h) : cfgs, [&](const TetModel& m) {
            std::vector<double> vol(3, 0.0);
            for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
            double ve = 0;
            for (int i = 0; i < 3; ++i) ve = std::max(ve, std::abs(vol[i] - want[i]) / want[i]);
            double worst = 0;
            for (const InterfaceSurface& s : m.interface_surfaces()) {
                double r = s.b == kNoMaterial ? 1.0 : ((s.a == 2 || s.b == 2) ? 0.5 : 0.8);
                for (const auto& t : s.mesh.triangles) {
                    const Vec3 &a = s.mesh.positions[t[0]], &b = s.mesh.positions[t[1]], &c = s.mesh.positions[t[2]];
                    for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0})
                        worst = std::max(worst, std::abs(length(p) - r));
                }
            }
            // in units of the finer lattice's spacing (comparable rows)
            return std::make_pair(ve, worst / fine_h);
        }, base, base_tets);
    };
    spheres(cells, "spheres", {}, 0, 0);
    {
        // BCC at about the five-tet lattice's tet count: (5/12)^(1/3) of the
        // resolution (Hausdorff still in units of the finer h)
        const int coarse = static_cast<int>(std::lround(cells * std::cbrt(5.0 / 12.0)));
        LatticeOptions lo;
        lo.progress = false;
        lo.kind = LatticeKind::Bcc;
        char name[32];
        std::snprintf(name, sizeof name, "sph %d", coarse);
        const double b = last_seconds;
        const std::size_t bt = last_tets;
        spheres(coarse, name, {{"bcc warp 0.30", lo}}, b, bt);
    }
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (arm_cells > 0 && std::filesystem::exists(arm)) {
        bench::LayeredMesh arm_model = bench::layered_armadillo(arm);
        const Scene& scene = arm_model.scene;
        const auto field = arm_model.field;
        const double skin = arm_model.skin;
        SamplingOptions so;
        so.resolution = arm_cells;
        SampledScene ss = sample_scene(scene, so);
        const double h = ss.grid.h;
        // reference volumes: the unwarped lattice model
        LatticeOptions lo;
        lo.progress = false;
        lo.warp = 0;
        TetModel ref = mesh_lattice(ss, scene.materials, lo);
        std::vector<double> vol0(2, 0.0);
        for (int32_t t = 0; t < ref.num_tets(); ++t) vol0[ref.tet_material[t]] += ref.tet_volume(t);
        run("armadillo", ss, scene.materials, configs(alphas, h), [&](const TetModel& m) {
            std::vector<double> vol(2, 0.0);
            for (int32_t t = 0; t < m.num_tets(); ++t) vol[m.tet_material[t]] += m.tet_volume(t);
            double ve = std::max(std::abs(vol[0] - vol0[0]) / vol0[0], std::abs(vol[1] - vol0[1]) / vol0[1]);
            double worst = 0;
            for (const InterfaceSurface& is : m.interface_surfaces()) {
                const double level = is.b == kNoMaterial ? 0.0 : -skin;
                for (std::size_t i = 0; i < is.mesh.triangles.size(); i += 7) {
                    const auto& t = is.mesh.triangles[i];
                    const Vec3 &a = is.mesh.positions[t[0]], &b2 = is.mesh.positions[t[1]], &c = is.mesh.positions[t[2]];
                    for (const Vec3& p : {a, (a + b2) * 0.5, (b2 + c) * 0.5, (c + a) * 0.5, (a + b2 + c) / 3.0})
                        worst = std::max(worst, std::abs(field->eval(p) - level));
                }
            }
            return std::make_pair(ve, worst / h);
        });
    }
    return 0;
}
