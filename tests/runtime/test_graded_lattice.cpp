// Graded lattice (Kuhn triangulation + newest-vertex bisection): tiling of
// the box, conformity from a face map of the output, no vertex inside an
// edge, grading, refinement near a sphere, dropping, determinism across
// thread counts, and the dihedral angles derived by hand for the three Kuhn
// similarity classes. Everything is checked from the output tets alone.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <unordered_set>

#include "runtime/errors.h"
#include "runtime/graded_lattice.h"

namespace strata {
namespace {

using P3 = std::array<long long, 3>;

struct Lattice {
    int nx, ny, nz;
    long long cells() const { return static_cast<long long>(nx - 1) * (ny - 1) * (nz - 1); }
    P3 at(int32_t id) const { return {id % nx, (id / nx) % ny, id / (static_cast<long long>(nx) * ny)}; }
    bool on_boundary(const std::array<int32_t, 3>& f) const {
        const int n[3] = {nx, ny, nz};
        for (int a = 0; a < 3; ++a) {
            bool lo = true, hi = true;
            for (int32_t v : f) {
                long long c = at(v)[a];
                lo = lo && c == 0;
                hi = hi && c == n[a] - 1;
            }
            if (lo || hi) return true;
        }
        return false;
    }
};

// 6 * volume in lattice units (exact).
long long six_volume(const Lattice& L, const Tet& t) {
    P3 a = L.at(t[0]), b = L.at(t[1]), c = L.at(t[2]), d = L.at(t[3]);
    long long u[3], v[3], w[3];
    for (int i = 0; i < 3; ++i) u[i] = b[i] - a[i], v[i] = c[i] - a[i], w[i] = d[i] - a[i];
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

// log2 of 6 * volume: 3 * level - step for a tet of the hierarchy.
int size_exponent(long long six_vol) {
    int e = 0;
    while ((1LL << e) < six_vol) ++e;
    EXPECT_EQ(1LL << e, six_vol) << "tet volume is not a power of two times 1/6";
    return e;
}

uint64_t face_key(std::array<int32_t, 3> f) {
    std::sort(f.begin(), f.end());
    return (static_cast<uint64_t>(f[0]) << 42) | (static_cast<uint64_t>(f[1]) << 21) | static_cast<uint64_t>(f[2]);
}

// Outward faces (opposite vertex f, counter-clockwise from outside for a
// positive tet).
constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct FaceUse {
    int count = 0;
    int32_t tet[2] = {-1, -1};
    bool parity[2] = {false, false};
};

bool parity_of(std::array<int32_t, 3> f) {
    // even rotation of the sorted triple?
    int inversions = (f[0] > f[1]) + (f[0] > f[2]) + (f[1] > f[2]);
    return inversions % 2 == 0;
}

std::unordered_map<uint64_t, FaceUse> face_map(const std::vector<Tet>& tets) {
    std::unordered_map<uint64_t, FaceUse> faces;
    faces.reserve(tets.size() * 3);
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (const auto& fv : kFaces) {
            std::array<int32_t, 3> f{tets[t][fv[0]], tets[t][fv[1]], tets[t][fv[2]]};
            FaceUse& u = faces[face_key(f)];
            if (u.count < 2) {
                u.tet[u.count] = static_cast<int32_t>(t);
                u.parity[u.count] = parity_of(f);
            }
            ++u.count;
        }
    return faces;
}

std::array<int32_t, 3> unkey(uint64_t k) {
    const uint64_t m = (1u << 21) - 1;
    return {static_cast<int32_t>(k >> 42), static_cast<int32_t>((k >> 21) & m), static_cast<int32_t>(k & m)};
}

// Tiling + conformity: positive tets whose volumes sum to the box, every
// face used once (on the box boundary) or twice with opposite orientations
// (a hanging node leaves an unmatched face inside), and no mesh vertex at an
// edge's midpoint (where bisection would put one). Returns the face map.
std::unordered_map<uint64_t, FaceUse> expect_conforming_tiling(const Lattice& L, const std::vector<Tet>& tets) {
    long long total = 0;
    std::unordered_set<int32_t> verts;
    for (const Tet& t : tets) {
        long long v6 = six_volume(L, t);
        EXPECT_GT(v6, 0);
        total += v6;
        for (int32_t v : t) {
            EXPECT_GE(v, 0);
            EXPECT_LT(v, static_cast<long long>(L.nx) * L.ny * L.nz);
            verts.insert(v);
        }
    }
    EXPECT_EQ(total, 6 * L.cells()) << "tets do not tile the box";
    auto faces = face_map(tets);
    std::size_t unmatched_inside = 0, overused = 0, same_side = 0;
    for (const auto& [k, u] : faces) {
        if (u.count > 2) ++overused;
        else if (u.count == 1 && !L.on_boundary(unkey(k))) ++unmatched_inside;
        else if (u.count == 2 && u.parity[0] == u.parity[1]) ++same_side;
    }
    EXPECT_EQ(overused, 0u);
    EXPECT_EQ(unmatched_inside, 0u) << "faces inside the box with one tet: hanging nodes";
    EXPECT_EQ(same_side, 0u) << "neighbours on the same side of a face: overlap";
    std::size_t on_edges = 0;
    for (const Tet& t : tets)
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b) {
                P3 p = L.at(t[a]), q = L.at(t[b]);
                if ((p[0] + q[0]) % 2 || (p[1] + q[1]) % 2 || (p[2] + q[2]) % 2) continue;
                int32_t m = static_cast<int32_t>((p[0] + q[0]) / 2 + L.nx * ((p[1] + q[1]) / 2 + L.ny * ((p[2] + q[2]) / 2)));
                if (verts.count(m)) ++on_edges;
            }
    EXPECT_EQ(on_edges, 0u) << "mesh vertices in the middle of edges";
    return faces;
}

// Largest difference of size exponents across interior faces.
int max_grading_jump(const Lattice& L, const std::vector<Tet>& tets, const std::unordered_map<uint64_t, FaceUse>& faces) {
    int worst = 0;
    for (const auto& [k, u] : faces)
        if (u.count == 2) {
            int a = size_exponent(six_volume(L, tets[u.tet[0]])), b = size_exponent(six_volume(L, tets[u.tet[1]]));
            worst = std::max(worst, std::abs(a - b));
        }
    return worst;
}

std::array<std::array<int, 3>, 4> coords_of(const Lattice& L, const Tet& t) {
    std::array<std::array<int, 3>, 4> v;
    for (int q = 0; q < 4; ++q) {
        P3 p = L.at(t[q]);
        v[q] = {int(p[0]), int(p[1]), int(p[2])};
    }
    return v;
}

LatticeTet box_check(const LatticeTet& t, const Lattice& L, std::atomic<int>& outside_calls) {
    for (const auto& v : t.v)
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] > L.nx - 1 || v[1] > L.ny - 1 || v[2] > L.nz - 1) ++outside_calls;
    return t;
}

