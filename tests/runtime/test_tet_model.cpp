// TetModel: adjacency, boundary, surfaces, editing operations, spatial queries.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <set>

#include "runtime/lattice_mesher.h"
#include "runtime/model_check.h"
#include "runtime/tet_index.h"
#include "tet_test_util.h"

namespace strata {
namespace {

using namespace strata::test;
const double inf = INFINITY;

TetModel box_model(int cells, double half = 1.0) {
    SampledScene s;
    s.grid = cube_grid(half, cells);
    s.volumes.push_back(sample(s.grid, "box", [](const Vec3& p) { return p.x; },
                               {{-inf, 0.0, mat(0)}, {0.0, 10.0, mat(1)}}));
    LatticeOptions o;
    o.progress = false;
    return mesh_lattice(s, table({"left", "right"}), o);
}

TetModel ball_model(int cells) {
    SampledScene s;
    s.grid = cube_grid(1.1, cells);
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 1.0), {{-inf, -0.5, mat(1)}, {-0.5, 0.0, mat(0)}}));
    LatticeOptions o;
    o.progress = false;
    return mesh_lattice(s, table({"shell", "core"}), o);
}

TEST(TetModel, AdjacencyOfTwoTets) {
    TetModel m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    m.tets = {{0, 1, 2, 3}, {1, 2, 3, 4}};
    if (m.tet_volume(1) < 0) std::swap(m.tets[1][2], m.tets[1][3]);
    m.tet_material = {0, 0};
    m.materials = table({"a"});
    m.set_default_colors();
    m.rebuild_adjacency();
    EXPECT_EQ(m.neighbors[0][0], 1);  // face opposite vertex 0 is (1,2,3)
    EXPECT_EQ(m.neighbors[0][1], kNoNeighbor);
    int shared = 0;
    for (int f = 0; f < 4; ++f) shared += m.neighbors[1][f] == 0;
    EXPECT_EQ(shared, 1);
    EXPECT_EQ(m.boundary.size(), 6u);
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    EXPECT_EQ(conformity_problems(m), "");
    // boundary triangles face outwards: their normals point away from the centroid
    Vec3 c = (m.tet_centroid(0) + m.tet_centroid(1)) * 0.5;
    for (auto& b : m.boundary) {
        Vec3 n = cross(m.positions[b.v[1]] - m.positions[b.v[0]], m.positions[b.v[2]] - m.positions[b.v[0]]);
        EXPECT_GT(dot(n, m.positions[b.v[0]] - c), 0);
    }
}

// The vertex-to-tet index against lists gathered here: every vertex's tets
// in ascending order, on a model large enough to be counted in blocks
// (over 65536 tets), with its vertices renumbered at random and one vertex
// in no tet; the same on one thread as on all.
TEST(TetModel, TopologyListsEveryVertexsTetsInOrder) {
    TetModel m = ball_model(24);
    ASSERT_GT(m.tets.size(), 65536u);
    std::mt19937 rng(5);
    std::vector<int32_t> perm(m.positions.size() + 1);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    for (Tet& t : m.tets)
        for (int32_t& v : t) v = perm[v];
    m.positions.resize(perm.size());  // the last slot's vertex is in no tet
    std::vector<std::vector<int32_t>> want(m.positions.size());
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int32_t v : m.tets[t]) want[v].push_back(t);
    for (int threads : {1, 0}) {
        std::unique_ptr<tbb::global_control> limit;
        if (threads) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
        const TetModel::Topology topo = TetModel::Topology::build(m.tets, m.num_vertices());
        ASSERT_EQ(topo.offset.size(), m.positions.size() + 1);
        std::size_t empty = 0;
        for (int32_t v = 0; v < m.num_vertices(); ++v) {
            const std::vector<int32_t> got(topo.begin(v), topo.end(v));
            ASSERT_EQ(got, want[v]) << "vertex " << v << (threads ? ", one thread" : "");
            empty += got.empty();
        }
        EXPECT_EQ(empty, 1u);
    }
}

