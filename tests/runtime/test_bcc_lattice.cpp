// The body-centred cubic background lattice (runtime/bcc_lattice.h,
// LatticeOptions::kind = Bcc): counts, volumes and conformity of the raw
// lattice for arbitrary kept cells, and the full mesher on nested spheres
// (volumes against analytic ones, interface distance, angles, radius ratio,
// determinism).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "runtime/bcc_lattice.h"
#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/tet_quality.h"
#include "tet_test_util.h"

namespace strata::test {
namespace {

// The raw BCC tets of the kept cells as a model: lattice points at integer
// coordinates times h, centres at the cell centres.
TetModel raw_bcc(int cx, int cy, int cz, const std::vector<uint8_t>& kept, double h, int rows) {
    const int nx = cx + 1, ny = cy + 1, nz = cz + 1;
    const int32_t G = nx * ny * nz;
    std::vector<int32_t> centre;
    const int32_t n = detail::number_bcc_centres(kept, G, centre);
    TetModel m;
    m.positions.resize(static_cast<std::size_t>(G + n));
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) m.positions[(k * ny + j) * nx + i] = Vec3{i * h, j * h, k * h};
    for (int k = 0; k < cz; ++k)
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                const int32_t c = centre[(k * cy + j) * cx + i];
                if (c >= 0) m.positions[c] = Vec3{(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h};
            }
    std::vector<detail::TetChunk> chunks;
    detail::bcc_lattice_tets(nx, ny, nz, centre, rows, chunks);
    for (const auto& ch : chunks) m.tets.insert(m.tets.end(), ch.tets.begin(), ch.tets.end());
    m.tet_material.assign(m.tets.size(), 0);
    m.materials = table({"solid"});
    return m;
}

// The six dihedral angles of tet t (degrees), from its face normals.
std::array<double, 6> dihedrals(const TetModel& m, int32_t t) {
    const Tet& k = m.tets[t];
    static const int E[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2}, {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    std::array<double, 6> out{};
    for (int e = 0; e < 6; ++e) {
        const Vec3 a = m.positions[k[E[e][0]]], b = m.positions[k[E[e][1]]];
        const Vec3 c = m.positions[k[E[e][2]]], d = m.positions[k[E[e][3]]];
        const Vec3 u = normalize(b - a);
        // the directions from the edge to the two other vertices, orthogonal to it
        Vec3 pc = (c - a) - u * dot(c - a, u), pd = (d - a) - u * dot(d - a, u);
        out[e] = std::acos(std::clamp(dot(pc, pd) / (length(pc) * length(pd)), -1.0, 1.0)) * 180 / M_PI;
    }
    return out;
}

TEST(BccLattice, FullBoxIsTwelveCongruentTetsPerCellFillingTheBox) {
    const int cx = 5, cy = 4, cz = 3;
    const double h = 0.25;
    const TetModel m = raw_bcc(cx, cy, cz, std::vector<uint8_t>(cx * cy * cz, 1), h, 2);
    EXPECT_EQ(conformity_problems(m), "");
    // each cell's six faces give it two tets each (half of a shared face's
    // four, or its boundary pyramid's two)
    EXPECT_EQ(m.num_tets(), 12 * cx * cy * cz);
    double total = 0;
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        // octahedron of two centres over a face (h^3 / 3) in four, or a
        // half-cell pyramid (h^3 / 6) in two: h^3 / 12 either way
        EXPECT_NEAR(m.tet_volume(t), h * h * h / 12, 1e-12);
        total += m.tet_volume(t);
    }
    EXPECT_NEAR(total, cx * h * cy * h * cz * h, 1e-12);
    // tets with two centres are the BCC tet: dihedral angles 60 and 90
    const int32_t G = (cx + 1) * (cy + 1) * (cz + 1);
    int bcc = 0;
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        const Tet& k = m.tets[t];
        if ((k[0] >= G) + (k[1] >= G) + (k[2] >= G) + (k[3] >= G) != 2) continue;
        ++bcc;
        for (double a : dihedrals(m, t)) EXPECT_TRUE(std::abs(a - 60) < 1e-9 || std::abs(a - 90) < 1e-9) << a;
    }
    // 4 per shared face
    EXPECT_EQ(bcc, 4 * ((cx - 1) * cy * cz + cx * (cy - 1) * cz + cx * cy * (cz - 1)));
}