// Refine every tet that may meet the sphere: a tet meeting the surface has
// every vertex within its longest edge of it.
struct SpherePredicate {
    double cx, cy, cz, r;
    double sd(const std::array<int, 3>& p) const { return std::hypot(p[0] - cx, p[1] - cy, p[2] - cz) - r; }
    bool near(const LatticeTet& t) const {
        double longest = 0, closest = INFINITY;
        for (int a = 0; a < 4; ++a) {
            closest = std::min(closest, std::abs(sd(t.v[a])));
            for (int b = a + 1; b < 4; ++b)
                longest = std::max(longest, std::hypot(t.v[a][0] - t.v[b][0], t.v[a][1] - t.v[b][1], t.v[a][2] - t.v[b][2]));
        }
        return closest <= longest;
    }
};

GradedLatticeOptions level(int L) {
    GradedLatticeOptions o;
    o.coarsest_level = L;
    return o;
}

TEST(GradedLattice, KeepEverythingTilesTheBox) {
    const std::pair<Lattice, int> cases[] = {{{14, 10, 7}, 3}, {{17, 17, 17}, 3}, {{2, 9, 4}, 3}, {{30, 20, 12}, 5}};
    for (const auto& [L, coarsest] : cases) {
        std::atomic<int> outside{0};
        GradedLatticeStats st;
        auto tets = graded_lattice_tets(
            L.nx, L.ny, L.nz,
            [&](const LatticeTet& t) {
                box_check(t, L, outside);
                return CellVerdict::Keep;
            },
            level(coarsest), &st);
        SCOPED_TRACE(std::to_string(L.nx) + "x" + std::to_string(L.ny) + "x" + std::to_string(L.nz));
        EXPECT_EQ(st.coarsest_level, coarsest);
        EXPECT_EQ(outside.load(), 0) << "predicate asked about tets outside the box";
        expect_conforming_tiling(L, tets);
        EXPECT_EQ(st.tets, tets.size());
        std::size_t sum = 0;
        for (auto n : st.per_level) sum += n;
        EXPECT_EQ(sum, tets.size());
        // 17^3 vertices = 16 cells = two 8-cell cubes per axis, 6 Kuhn tets each, untouched.
        if (L.nx == 17) {
            EXPECT_EQ(tets.size(), 8u * 6u);
            EXPECT_EQ(st.per_level[3], 48u);
        }
    }
}