// Face neighbours against a map of sorted faces built here: on a lattice
// model with its vertices renumbered at random (so that the face owners and
// the lists' sizes vary), and with a face in three tets, where the first two
// tets in index order are paired and the third stays unmatched.
TEST(TetModel, AdjacencyMatchesAFaceMap) {
    TetModel m = ball_model(12);
    std::mt19937 rng(11);
    std::vector<int32_t> perm(m.positions.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Vec3> pos(m.positions.size());
    for (std::size_t v = 0; v < perm.size(); ++v) pos[perm[v]] = m.positions[v];
    m.positions = pos;
    for (Tet& t : m.tets)
        for (int32_t& v : t) v = perm[v];
    // a third tet on the first interior face (a fourth vertex far off)
    int32_t t0 = 0;
    int f0 = 0;
    while (m.neighbors[t0][f0] == kNoNeighbor)
        if (++f0 == 4) f0 = 0, ++t0;
    Tet extra;
    for (int i = 0, n = 1; i < 4; ++i)
        if (i != f0) extra[n++] = m.tets[t0][i];
    m.positions.push_back({9, 9, 9});
    extra[0] = static_cast<int32_t>(m.positions.size() - 1);
    m.tets.push_back(extra);
    m.tet_material.push_back(m.tet_material[t0]);
    m.rebuild_adjacency();

    std::map<std::array<int32_t, 3>, std::vector<std::pair<int32_t, int>>> faces;
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) faces[sorted_face(m.tets[t], f)].push_back({t, f});  // tets ascending
    std::size_t triple = 0, boundary = 0;
    for (const auto& [key, slots] : faces) {
        ASSERT_LE(slots.size(), 3u);
        triple += slots.size() == 3;
        if (slots.size() >= 2) {
            EXPECT_EQ(m.neighbors[slots[0].first][slots[0].second], slots[1].first);
            EXPECT_EQ(m.neighbors[slots[1].first][slots[1].second], slots[0].first);
        }
        for (std::size_t i = slots.size() >= 2 ? 2 : 0; i < slots.size(); ++i) {
            EXPECT_EQ(m.neighbors[slots[i].first][slots[i].second], kNoNeighbor);
            ++boundary;
        }
    }
    EXPECT_EQ(triple, 1u);
    EXPECT_EQ(m.boundary.size(), boundary);
}

TEST(TetModel, CheckDetectsBrokenModels) {
    TetModel m = box_model(3);
    ASSERT_TRUE(check_model(m).conforming());
    TetModel inverted = m;
    std::swap(inverted.tets[4][0], inverted.tets[4][1]);
    EXPECT_GT(check_model(inverted).nonpositive_tets, 0u);
    EXPECT_NE(conformity_problems(inverted), "");
    TetModel holed = m;
    holed.tets.erase(holed.tets.begin() + 40);  // an interior tet gone, stale neighbours
    holed.tet_material.erase(holed.tet_material.begin() + 40);
    holed.neighbors.erase(holed.neighbors.begin() + 40);
    EXPECT_FALSE(check_model(holed).conforming());
}

TEST(TetModel, SurfacesAndInterfaces) {
    TetModel m = ball_model(20);
    SurfaceMesh b = m.boundary_surface();
    EXPECT_NEAR(b.area() / (4 * M_PI), 1.0, 0.02);
    auto ifs = m.interface_surfaces();
    ASSERT_EQ(ifs.size(), 2u);  // shell/core, shell/air
    EXPECT_EQ(ifs[0].a, 0);
    EXPECT_EQ(ifs[0].b, 1);
    EXPECT_EQ(ifs[1].b, kNoMaterial);
    EXPECT_NEAR(ifs[0].mesh.area() / (4 * M_PI * 0.25), 1.0, 0.02);
    EXPECT_NEAR(m.material_boundary(0).area(), ifs[0].mesh.area() + b.area(), 1e-9);
    // the shell/core interface faces from the shell (0) towards the core: inward
    double flux = 0;
    for (auto& t : ifs[0].mesh.triangles) {
        const auto& p = ifs[0].mesh.positions;
        flux += dot(cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]), p[t[0]]);
    }
    EXPECT_LT(flux, 0);
}