TEST(BccLattice, AnyManifoldSetOfKeptCellsGivesAConformingMeshOfItsVolume) {
    // Kept cells: a random staircase (k below a height non-increasing in i
    // and j: its boundary is a sphere) with isolated interior holes (each
    // closed by six inward pyramids). Cells touching only along an edge
    // would make a non-manifold boundary, which the checker rejects, so the
    // shapes avoid them.
    const int cx = 8, cy = 7, cz = 6;
    const double h = 0.5;
    std::mt19937 rng(7);
    for (int trial = 0; trial < 5; ++trial) {
        std::vector<int> H(cx * cy);
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                int cap = cz;
                if (i > 0) cap = std::min(cap, H[j * cx + i - 1]);
                if (j > 0) cap = std::min(cap, H[(j - 1) * cx + i]);
                H[j * cx + i] = std::max(0, cap - static_cast<int>(rng() % 2));
            }
        H[0] = std::max(H[0], 1);
        std::vector<uint8_t> kept(cx * cy * cz, 0);
        auto at = [&](int i, int j, int k) { return (k * cy + j) * cx + i; };
        for (int k = 0; k < cz; ++k)
            for (int j = 0; j < cy; ++j)
                for (int i = 0; i < cx; ++i) kept[at(i, j, k)] = k < H[j * cx + i];
        std::vector<uint8_t> base = kept;
        int holes = 0;
        for (int k = 1; k + 1 < cz; ++k)
            for (int j = 1; j + 1 < cy; ++j)
                for (int i = 1; i + 1 < cx; ++i) {
                    bool ok = rng() % 2 == 0;
                    for (int d = 0; d < 27 && ok; ++d) {
                        const int a = at(i + d % 3 - 1, j + (d / 3) % 3 - 1, k + d / 9 - 1);
                        ok = base[a] && kept[a];  // all around kept, no hole next to it
                    }
                    if (ok) kept[at(i, j, k)] = 0, ++holes;
                }
        std::size_t n = 0;
        for (uint8_t b : kept) n += b;
        for (int rows : {1, 4, 100}) {
            const TetModel m = raw_bcc(cx, cy, cz, kept, h, rows);
            ASSERT_EQ(conformity_problems(m), "") << "trial " << trial << " rows " << rows << " holes " << holes;
            EXPECT_EQ(m.num_tets(), static_cast<int32_t>(12 * n));
            double total = 0;
            for (int32_t t = 0; t < m.num_tets(); ++t) total += m.tet_volume(t);
            EXPECT_NEAR(total, n * h * h * h, 1e-9);
        }
        if (trial == 0) {
            EXPECT_GT(holes, 0);
        }
    }
}

TEST(BccLattice, MesherKeepsTheCellsOfTheFiveTetPath) {
    // a ball, no warping: a cell is kept iff its smallest corner value is
    // inside (material there, or the level 0 within the corner range)
    SampledScene s;
    s.grid = cube_grid(1.1, 12);
    s.volumes.push_back(sample(s.grid, "ball", sphere({0.05, -0.02, 0.03}, 0.8), {{-INFINITY, 0.0, mat(0)}}));
    std::size_t cells = 0;
    const Grid& g = s.grid;
    for (int k = 0; k + 1 < g.nz; ++k)
        for (int j = 0; j + 1 < g.ny; ++j)
            for (int i = 0; i + 1 < g.nx; ++i) {
                float mn = INFINITY;
                for (int q = 0; q < 8; ++q)
                    mn = std::min(mn, s.volumes[0].values[g.index(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1))]);
                cells += mn <= 0;
            }
    LatticeOptions o = quiet_lattice();
    o.warp = 0;
    o.kind = LatticeKind::Bcc;
    LatticeStats st;
    const TetModel m = mesh_lattice(s, table({"ball"}), o, &st);
    EXPECT_EQ(st.lattice_tets, 12 * cells);
    EXPECT_EQ(conformity_problems(m), "");
    LatticeOptions five = o;
    five.kind = LatticeKind::Five;
    const double want = ball_volume(0.8), err5 = std::abs(material_volumes(mesh_lattice(s, table({"ball"}), five))[0] - want);
    // the centres' tricubic values make the error smaller than the
    // five-tet lattice's (measured 1.3 % against 2.6 % at this spacing;
    // 3.3 % with trilinear centre values)
    EXPECT_LT(std::abs(material_volumes(m)[0] - want), err5);
}

