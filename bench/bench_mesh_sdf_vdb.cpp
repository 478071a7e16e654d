// Mesh signed distance throughput: MeshField::sample on armadillo.obj at
// 128^3 and 256^3 (exact band of 3 voxels, then the extension over the whole
// grid by closest-point propagation, and the band alone), next to the old
// extension (fast marching from the same band) and OpenVDB's meshToLevelSet
// at the same 3-voxel half width (and meshToSignedDistanceField covering the
// grid at 128), in the same program. Reports wall and CPU seconds (the
// machine is shared), and the accuracy of both extensions against the exact
// distance (AABB tree) at random vertices beyond the band.
//
// usage: bench_mesh_sdf_vdb [mesh.obj [resolution ...]]
//        (default: the shared armadillo at 128 and 256; OpenVDB's whole-grid
//        meshToSignedDistanceField only runs up to 128, it takes minutes at 256)
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench_timing.h"
#include "runtime/fast_marching.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"

using namespace strata;

namespace {

using bench::cpu_seconds;
using bench::seconds_since;

struct Timing {
    double wall = 1e300, cpu = 1e300;  // best of the runs, each
};

template <typename F>
Timing best_of(int runs, F&& f) {
    Timing t;
    for (int r = 0; r < runs; ++r) {
        auto t0 = std::chrono::steady_clock::now();
        double c0 = cpu_seconds();
        f();
        t.wall = std::min(t.wall, seconds_since(t0));
        t.cpu = std::min(t.cpu, cpu_seconds() - c0);
    }
    return t;
}

std::string default_mesh() {
    for (std::string base : {std::string(std::getenv("STRATA_SHARED_DIR") ? std::getenv("STRATA_SHARED_DIR") : ""),
                             std::string("../shared"), std::string("../../shared"), std::string("/work/shared")}) {
        if (base.empty()) continue;
        std::string p = base + "/data/meshes/armadillo.obj";
        if (std::filesystem::exists(p)) return p;
    }
    return "armadillo.obj";
}

}  // namespace