TEST(GradedLattice, CoarsestLevelIsClampedToTheBox) {
    GradedLatticeStats st;
    auto keep = [](const LatticeTet&) { return CellVerdict::Keep; };
    // 2 cells per axis: one cube of 2 cells (L = 1) is all it needs.
    auto tets = graded_lattice_tets(3, 3, 3, keep, level(5), &st);
    EXPECT_EQ(st.coarsest_level, 1);
    EXPECT_EQ(tets.size(), 6u);
    // 5 cells on the longest axis need 8-cell cubes.
    graded_lattice_tets(6, 2, 3, keep, level(9), &st);
    EXPECT_EQ(st.coarsest_level, 3);
    graded_lattice_tets(6, 2, 3, keep, level(-2), &st);
    EXPECT_EQ(st.coarsest_level, 0);
    EXPECT_EQ(st.tets, 6u * 5 * 1 * 2);
}

TEST(GradedLattice, DegenerateAndHugeLattices) {
    auto keep = [](const LatticeTet&) { return CellVerdict::Keep; };
    EXPECT_TRUE(graded_lattice_tets(1, 5, 5, keep).empty());
    EXPECT_TRUE(graded_lattice_tets(5, 0, 5, keep).empty());
    EXPECT_THROW(graded_lattice_tets(2000, 2000, 2000, keep), RuntimeError);
}

// A tet of one cell is a (reflected) Kuhn tet: its vertices form a path of
// unit steps along the three axes, one each.
bool is_kuhn_cell_tet(const Lattice& L, const Tet& t) {
    std::array<int, 4> o{0, 1, 2, 3};
    do {
        bool ok = true;
        int axes = 0;
        for (int s = 0; s < 3 && ok; ++s) {
            P3 a = L.at(t[o[s]]), b = L.at(t[o[s + 1]]);
            int moved = 0, axis = -1;
            for (int i = 0; i < 3; ++i)
                if (a[i] != b[i]) ++moved, axis = i, ok = ok && std::abs(a[i] - b[i]) == 1;
            ok = ok && moved == 1 && !(axes & (1 << axis));
            if (ok) axes |= 1 << axis;
        }
        if (ok) return true;
    } while (std::next_permutation(o.begin(), o.end()));
    return false;
}

TEST(GradedLattice, RefineEverythingGivesTheUniformKuhnLattice) {
    for (Lattice L : {Lattice{7, 8, 6}, Lattice{9, 9, 9}}) {
        std::atomic<int> outside{0};
        std::atomic<int> finest_calls{0};
        GradedLatticeStats st;
        auto tets = graded_lattice_tets(
            L.nx, L.ny, L.nz,
            [&](const LatticeTet& t) {
                box_check(t, L, outside);
                if (t.finest()) ++finest_calls;
                return CellVerdict::Refine;
            },
            level(3), &st);
        EXPECT_EQ(outside.load(), 0);
        ASSERT_EQ(static_cast<long long>(tets.size()), 6 * L.cells());
        EXPECT_EQ(finest_calls.load(), 6 * L.cells()) << "every finest tet is asked (for Keep/Drop) once";
        EXPECT_EQ(st.per_level[0], tets.size());
        for (const Tet& t : tets) {
            EXPECT_EQ(six_volume(L, t), 1);
            EXPECT_TRUE(is_kuhn_cell_tet(L, t));
        }
        expect_conforming_tiling(L, tets);
    }
}

// Dihedral angles in degrees at the six edges.
std::array<double, 6> dihedrals(const Lattice& L, const Tet& t) {
    std::array<std::array<double, 3>, 4> n;
    for (int f = 0; f < 4; ++f) {
        P3 a = L.at(t[kFaces[f][0]]), b = L.at(t[kFaces[f][1]]), c = L.at(t[kFaces[f][2]]);
        double u[3], v[3];
        for (int i = 0; i < 3; ++i) u[i] = double(b[i] - a[i]), v[i] = double(c[i] - a[i]);
        n[f] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        double len = std::sqrt(n[f][0] * n[f][0] + n[f][1] * n[f][1] + n[f][2] * n[f][2]);
        for (double& x : n[f]) x /= len;
    }
    std::array<double, 6> out;
    int e = 0;
    for (int f = 0; f < 4; ++f)
        for (int g = f + 1; g < 4; ++g) {
            double c = n[f][0] * n[g][0] + n[f][1] * n[g][1] + n[f][2] * n[g][2];
            out[e++] = 180.0 - std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;  // outward normals
        }
    return out;
}