TEST(BccLattice, NestedSpheresReachMeanRadiusRatioOfPointEight) {
    const SampledScene s = nested_layers(32);
    const double h = s.grid.h;
    LatticeOptions five = quiet_lattice(), bcc = quiet_lattice();
    five.kind = LatticeKind::Five;
    bcc.kind = LatticeKind::Bcc;
    LatticeStats st;
    const TetModel a = mesh_lattice(s, table({"crust", "mantle", "core"}), five);
    const TetModel b = mesh_lattice(s, table({"crust", "mantle", "core"}), bcc, &st);
    EXPECT_EQ(conformity_problems(b), "");
    for (int k = 0; k < 3; ++k)
        EXPECT_EQ(conformity_problems(b, [&](int t) { return b.tet_material[t] == k; }), "") << "material " << k;
    EXPECT_GT(st.warped, 1000u);
    EXPECT_EQ(st.warp_refused_incomplete, 0u);
    const QualityStats qa = measure_quality(a), qb = measure_quality(b);
    // the five-tet lattice averages (1 + 4 * 0.732) / 5 = 0.786 before the
    // cuts; the BCC tets have 0.949
    EXPECT_LT(qa.mean_radius_ratio, 0.8);
    EXPECT_GE(qb.mean_radius_ratio, 0.8);
    // BCC tets (60..90 degrees) warped at 0.3 then cut. Measured here:
    // 16.6 / 150.6 degrees, mean radius ratio 0.874 (five-tet: 0.722);
    // on bench_warp's spheres at 24..64 cells 15.7..16.6 / 147..149. The
    // bounds leave a margin, and are tighter than the five-tet test's 12 / 162.
    EXPECT_GE(qb.min_dihedral_deg, 14.0);
    EXPECT_LE(qb.max_dihedral_deg, 160.0);
    EXPECT_EQ(count_tets_below_dihedral(b, 10), 0u);
    // tricubic centre values: measured 0.54 % against the five-tet 1.15 %
    EXPECT_LT(nested_volume_error(b), 0.75 * nested_volume_error(a));
    EXPECT_LT(nested_interface_distance(b), 0.1 * h);
}

TEST(BccLattice, ClampedFarFieldValuesMakeNoSpuriousCrossings) {
    // A sampler's +inf beyond a narrow band is clamped far beyond the
    // levels; a centre's cubic stencil reaching such samples would overshoot
    // to the other side of the level (the mesher then uses the trilinear
    // value).
    SampledScene s;
    s.grid = cube_grid(1.1, 16);
    const double h = s.grid.h, band = 1.5 * h;
    s.volumes.push_back(sample(s.grid, "ball", [&](const Vec3& p) {
        const double d = length(p) - 0.7;
        return d > band ? INFINITY : d;
    }, {{-INFINITY, 0.0, mat(0)}}));
    LatticeOptions o = quiet_lattice();
    o.kind = LatticeKind::Bcc;
    const TetModel m = mesh_lattice(s, table({"ball"}), o);
    EXPECT_EQ(conformity_problems(m), "");
    // every real crossing is in a cell the sphere passes through
    std::size_t far = 0;
    for (const Vec3& p : m.positions) far += length(p) > 0.7 + std::sqrt(3.0) * h;
    EXPECT_EQ(far, 0u);
    LatticeOptions five = o;
    five.kind = LatticeKind::Five;
    const double want = ball_volume(0.7), err5 = std::abs(material_volumes(mesh_lattice(s, table({"ball"}), five))[0] - want);
    // near the band's edge the centres fall back to trilinear values, a
    // little less accurate than the five-tet lattice here (2.8 % against
    // 2.1 %); a cubic stencil over the clamped samples gave 21 %
    EXPECT_LT(std::abs(material_volumes(m)[0] - want), err5 + 0.01 * want);
}

TEST(BccLattice, SameModelForAnyThreadCount) {
    const SampledScene s = nested_precedence(20);
    LatticeOptions o = quiet_lattice();
    o.kind = LatticeKind::Bcc;
    TetModel one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = mesh_lattice(s, table({"crust", "mantle", "core"}), o);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = mesh_lattice(s, table({"crust", "mantle", "core"}), o);
    }
    EXPECT_EQ(conformity_problems(two), "");
    EXPECT_EQ(one.tets, two.tets);
    EXPECT_EQ(one.positions, two.positions);
}

}  // namespace
}  // namespace strata::test
