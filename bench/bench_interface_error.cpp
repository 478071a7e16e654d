// Where the interface error of a mesh-based model comes from: the distance
// from the meshed interfaces of the layered armadillo (a skin of 3 % of its
// size over a core, the model of bench_quality) to the true level sets of
// the exact mesh distance, by interface and percentile, in units of h, for
// the default pipeline (BCC lattice, warped, repaired) at several
// resolutions. Baseline in the same run: the same measure on the interface
// of the trilinear interpolant of the very samples the mesher cuts (points
// on the sampled level set found by bisection along lattice edges), which
// no lattice mesher of those samples can beat; and the model with its
// interface vertices moved onto the true level sets (no validity checks),
// the floor of a projection pass.
//
//   bench_interface_error [cells...]      (default 36 48 72)
//
// BENCH_REFINE_ROUNDS=n: rounds of the "refined" rows' surface refinement
// (default 4).
//
// The goal (interface Hausdorff <= 0.1 h) is met by the bulk of
// the interface; the maximum sits where the armadillo has features of a
// few cells (fingers, ears, the skin level inside them), where the sampled
// field itself is that far from the true distance.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_scene.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/sampled_scene.h"

namespace {
using namespace strata;

struct Spread {
    double mean = 0, p50 = 0, p99 = 0, p999 = 0, max = 0;
    std::size_t n = 0;
};

Spread spread(std::vector<double> e, double h) {
    Spread s;
    s.n = e.size();
    if (e.empty()) return s;
    std::sort(e.begin(), e.end());
    auto at = [&](double q) { return e[std::min(e.size() - 1, static_cast<std::size_t>(q * (e.size() - 1)))] / h; };
    double sum = 0;
    for (double x : e) sum += x;
    s.mean = sum / e.size() / h;
    s.p50 = at(0.5), s.p99 = at(0.99), s.p999 = at(0.999), s.max = e.back() / h;
    return s;
}

void print(int cells, const char* what, const char* iface, const Spread& s) {
    std::printf("| %5d | %-22s | %-11s | %8zu | %6.3f | %6.3f | %6.3f | %6.3f | %6.3f |\n", cells, what, iface, s.n, s.mean,
                s.p50, s.p99, s.p999, s.max);
}

// `rounds` times: the triangles whose centroid is `far` are split at their
// longest edge, the new midpoints placed by `project`; a triangle with one,
// two or three split edges becomes two, three or four (a fan from its first
// split edge's midpoint over the rest of its corners and midpoints).
void refine_far_triangles(SurfaceMesh& mesh, int rounds, const std::function<bool(const Vec3&)>& far,
                          const std::function<Vec3(const Vec3&)>& project) {
    auto& P = mesh.positions;
    auto& T = mesh.triangles;
    for (int round = 0; round < rounds; ++round) {
        std::map<std::pair<int32_t, int32_t>, int32_t> mid;  // split edge -> new vertex
        for (const auto& t : T) {
            if (!far((P[t[0]] + P[t[1]] + P[t[2]]) / 3.0)) continue;
            int e = 0;
            double best = -1;
            for (int k = 0; k < 3; ++k)
                if (const double l = length(P[t[(k + 1) % 3]] - P[t[k]]); l > best) best = l, e = k;
            mid.emplace(std::minmax(t[e], t[(e + 1) % 3]), -1);
        }
        if (mid.empty()) return;
        for (auto& [edge, id] : mid) {
            id = static_cast<int32_t>(P.size());
            P.push_back(project((P[edge.first] + P[edge.second]) * 0.5));
        }
        std::vector<std::array<int32_t, 3>> next;
        for (const auto& t : T) {
            int32_t m[3];
            int first = -1;
            for (int k = 0; k < 3; ++k) {
                auto it = mid.find(std::minmax(t[k], t[(k + 1) % 3]));
                m[k] = it == mid.end() ? -1 : it->second;
                if (m[k] >= 0 && first < 0) first = k;
            }
            if (first < 0) {
                next.push_back(t);
                continue;
            }
            std::vector<int32_t> poly;  // m[first], then the corners and midpoints in order
            for (int k = 0; k < 3; ++k) {
                const int kk = (first + k) % 3;
                if (k > 0) poly.push_back(t[kk]);
                if (m[kk] >= 0) poly.push_back(m[kk]);
            }
            poly.push_back(t[first]);
            for (std::size_t q = 1; q + 1 < poly.size(); ++q) next.push_back({poly[0], poly[q], poly[q + 1]});
        }
        T = std::move(next);
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int rounds = std::getenv("BENCH_REFINE_ROUNDS") ? std::atoi(std::getenv("BENCH_REFINE_ROUNDS")) : 4;
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (!std::filesystem::exists(arm)) {
        std::printf("skipped: %s is absent\n", arm.c_str());
        return 0;
    }
    std::vector<int> cells;
    for (int i = 1; i < argc; ++i) cells.push_back(std::atoi(argv[i]));
    if (cells.empty()) cells = {36, 48, 72};
    const bench::LayeredMesh model = bench::layered_armadillo(arm);
    const Scene& scene = model.scene;
    const auto& field = model.field;
    const double skin = model.skin;
    // |d - level| at the corners and centroids of the interface triangles,
    // outer surface (level 0) and skin apart
    auto errors = [&](const std::vector<InterfaceSurface>& surfaces, std::vector<double>& outer, std::vector<double>& inner) {
        for (const InterfaceSurface& is : surfaces) {
            const bool outside = is.b == kNoMaterial;
            const double level = outside ? 0.0 : -skin;
            for (const auto& t : is.mesh.triangles) {
                const Vec3 &p = is.mesh.positions[t[0]], &q = is.mesh.positions[t[1]], &r = is.mesh.positions[t[2]];
                for (const Vec3& x : {p, (p + q + r) / 3.0}) (outside ? outer : inner).push_back(std::fabs(field->eval(x) - level));
            }
        }
    };

    std::printf("| cells | interface of           | level       |  samples |  mean  |  p50   |  p99   |  p99.9 |  max   |\n");
    std::printf("|-------|------------------------|-------------|----------|--------|--------|--------|--------|--------|\n");
    for (int c : cells) {
        SamplingOptions so;
        so.resolution = c;
        SampledScene ss = sample_scene(scene, so);
        const Grid& g = ss.grid;
        const double h = g.h;
        // the baseline: the sampled level sets themselves (bisection of the
        // trilinear interpolant, i.e. linear along each lattice edge)
        for (double level : {0.0, -skin}) {
            std::vector<double> e;
            const auto& val = ss.volumes[0].values;
            for (int k = 0; k < g.nz; ++k)
                for (int j = 0; j < g.ny; ++j)
                    for (int i = 0; i < g.nx; ++i)
                        for (int d = 0; d < 3; ++d) {
                            int i2 = i + (d == 0), j2 = j + (d == 1), k2 = k + (d == 2);
                            if (i2 >= g.nx || j2 >= g.ny || k2 >= g.nz) continue;
                            const double a = val[g.index(i, j, k)] - level, bb = val[g.index(i2, j2, k2)] - level;
                            if ((a < 0) == (bb < 0)) continue;
                            const double t = a / (a - bb);
                            const Vec3 p = g.point(i, j, k) + (g.point(i2, j2, k2) - g.point(i, j, k)) * t;
                            e.push_back(std::fabs(field->eval(p) - level));
                        }
            print(c, "sampled field (edges)", level == 0 ? "0 (outside)" : "-skin", spread(std::move(e), h));
        }
        LatticeOptions lo;
        lo.progress = false;
        TetModel m = mesh_lattice(ss, scene.materials, lo);
        const ImproveOptions io = default_repair_options(h);
        improve_mesh(m, io);
        std::vector<double> outer, inner;
        errors(m.interface_surfaces(), outer, inner);
        print(c, "model (bcc, repaired)", "0 (outside)", spread(std::move(outer), h));
        print(c, "model (bcc, repaired)", "-skin", spread(std::move(inner), h));
        // What moving the interface vertices onto the true level sets would
        // leave (Newton steps on the exact distance, no validity checks):
        // the chords of triangles on curved parts, the floor of any pass
        // that projects vertices.
        std::vector<double> pouter, pinner;
        auto project = [&](Vec3 x, double level) {
            const double e = 1e-3 * h;
            for (int it = 0; it < 3; ++it) {
                const Vec3 grad{(field->eval(x + Vec3{e, 0, 0}) - field->eval(x - Vec3{e, 0, 0})) / (2 * e),
                                (field->eval(x + Vec3{0, e, 0}) - field->eval(x - Vec3{0, e, 0})) / (2 * e),
                                (field->eval(x + Vec3{0, 0, e}) - field->eval(x - Vec3{0, 0, e})) / (2 * e)};
                const double g2 = dot(grad, grad);
                if (!(g2 > 1e-6)) break;
                x = x - grad * ((field->eval(x) - level) / g2);
            }
            return x;
        };
        std::vector<InterfaceSurface> projected = m.interface_surfaces();
        for (InterfaceSurface& is : projected) {
            const double level = is.b == kNoMaterial ? 0.0 : -skin;
            for (Vec3& x : is.mesh.positions) x = project(x, level);
        }
        errors(projected, pouter, pinner);
        print(c, "vertices projected", "0 (outside)", spread(std::move(pouter), h));
        print(c, "vertices projected", "-skin", spread(std::move(pinner), h));
        // What refining the interface where it is far from the level would
        // reach (surfaces only, no tets, no validity checks): the projected
        // interface's triangles whose centroid is more than 0.1 h off are
        // split at their longest edge, each new midpoint projected too (a
        // triangle with one, two or three split edges becomes two, three or
        // four), for a few rounds.
        std::size_t before = 0, after = 0;
        for (InterfaceSurface& is : projected) {
            const double level = is.b == kNoMaterial ? 0.0 : -skin;
            before += is.mesh.triangles.size();
            refine_far_triangles(
                is.mesh, rounds, [&](const Vec3& p) { return std::fabs(field->eval(p) - level) > 0.1 * h; },
                [&](const Vec3& p) { return project(p, level); });
            after += is.mesh.triangles.size();
        }
        std::vector<double> router, rinner;
        errors(projected, router, rinner);
        char refined[64];
        std::snprintf(refined, sizeof refined, "refined, %+.0f %% tris", 100.0 * (double(after) / double(before) - 1));
        print(c, refined, "0 (outside)", spread(std::move(router), h));
        print(c, refined, "-skin", spread(std::move(rinner), h));
        // Refined where the lattice is too coarse: sampled at 2c cells,
        // meshed adaptively with interfaces coarsened to c cells' spacing
        // wherever interpolation there is within 0.1 h (of c cells).
        std::printf("|       | (uniform: %zu tets)\n", m.tets.size());
        for (int fine : {2, 4}) {
            SamplingOptions fso;
            fso.resolution = c * fine;
            SampledScene fs = sample_scene(scene, fso);
            for (double acc : {0.1, 0.05}) {
                LatticeOptions alo;
                alo.progress = false;
                alo.adaptive = true;
                alo.adaptive_accuracy = acc * h;
                TetModel a = mesh_lattice(fs, scene.materials, alo);
                ImproveOptions aio = io;
                aio.length_scale = fs.grid.h;
                improve_mesh(a, aio);
                std::vector<double> ao, ai;
                errors(a.interface_surfaces(), ao, ai);
                char what[64];
                std::snprintf(what, sizeof what, "adapt %dx, acc %.2gh: %zuk", fine, acc, a.tets.size() / 1000);
                print(c, what, "0 (outside)", spread(std::move(ao), h));
                print(c, what, "-skin", spread(std::move(ai), h));
            }
        }
    }
    std::printf("(distances |d(p) - level| / h; d = exact mesh distance; model samples: interface vertices and "
                "triangle centroids)\n");
    return 0;
}