TEST(TetModel, RemoveTetsKeepsAClosedConformingModel) {
    TetModel m = ball_model(16);
    double before = material_volumes(m)[0] + material_volumes(m)[1];
    std::vector<int32_t> gone;
    for (int32_t t = 0; t < m.num_tets(); ++t)
        if (m.tet_centroid(t).x > 0.1) gone.push_back(t);
    double removed = 0;
    for (int32_t t : gone) removed += m.tet_volume(t);
    m.remove_tets(gone);
    EXPECT_EQ(conformity_problems(m), "");
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    EXPECT_NEAR(material_volumes(m)[0] + material_volumes(m)[1], before - removed, 1e-9);
    std::vector<int> used(m.num_vertices(), 0);
    for (auto& t : m.tets)
        for (int32_t v : t) used[v] = 1;
    EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);  // no orphan vertices
    EXPECT_EQ(m.colors.size(), m.positions.size());
}

TEST(TetModel, SeparateAlongFacesSplitsInTwo) {
    TetModel m = box_model(4);
    // every face between the two materials (the plane x = 0) is cut
    std::vector<std::pair<int32_t, int>> faces;
    int on_plane = 0;
    for (const Vec3& p : m.positions) on_plane += std::abs(p.x) < 1e-12;
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) {
            int32_t o = m.neighbors[t][f];
            if (o >= 0 && m.tet_material[t] == 0 && m.tet_material[o] == 1) faces.emplace_back(t, f);
        }
    std::size_t boundary_before = m.boundary.size();
    int added = m.separate_along_faces(faces);
    EXPECT_EQ(added, on_plane);
    EXPECT_EQ(m.boundary.size(), boundary_before + 2 * faces.size());
    EXPECT_EQ(conformity_problems(m), "");
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
    // the two halves share no vertex any more
    std::set<int32_t> left, right;
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int32_t v : m.tets[t]) (m.tet_material[t] == 0 ? left : right).insert(v);
    for (int32_t v : left) EXPECT_EQ(right.count(v), 0u);
    // moving the right half leaves the left closed and untouched
    for (int32_t v : right) m.move_vertex(v, m.positions[v] + Vec3{0.5, 0, 0});
    EXPECT_EQ(conformity_problems(m), "");
}

TEST(TetModel, SeparatingOneInteriorFaceMakesACrackWithoutNewVertices) {
    TetModel m = box_model(4);
    int32_t t = -1, f = -1;
    for (int32_t k = 0; k < m.num_tets() && t < 0; ++k) {
        Vec3 c = m.tet_centroid(k);
        if (length(c) < 0.7)
            for (int g = 0; g < 4; ++g)
                if (m.neighbors[k][g] >= 0) t = k, f = g;
    }
    ASSERT_GE(t, 0);
    std::size_t before = m.boundary.size();
    EXPECT_EQ(m.separate_along_faces({{t, f}}), 0);
    EXPECT_EQ(m.boundary.size(), before + 2);
    EXPECT_EQ(m.neighbors[t][f], kNoNeighbor);
    EXPECT_TRUE(check_model(m).conforming()) << check_model(m).summary();
}

TEST(TetModel, MoveVertexReportsInversion) {
    TetModel m = box_model(4);
    int32_t v = -1;
    for (int32_t i = 0; i < m.num_vertices(); ++i)
        if (length(m.positions[i] - Vec3{0.5, 0.5, 0.5}) < 1e-12) v = i;
    ASSERT_GE(v, 0);
    EXPECT_TRUE(m.move_vertex(v, {0.52, 0.49, 0.51}));
    EXPECT_FALSE(m.move_vertex(v, {3.0, 0.5, 0.5}));
    EXPECT_GT(check_model(m).nonpositive_tets, 0u);
    EXPECT_TRUE(m.move_vertex(v, {0.5, 0.5, 0.5}));
}

TEST(TetModel, CutAtLevelThenRemoveIsCsgSubtraction) {
    TetModel m = box_model(12);
    std::vector<double> vals(m.num_vertices());
    for (int32_t v = 0; v < m.num_vertices(); ++v) vals[v] = length(m.positions[v] - Vec3{1, 1, 1}) - 0.9;
    std::size_t before = m.tets.size();
    auto parents = m.cut_at_level(vals, 0.0);
    ASSERT_EQ(parents.size(), m.tets.size());
    EXPECT_GT(m.tets.size(), before);
    EXPECT_EQ(vals.size(), m.positions.size());
    EXPECT_EQ(conformity_problems(m), "");
    std::vector<int32_t> inside;
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        double c = 0;
        for (int32_t v : m.tets[t]) {
            EXPECT_TRUE(vals[v] <= 1e-12 || vals[v] >= -1e-12);
            c += vals[v] / 4;
        }
        if (c < 0) inside.push_back(t);
    }
    m.remove_tets(inside);
    EXPECT_EQ(conformity_problems(m), "");
    double vol = material_volumes(m)[0] + material_volumes(m)[1];
    EXPECT_NEAR(vol / (8.0 - ball_volume(0.9) / 8), 1.0, 0.005);  // an eighth of the ball is inside the box
}

