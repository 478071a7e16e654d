// Mesh quality and size: lattice vs lattice + improve_mesh vs TetGen.
//
//   bench_quality [cells] [armadillo_cells]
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
// distance), in units of the lattice spacing h.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "runtime/implicit_fields.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/model_check.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "runtime/tetgen_mesher.h"

namespace {

using namespace strata;

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Substance mat(MaterialId m) {
    Substance s;
    s.material = m;
    return s;
}

MaterialTable table(const std::vector<std::string>& names) {
    MaterialTable t;
    for (const auto& n : names) {
        Material m;
        m.name = n;
        t.add(m);
    }
    return t;
}

struct Row {
    std::string model, mesher;
    std::size_t tets = 0;
    double seconds = 0;
    QualityStats q;
    std::size_t under10 = 0;
    bool conforming = false;
    double volume_error = NAN;  // worst relative material volume error
    double hausdorff_h = NAN;   // interface Hausdorff distance / h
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

void print(const Row& r) {
    std::printf("| %-10s | %-26s | %8zu | %7.2f | %6.2f | %6.1f | %6zu | %5.3f | %s | %s | %s |\n", r.model.c_str(),
                r.mesher.c_str(), r.tets, r.seconds, r.q.min_dihedral_deg, r.q.max_dihedral_deg, r.under10,
                r.q.mean_radius_ratio, r.conforming ? "yes" : "NO ",
                std::isfinite(r.volume_error) ? percent(r.volume_error).c_str() : "  -    ",
                std::isfinite(r.hausdorff_h) ? in_h(r.hausdorff_h).c_str() : "  -    ");
    std::fflush(stdout);
}

void header() {
    std::printf("| model      | mesher                     |     tets | seconds | min dih | max dih | <10 deg | mean RR | conf | vol err | Hausdorff |\n");
    std::printf("|------------|----------------------------|----------|---------|---------|---------|---------|---------|------|---------|-----------|\n");
}

void run_model(const std::string& name, const TetModel& lattice, double lattice_seconds, double h,
               const std::function<void(Row&, const TetModel&)>& extra) {
    Row base = measure(name, "lattice", lattice, lattice_seconds);
    extra(base, lattice);
    print(base);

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
        print(r);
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
        print(r);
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
                print(r);
                std::fprintf(stderr, "  tetgen: %zu surface triangles, %zu regions, surfaces %s (min angle %.1f -> %.1f deg), %zu tets from TetGen, %.2fs\n",
                             ts.input_triangles, ts.regions, ts.remeshed ? "cleaned" : "as is",
                             ts.surface_min_angle_before_deg, ts.surface_min_angle_deg, ts.tetgen_tets, ts.seconds);
            } catch (const std::exception& e) {
                std::printf("| %-10s | %-26s | failed: %s\n", name.c_str(), v.label, e.what());
            }
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int cells = argc > 1 ? std::atoi(argv[1]) : 40;
    const int arm_cells = argc > 2 ? std::atoi(argv[2]) : 48;
    header();

    // --- three nested spheres ------------------------------------------------
    {
        Scene scene;
        scene.materials = table({"crust", "mantle", "core"});
        LayeredVolume v;
        v.name = "ball";
        v.field = make_sphere({0, 0, 0}, 1.0);
        LayerSpec crust{mat(0), 0.2, false}, mantle{mat(1), 0.3, false}, core{mat(2), 0, true};
        v.interior = {crust, mantle, core};
        scene.precedence.push_back(v);
        SamplingOptions so;
        so.resolution = cells;
        auto t0 = std::chrono::steady_clock::now();
        SampledScene ss = sample_scene(scene, so);
        LatticeOptions lo;
        lo.progress = false;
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
        });
    }

    // --- layered armadillo -----------------------------------------------------
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (arm_cells > 0 && std::filesystem::exists(arm)) {
        Scene scene;
        scene.materials = table({"skin", "flesh"});
        TriangleMesh mesh = read_mesh(arm);
        MeshFieldOptions mo;
        mo.warn = false;
        auto field = std::make_shared<MeshField>(std::move(mesh), "armadillo.obj", mo);
        Box b = field->bounds();
        const double size = std::max({b.size().x, b.size().y, b.size().z});
        LayeredVolume v;
        v.name = "armadillo";
        v.field = field;
        LayerSpec skin_layer{mat(0), 0.03 * size, false}, flesh{mat(1), 0, true};
        v.interior = {skin_layer, flesh};
        scene.precedence.push_back(v);
        SamplingOptions so;
        so.resolution = arm_cells;
        auto t0 = std::chrono::steady_clock::now();
        SampledScene ss = sample_scene(scene, so);
        LatticeOptions lo;
        lo.progress = false;
        TetModel lattice = mesh_lattice(ss, scene.materials, lo);
        const double h = ss.grid.h, skin = 0.03 * size;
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
        });
    } else {
        std::printf("(armadillo skipped: %s not found)\n", arm.c_str());
    }
    return 0;
}
