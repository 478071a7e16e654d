// Mesh signed distance throughput: MeshField::sample on armadillo.obj at
// 128^3 and 256^3 (exact band of 3 voxels, then fast marching over the
// whole grid, and the band alone), next to OpenVDB's meshToLevelSet at the
// same 3-voxel half width and meshToSignedDistanceField covering the same
// grid, in the same program. Also checks that the two agree in the band.
//
// usage: bench_mesh_sdf_vdb [mesh.obj [resolution ...]]
//        (default: the shared armadillo at 128 and 256; OpenVDB's whole-grid
//        meshToSignedDistanceField only runs up to 128, it takes minutes at 256)
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"

using namespace strata;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <typename F>
double best_of(int runs, F&& f) {
    double best = 1e300;
    for (int r = 0; r < runs; ++r) {
        auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, seconds_since(t0));
    }
    return best;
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

        std::vector<float> full, band_only;
        const int runs = res <= 128 ? 3 : 2;
        double t_full = best_of(runs, [&] { field->sample(g, 1e30, full); });
        double t_band = best_of(runs, [&] { field->sample(g, 3 * g.h, band_only); });

        auto xform = openvdb::math::Transform::createLinearTransform(g.h);
        xform->postTranslate(openvdb::Vec3d(g.origin.x, g.origin.y, g.origin.z));
        openvdb::FloatGrid::Ptr vdb_band, vdb_full;
        double t_vdb_band = best_of(runs, [&] {
            vdb_band = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, tris, 3.0f);
        });
        // Bands wide enough to cover the whole grid (in voxels).
        const float cover = static_cast<float>(std::max({g.nx, g.ny, g.nz}));
        double t_vdb_full = -1;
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

        std::printf("strata  band 3 + fast marching, whole grid: %7.3f s  %7.1f M voxels/s\n", t_full,
                    voxels / t_full / 1e6);
        std::printf("strata  band 3 only (march stops at 3h):    %7.3f s  %7.1f M voxels/s\n", t_band,
                    voxels / t_band / 1e6);
        std::printf("openvdb meshToLevelSet, half width 3:       %7.3f s  %7.1f M voxels/s (%zu active)\n", t_vdb_band,
                    voxels / t_vdb_band / 1e6, static_cast<std::size_t>(vdb_band->activeVoxelCount()));
        if (t_vdb_full > 0)
            std::printf("openvdb meshToSignedDistanceField, whole:   %7.3f s  %7.1f M voxels/s\n", t_vdb_full,
                        voxels / t_vdb_full / 1e6);
        std::printf("ratio   openvdb band / strata band:          %7.2f x\n", t_vdb_band / t_band);
        std::printf("ratio   openvdb band / strata whole grid:    %7.2f x\n", t_vdb_band / t_full);
        if (t_vdb_full > 0) std::printf("ratio   openvdb whole / strata whole grid:   %7.2f x\n", t_vdb_full / t_full);
        std::printf("band agreement with openvdb: max |diff| = %.3g h over %zu voxels of equal sign;\n"
                    "  signs differ at %zu voxels, where the winding number agrees with strata at %zu\n",
                    max_diff / g.h, compared - sign_differs, sign_differs, winding_sides_with_strata);
    }
    return 0;
}
