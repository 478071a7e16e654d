// Can the layered armadillo's interfaces reach 0.1 h by refining them with
// the exact oracle? (issue 6: "interface Hausdorff distance to the true level
// set <= 0.1 h"; the lattice's is 0.5 h at 36 cells.) The model is meshed as
// `strata run` does (without repair); then each interface surface alone is
// refined: its vertices are projected onto the exact level (Newton steps
// along the finite-difference gradient of the exact mesh distance), and in
// each round every triangle whose error exceeds 0.08 H at a corner, an edge
// midpoint or the centroid has its longest edge split, the midpoint
// projected the same way (triangles with split edges are split along them).
// The error is |d(p) - level|, as bench_adaptive measures it. The tets are
// left alone: this asks whether the surfaces converge at all.
//
//   bench_exact_projection [cells=36] [accuracy in h=0: uniform] [H=h: the unit of the report]
//
// Result (session 9): the outer surface (level 0) converges from 72 cells
// up; the skin's inner level does not, at 36, 72 or 144 cells: it has knife
// edges where the skin's inner offset meets itself inside limbs, and the
// Newton projection there jumps across them. See docs/mesh-quality.md,
// Known limits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <vector>

#include "bench/bench_scene.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/sampled_scene.h"

using namespace strata;

int main(int argc, char** argv) {
    const int cells = argc > 1 ? std::atoi(argv[1]) : 36;
    const double acc = argc > 2 ? std::atof(argv[2]) : 0;
    const double h36 = argc > 3 ? std::atof(argv[3]) : 0;
    const std::string arm = "/work/shared/data/meshes/armadillo.obj";
    if (!std::filesystem::exists(arm)) {
        std::printf("skipped: %s is absent\n", arm.c_str());
        return 0;
    }
    auto lm = bench::layered_armadillo(arm);
    SamplingOptions so;
    so.resolution = cells;
    LatticeOptions lo;
    lo.progress = false;
    if (acc > 0) lo.adaptive = true, so.tets_per_cell = 0;
    SampledScene ss = sample_scene(lm.scene, so);
    if (acc > 0) lo.adaptive_accuracy = acc * ss.grid.h;
    TetModel m = mesh_lattice(ss, lm.scene.materials, lo);
    const double H = h36 > 0 ? h36 : ss.grid.h;
    std::printf("cells %d h %.4g, H %.4g, tets %d\n", cells, ss.grid.h, H, m.num_tets());
    const MeshField& f = *lm.field;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        const double L = s.b == kNoMaterial ? 0.0 : -lm.skin;
        std::vector<Vec3> P = s.mesh.positions;
        std::vector<std::array<int32_t, 3>> T = s.mesh.triangles;
        auto err = [&](const Vec3& p) { return std::abs(f.eval(p) - L); };
        auto project = [&](Vec3 p) {
            for (int it = 0; it < 4; ++it) {
                const double e = 1e-4 * H;
                const double d = f.eval(p) - L;
                Vec3 g{(f.eval(p + Vec3{e, 0, 0}) - f.eval(p - Vec3{e, 0, 0})) / (2 * e),
                       (f.eval(p + Vec3{0, e, 0}) - f.eval(p - Vec3{0, e, 0})) / (2 * e),
                       (f.eval(p + Vec3{0, 0, e}) - f.eval(p - Vec3{0, 0, e})) / (2 * e)};
                const double gg = dot(g, g);
                if (gg < 1e-12) break;
                p = p - g * (d / gg);
            }
            return p;
        };
        for (Vec3& p : P) p = project(p);
        for (int round = 0; round <= 8; ++round) {
            double worst = 0;
            std::map<std::pair<int, int>, int> mid;
            std::vector<char> bad(T.size(), 0);
            std::size_t nbad = 0;
            for (std::size_t t = 0; t < T.size(); ++t) {
                const Vec3 &a = P[T[t][0]], &b = P[T[t][1]], &c = P[T[t][2]];
                double e = 0;
                for (const Vec3& p : {a, (a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5, (a + b + c) / 3.0}) e = std::max(e, err(p));
                worst = std::max(worst, e);
                if (e > 0.08 * H) bad[t] = 1, ++nbad;
            }
            std::printf("iface %d|%d round %d: %zu tris, worst %.3f H, %zu over 0.08 H\n", s.a, s.b, round, T.size(), worst / H, nbad);
            std::fflush(stdout);
            if (!nbad || round == 8) break;
            // split the longest edge of each bad triangle
            auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
            for (std::size_t t = 0; t < T.size(); ++t) {
                if (!bad[t]) continue;
                int best = 0;
                double bl = -1;
                for (int e = 0; e < 3; ++e) {
                    const double l = length(P[T[t][e]] - P[T[t][(e + 1) % 3]]);
                    if (l > bl) bl = l, best = e;
                }
                auto k = key(T[t][best], T[t][(best + 1) % 3]);
                if (!mid.count(k)) {
                    mid[k] = static_cast<int>(P.size());
                    P.push_back(project((P[k.first] + P[k.second]) * 0.5));
                }
            }
            std::vector<std::array<int32_t, 3>> out;
            std::vector<std::array<int32_t, 3>> work(T.begin(), T.end());
            // split triangles along any marked edges (repeatedly)
            while (!work.empty()) {
                auto tr = work.back();
                work.pop_back();
                int e = -1;
                for (int q = 0; q < 3; ++q)
                    if (mid.count(key(tr[q], tr[(q + 1) % 3]))) { e = q; break; }
                if (e < 0) { out.push_back(tr); continue; }
                const int a = tr[e], b = tr[(e + 1) % 3], c = tr[(e + 2) % 3], mm = mid[key(a, b)];
                work.push_back({a, mm, c});
                work.push_back({mm, b, c});
            }
            T = out;
        }
    }
}