// Coarsest level 3: the coarse cubes are the work blocks; 5: tets coarser
// than a block are handled apart and handed down (both paths).
class GradedLatticeSphere : public ::testing::TestWithParam<int> {};

TEST_P(GradedLatticeSphere, RefinementIsConformingGradedAndSparse) {
    const Lattice L{41, 41, 41};
    const SpherePredicate S{20.3, 19.6, 20.1, 13.7};
    std::atomic<int> outside{0};
    GradedLatticeStats st;
    auto tets = graded_lattice_tets(
        L.nx, L.ny, L.nz,
        [&](const LatticeTet& t) {
            box_check(t, L, outside);
            return S.near(t) ? CellVerdict::Refine : CellVerdict::Keep;
        },
        level(GetParam()), &st);
    EXPECT_EQ(st.coarsest_level, GetParam());
    EXPECT_EQ(outside.load(), 0);
    auto faces = expect_conforming_tiling(L, tets);
    // Conformity bounds the grading by itself: faces of generation g and h
    // are congruent only if |g - h| <= 1 (so at most one bisection, well
    // within the required one cube level = 3 bisections).
    EXPECT_LE(max_grading_jump(L, tets, faces), 1);
    // No leaf the predicate wants refined is left (finest excepted), and
    // every tet the surface passes through is finest.
    std::size_t crossing = 0, unrefined = 0;
    for (const Tet& t : tets) {
        LatticeTet lt;
        lt.v = coords_of(L, t);
        if (six_volume(L, t) > 1 && S.near(lt)) ++unrefined;
        bool neg = false, pos = false;
        for (int32_t v : t) {
            P3 p = L.at(v);
            double d = S.sd({int(p[0]), int(p[1]), int(p[2])});
            neg = neg || d <= 0;
            pos = pos || d >= 0;
        }
        if (neg && pos) {
            ++crossing;
            EXPECT_EQ(six_volume(L, t), 1);
        }
    }
    EXPECT_EQ(unrefined, 0u);
    EXPECT_GT(crossing, 1000u);
    // Some tets of every level 0..3 (the sphere leaves room for 8-cell cubes).
    for (int l = 0; l <= 3; ++l) EXPECT_GT(st.per_level[l], 0u) << "level " << l;
    for (int l = GetParam() + 1; l < 16; ++l) EXPECT_EQ(st.per_level[l], 0u) << "level " << l;
    const double ratio = double(tets.size()) / double(6 * L.cells());
    std::printf("[ graded ] 40^3 cells, sphere r=13.7, L=%d: %zu tets = %.3f x uniform Kuhn (6/cell), %zu predicate calls, %zu closure passes\n",
                GetParam(), tets.size(), ratio, st.predicate_calls, st.closure_passes);
    EXPECT_LT(ratio, 0.4);
    // Quality: the Kuhn tet (0,0,0),(1,0,0),(1,1,0),(1,1,1) has face normals
    // (1,0,0), (0,0,-1), (-1,1,0)/sqrt2, (0,-1,1)/sqrt2: dihedrals 45, 45, 60,
    // 90, 90, 90. Its first bisection (x0,x1,x2,centre) gives 45, 45, 60, 60,
    // 90, 120; the second (x0,x1,face centre,centre) 45, 60, 60, 90, 90, 90;
    // the third gives Kuhn tets again. So every angle is 45, 60, 90 or 120.
    double lo = 180, hi = 0;
    std::size_t other = 0;
    for (const Tet& t : tets)
        for (double a : dihedrals(L, t)) {
            lo = std::min(lo, a), hi = std::max(hi, a);
            bool known = false;
            for (double k : {45.0, 60.0, 90.0, 120.0}) known = known || std::abs(a - k) < 1e-9;
            other += !known;
        }
    EXPECT_EQ(other, 0u);
    EXPECT_NEAR(lo, 45.0, 1e-9);
    EXPECT_NEAR(hi, 120.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(GradedLattice, GradedLatticeSphere, ::testing::Values(3, 5));

// Deterministic pseudo-random marking of a tet (independent of its vertex
// order): refines about 30% of all tets anywhere, at every level, so the
// closure gets exercised in every pattern.
CellVerdict random_verdict(std::array<std::array<int, 3>, 4> v, uint64_t seed) {
    std::sort(v.begin(), v.end());
    uint64_t h = seed;
    for (const auto& p : v)
        for (int c : p) h = (h ^ static_cast<uint64_t>(c)) * 0x100000001B3ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return (h % 10) < 3 ? CellVerdict::Refine : CellVerdict::Keep;
}

TEST(GradedLattice, RandomRefinementStaysConforming) {
    for (uint64_t seed : {1u, 2u, 3u}) {
        const Lattice L{24, 21, 19};  // not a multiple of the cube size: tets stick out
        const int coarsest = seed == 3 ? 5 : 3;
        GradedLatticeStats st;
        auto tets = graded_lattice_tets(
            L.nx, L.ny, L.nz, [&](const LatticeTet& t) { return random_verdict(t.v, seed); }, level(coarsest), &st);
        SCOPED_TRACE("seed " + std::to_string(seed) + ", L " + std::to_string(coarsest));
        auto faces = expect_conforming_tiling(L, tets);
        EXPECT_LE(max_grading_jump(L, tets, faces), 1);
        EXPECT_GT(st.closure_passes, 0u);
        // No leaf the predicate wants refined is left, finest ones excepted.
        std::size_t unrefined = 0;
        for (const Tet& t : tets)
            if (six_volume(L, t) > 1 && random_verdict(coords_of(L, t), seed) == CellVerdict::Refine) ++unrefined;
        EXPECT_EQ(unrefined, 0u);
        EXPECT_GT(st.per_level[0], 0u);
        EXPECT_LT(st.per_level[0], tets.size());
    }
}

TEST(GradedLattice, DroppedTetsLeaveAConformingRemainder) {
    const Lattice L{30, 33, 27};
    const SpherePredicate S{14.2, 16.9, 12.4, 9.3};
    auto inside = [&](const std::array<std::array<int, 3>, 4>& v) {
        double x = 0, y = 0, z = 0;
        for (const auto& p : v) x += p[0], y += p[1], z += p[2];
        return std::hypot(x / 4 - S.cx, y / 4 - S.cy, z / 4 - S.cz) < S.r;
    };
    auto keep_all = graded_lattice_tets(L.nx, L.ny, L.nz, [&](const LatticeTet& t) {
        return S.near(t) ? CellVerdict::Refine : CellVerdict::Keep;
    });
    auto dropped = graded_lattice_tets(L.nx, L.ny, L.nz, [&](const LatticeTet& t) {
        if (S.near(t) && !t.finest()) return CellVerdict::Refine;
        return inside(t.v) ? CellVerdict::Drop : CellVerdict::Keep;
    });
    // Dropping does not change the refinement: the output is the full mesh
    // without the tets whose centroid is inside, in the same order.
    std::vector<Tet> expected, gone;
    for (const Tet& t : keep_all) (inside(coords_of(L, t)) ? gone : expected).push_back(t);
    EXPECT_EQ(dropped, expected);
    EXPECT_GT(gone.size(), 100u);
    expect_conforming_tiling(L, keep_all);
    // Faces with one kept tet: box boundary, or shared with a dropped tet.
    auto faces = face_map(dropped);
    auto gone_faces = face_map(gone);
    std::size_t bad = 0, overused = 0;
    for (const auto& [k, u] : faces) {
        if (u.count > 2) ++overused;
        if (u.count == 1 && !L.on_boundary(unkey(k)) && !gone_faces.count(k)) ++bad;
    }
    EXPECT_EQ(overused, 0u);
    EXPECT_EQ(bad, 0u);
}

TEST(GradedLattice, SameOutputForAnyThreadCount) {
    const Lattice L{37, 41, 33};
    const SpherePredicate S{18.5, 20.2, 15.9, 12.1};
    auto run = [&](int threads, GradedLatticeStats& st) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
        return graded_lattice_tets(
            L.nx, L.ny, L.nz,
            [&](const LatticeTet& t) {
                if (S.near(t)) return CellVerdict::Refine;
                return random_verdict(t.v, 9) == CellVerdict::Refine ? CellVerdict::Drop : CellVerdict::Keep;
            },
            level(4), &st);
    };
    GradedLatticeStats a, b;
    auto one = run(1, a);
    auto two = run(2, b);
    EXPECT_EQ(one, two);
    EXPECT_EQ(a.predicate_calls, b.predicate_calls);
    EXPECT_EQ(a.bisections, b.bisections);
    EXPECT_EQ(a.closure_passes, b.closure_passes);
    for (int l = 0; l < 16; ++l) EXPECT_EQ(a.per_level[l], b.per_level[l]);
    EXPECT_GT(one.size(), 1000u);
}

}  // namespace
}  // namespace strata