int main(int argc, char** argv) {
    const std::string path = argc > 1 ? argv[1] : default_mesh();
    openvdb::initialize();
    TriangleMesh mesh;
    try {
        mesh = read_mesh(path);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_mesh_sdf_vdb: %s\n", e.what());
        return 66;
    }
    std::printf("mesh %s: %zu vertices, %zu triangles\n", path.c_str(), mesh.num_vertices(), mesh.num_triangles());
    auto t0 = std::chrono::steady_clock::now();
    auto field = make_mesh_field(mesh, path);
    std::printf("MeshField setup (topology, self-intersection test, AABB tree): %.3f s\n", seconds_since(t0));

    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> tris;
    for (const auto& v : mesh.vertices) points.emplace_back(float(v.x), float(v.y), float(v.z));
    for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);

    std::vector<int> resolutions;
    for (int a = 2; a < argc; ++a) resolutions.push_back(std::atoi(argv[a]));
    if (resolutions.empty()) resolutions = {128, 256};
    for (int res : resolutions) {
        Grid g = Grid::covering(mesh.bounds(), res - 8);
        g = Grid::covering(mesh.bounds().grown(4 * g.h), res - 1);  // res vertices along the longest axis
        const double voxels = static_cast<double>(g.size());
        std::printf("\n== grid %d x %d x %d (%.1f M vertices), h = %.5g\n", g.nx, g.ny, g.nz, voxels / 1e6, g.h);

        std::vector<float> full, band_only, old_full;
        const int runs = res <= 128 ? 3 : 2;
        Timing t_full = best_of(runs, [&] { field->sample(g, 1e30, full); });
        Timing t_band = best_of(runs, [&] { field->sample(g, 3 * g.h, band_only); });
        // The old extension: fast marching over the whole grid from the same band.
        const float fwidth = static_cast<float>(3 * g.h);
        Timing t_fmm = best_of(runs, [&] {
            old_full = band_only;
            std::vector<std::uint8_t> known(g.size());
            for (std::size_t i = 0; i < g.size(); ++i) known[i] = std::fabs(old_full[i]) < fwidth ? 1 : 0;
            fast_march(g, old_full, known);
        });

        auto xform = openvdb::math::Transform::createLinearTransform(g.h);
        xform->postTranslate(openvdb::Vec3d(g.origin.x, g.origin.y, g.origin.z));
        openvdb::FloatGrid::Ptr vdb_band, vdb_full;
        Timing t_vdb_band = best_of(runs, [&] {
            vdb_band = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, tris, 3.0f);
        });
        // Bands wide enough to cover the whole grid (in voxels).
        const float cover = static_cast<float>(std::max({g.nx, g.ny, g.nz}));
        Timing t_vdb_full;
        if (res <= 128)
            t_vdb_full = best_of(1, [&] {
                vdb_full = openvdb::tools::meshToSignedDistanceField<openvdb::FloatGrid>(
                    *xform, points, tris, std::vector<openvdb::Vec4I>(), cover, cover);
            });

        // Agreement in the band (VDB stores world-space distances). Where the
        // signs differ, the winding number says who is right.
        double max_diff = 0;
        std::size_t compared = 0, sign_differs = 0, winding_sides_with_strata = 0;
        auto acc = vdb_band->getConstAccessor();
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    float ours = full[g.index(i, j, k)];
                    if (std::fabs(ours) > 2.5 * g.h) continue;
                    openvdb::Coord c(i, j, k);
                    if (!acc.isValueOn(c)) continue;
                    float theirs = acc.getValue(c);
                    ++compared;
                    if ((ours < 0) != (theirs < 0) && std::fabs(ours) > 0.05 * g.h) {
                        ++sign_differs;
                        bool inside = std::fabs(field->winding_number(g.point(i, j, k))) > 0.5;
                        winding_sides_with_strata += inside == (ours < 0);
                        continue;
                    }
                    max_diff = std::max(max_diff, std::fabs(double(theirs) - ours));
                }

        // Accuracy beyond the band against the exact signed distance (AABB tree).
        std::mt19937 rng(7);
        std::uniform_int_distribution<std::size_t> pick(0, g.size() - 1);
        double new_max = 0, new_sum = 0, old_max = 0, old_sum = 0;
        std::size_t checked = 0, new_exact = 0, sign_wrong_new = 0, sign_wrong_old = 0;
        const std::size_t samples = res <= 128 ? 100000 : 50000;
        while (checked < samples) {
            std::size_t idx = pick(rng);
            if (std::fabs(band_only[idx]) < fwidth) continue;
            int i = static_cast<int>(idx % g.nx), j = static_cast<int>((idx / g.nx) % g.ny),
                k = static_cast<int>(idx / (static_cast<std::size_t>(g.nx) * g.ny));
            double ref = field->eval(g.point(i, j, k));
            double en = std::fabs(full[idx] - ref), eo = std::fabs(old_full[idx] - ref);
            sign_wrong_new += (full[idx] < 0) != (ref < 0);
            sign_wrong_old += (old_full[idx] < 0) != (ref < 0);
            new_max = std::max(new_max, en);
            old_max = std::max(old_max, eo);
            new_sum += en;
            old_sum += eo;
            new_exact += en <= 1e-6 * g.h + 1e-6 * std::fabs(ref);
            ++checked;
        }

        const double ext_wall = t_full.wall - t_band.wall, ext_cpu = t_full.cpu - t_band.cpu;
        auto line = [&](const char* what, const Timing& t) {
            std::printf("%-46s %7.3f s wall %6.1f M voxels/s | %7.3f s cpu %6.1f M voxels/cpu-s\n", what, t.wall,
                        voxels / t.wall / 1e6, t.cpu, voxels / t.cpu / 1e6);
        };
        line("strata  whole grid (band 3 + closest points)", t_full);
        line("strata  band 3 only (signs beyond)", t_band);
        line("strata  extension alone (whole - band)", Timing{ext_wall, ext_cpu});
        line("old     extension: fast marching from band", t_fmm);
        line("old     whole grid (band 3 + fast marching)", Timing{t_band.wall + t_fmm.wall, t_band.cpu + t_fmm.cpu});
        line("openvdb meshToLevelSet, half width 3", t_vdb_band);
        if (res <= 128) line("openvdb meshToSignedDistanceField, whole", t_vdb_full);
        std::printf("ratio   old FMM extension / new extension:  %7.2f x wall  %7.2f x cpu\n", t_fmm.wall / ext_wall,
                    t_fmm.cpu / ext_cpu);
        std::printf("ratio   old whole / new whole grid:          %7.2f x wall  %7.2f x cpu\n",
                    (t_band.wall + t_fmm.wall) / t_full.wall, (t_band.cpu + t_fmm.cpu) / t_full.cpu);
        std::printf("ratio   openvdb band / strata band:          %7.2f x wall  %7.2f x cpu\n", t_vdb_band.wall / t_band.wall,
                    t_vdb_band.cpu / t_band.cpu);
        std::printf("ratio   openvdb band / strata whole grid:    %7.2f x wall  %7.2f x cpu\n", t_vdb_band.wall / t_full.wall,
                    t_vdb_band.cpu / t_full.cpu);
        if (res <= 128)
            std::printf("ratio   openvdb whole / strata whole grid:   %7.2f x wall  %7.2f x cpu\n",
                        t_vdb_full.wall / t_full.wall, t_vdb_full.cpu / t_full.cpu);
        std::printf("band agreement with openvdb: max |diff| = %.3g h over %zu voxels of equal sign;\n"
                    "  signs differ at %zu voxels, where the winding number agrees with strata at %zu\n",
                    max_diff / g.h, compared - sign_differs, sign_differs, winding_sides_with_strata);
        std::printf("beyond the band, vs exact at %zu random vertices:\n"
                    "  closest points: max %.4f h, mean %.6f h, exact (1e-6) at %.2f%%, wrong sign %zu\n"
                    "  fast marching:  max %.4f h, mean %.6f h, wrong sign %zu\n",
                    checked, new_max / g.h, new_sum / checked / g.h, 100.0 * new_exact / checked, sign_wrong_new,
                    old_max / g.h, old_sum / checked / g.h, sign_wrong_old);
    }
    return 0;
}