TEST(TetModel, SpatialQueriesMatchBruteForce) {
    TetModel m = ball_model(14);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-1.2, 1.2);
    for (int q = 0; q < 20; ++q) {
        Vec3 c{U(rng), U(rng), U(rng)};
        double r = 0.1 + 0.3 * std::abs(U(rng));
        std::vector<int32_t> vb, tb;
        for (int32_t v = 0; v < m.num_vertices(); ++v)
            if (length(m.positions[v] - c) <= r) vb.push_back(v);
        for (int32_t t = 0; t < m.num_tets(); ++t)
            if (length(m.tet_centroid(t) - c) <= r) tb.push_back(t);
        EXPECT_EQ(m.vertices_in_sphere(c, r), vb);
        EXPECT_EQ(m.tets_in_sphere(c, r), tb);
        Vec3 p{U(rng), U(rng), U(rng)};
        int32_t t = m.locate(p);
        if (t >= 0) {
            const Tet& k = m.tets[t];
            const auto& P = m.positions;
            for (int f = 0; f < 4; ++f) {
                Vec3 a = P[k[kTetFaces[f][0]]], b = P[k[kTetFaces[f][1]]], cc = P[k[kTetFaces[f][2]]];
                EXPECT_LE(dot(cross(b - a, cc - a), p - a), 1e-12);  // inside every face
            }
        } else {
            for (int32_t k = 0; k < m.num_tets(); ++k) {
                const Tet& u = m.tets[k];
                const auto& P = m.positions;
                bool in = true;
                for (int f = 0; f < 4; ++f) {
                    Vec3 a = P[u[kTetFaces[f][0]]], b = P[u[kTetFaces[f][1]]], cc = P[u[kTetFaces[f][2]]];
                    in = in && dot(cross(b - a, cc - a), p - a) < -1e-9;
                }
                EXPECT_FALSE(in) << "locate missed tet " << k;
            }
        }
        // normals on the unit sphere point outwards
        Vec3 d = normalize(Vec3{U(rng), U(rng), U(rng)});
        Vec3 n = m.normal_at(d * 1.02);
        EXPECT_GT(dot(n, d), 0.95);
    }
}

TEST(TetModel, TetsOfVertexAndBlends) {
    TetModel m = box_model(3);
    for (int32_t v = 0; v < m.num_vertices(); v += 7) {
        std::vector<int32_t> want;
        for (int32_t t = 0; t < m.num_tets(); ++t)
            if (std::count(m.tets[t].begin(), m.tets[t].end(), v)) want.push_back(t);
        EXPECT_EQ(m.tets_of_vertex(v), want);
    }
    Material hard;
    hard.density = 3000;
    hard.youngs_modulus = 5e10;
    hard.poisson_ratio = 0.2;
    hard.toughness = 50;
    m.blend_tet_params(2, hard, 0.25);
    ASSERT_EQ(m.tet_params.size(), m.tets.size());
    double d0 = m.materials[m.tet_material[2]].density;
    EXPECT_FLOAT_EQ(m.tet_params[2].density, static_cast<float>(0.75 * d0 + 0.25 * 3000));
    EXPECT_FLOAT_EQ(m.tet_params[3].density, static_cast<float>(m.materials[m.tet_material[3]].density));
    Color3 c0 = m.colors[1];
    m.blend_vertex_color(1, {1, 1, 1}, 0.5);
    EXPECT_FLOAT_EQ(m.colors[1][0], 0.5f * c0[0] + 0.5f);
    TetModel copy = m;  // copies are independent, indices rebuilt on demand
    copy.remove_tets({0});
    EXPECT_EQ(copy.num_tets(), m.num_tets() - 1);
    EXPECT_EQ(m.tets_of_vertex(0).size(), TetModel(m).tets_of_vertex(0).size());
}

}  // namespace
}  // namespace strata
