// nearest_lateral_reach: a point whose nearest triangle is T lies beside T
// (outside its edges, in its plane) by at most distance * reach(T). Checked
// by brute force (every triangle's exact distance) at random points around
// a bumpy sphere (convex, concave and saddle vertices) and a cube (sharp
// edges and corners, flat fans), and shown to be tight enough to matter: it
// is well below the full reach on smooth parts, and halving it breaks the
// property.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <random>

#include "runtime/nearest_reach.h"
#include "runtime/point_triangle.h"
#include "runtime/triangle_mesh.h"

namespace strata {
namespace {

// An icosahedron subdivided `levels` times onto the unit sphere, each vertex
// pushed out by a sum of bumps (some negative: dents and saddles).
TriangleMesh bumpy_sphere(int levels) {
    TriangleMesh m;
    const double g = (1 + std::sqrt(5.0)) / 2;
    m.vertices = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                  {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                   {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                   {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (Vec3& v : m.vertices) v = normalize(v);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            m.vertices.push_back(normalize(m.vertices[a] + m.vertices[b]));
            return mid[key] = static_cast<int>(m.vertices.size()) - 1;
        };
        std::vector<std::array<int, 3>> next;
        for (const auto& t : m.triangles) {
            int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
            next.push_back({t[0], a, c});
            next.push_back({t[1], b, a});
            next.push_back({t[2], c, b});
            next.push_back({a, b, c});
        }
        m.triangles.swap(next);
    }
    const Vec3 bumps[4] = {{0.9, 0.3, 0.1}, {-0.4, 0.8, 0.3}, {0.1, -0.5, 0.85}, {-0.6, -0.6, -0.5}};
    const double amp[4] = {0.25, -0.2, 0.15, -0.25};
    for (Vec3& v : m.vertices) {
        double r = 1;
        for (int b = 0; b < 4; ++b) r += amp[b] * std::exp(-8 * dot(v - normalize(bumps[b]), v - normalize(bumps[b])));
        v = v * r;
    }
    return m;
}

// The cube [-0.5, 0.5]^3, each face a 3x3 grid of squares split in two.
TriangleMesh cube() {
    TriangleMesh m;
    std::map<std::array<int, 3>, int> id;
    auto vertex = [&](std::array<int, 3> c) {
        auto it = id.find(c);
        if (it != id.end()) return it->second;
        m.vertices.push_back({c[0] / 3.0 - 0.5, c[1] / 3.0 - 0.5, c[2] / 3.0 - 0.5});
        return id[c] = static_cast<int>(m.vertices.size()) - 1;
    };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
                    auto at = [&](int a, int b) {
                        std::array<int, 3> c{};
                        c[axis] = 3 * side;
                        c[u] = a;
                        c[w] = b;
                        return vertex(c);
                    };
                    int p = at(i, j), q = at(i + 1, j), r = at(i + 1, j + 1), s = at(i, j + 1);
                    if (side == 1) {
                        m.triangles.push_back({p, q, r});
                        m.triangles.push_back({p, r, s});
                    } else {
                        m.triangles.push_back({p, r, q});
                        m.triangles.push_back({p, s, r});
                    }
                }
    return m;
}

std::vector<Vec3> normals(const TriangleMesh& m) {
    std::vector<Vec3> n;
    for (const auto& t : m.triangles)
        n.push_back(normalize(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]])));
    return n;
}

// Points where a nearest triangle lies beside it by more than
// distance * scale * reach (brute force over all triangles), of `samples`.
int violations(const TriangleMesh& m, const std::vector<double>& reach, double scale, int samples) {
    const std::vector<Vec3> n = normals(m);
    const Box b = m.bounds().grown(0.3);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y), uz(b.lo.z, b.hi.z);
    int bad = 0;
    std::vector<double> d(m.triangles.size());
    for (int s = 0; s < samples; ++s) {
        const Vec3 p{ux(rng), uy(rng), uz(rng)};
        double best = INFINITY;
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            const auto& tri = m.triangles[t];
            d[t] = length(p - closest_on_triangle(p, m.vertices[tri[0]], m.vertices[tri[1]], m.vertices[tri[2]]).point);
            best = std::min(best, d[t]);
        }
        for (std::size_t t = 0; t < m.triangles.size(); ++t) {
            if (d[t] > best * (1 + 1e-12) + 1e-15) continue;
            const auto& tri = m.triangles[t];
            double beside = 0;  // how far outside its edges, in its plane
            for (int e = 0; e < 3; ++e) {
                const Vec3 inward = normalize(cross(n[t], m.vertices[tri[(e + 1) % 3]] - m.vertices[tri[e]]));
                beside = std::max(beside, -dot(p - m.vertices[tri[e]], inward));
            }
            if (beside > best * reach[t] * scale + 1e-12) ++bad;
        }
    }
    return bad;
}

TEST(NearestReach, CoversEveryNearestTriangleOfABumpySphere) {
    const TriangleMesh m = bumpy_sphere(3);  // 1280 triangles
    const auto reach = nearest_lateral_reach(m, build_topology(m), normals(m));
    ASSERT_EQ(reach.size(), m.triangles.size());
    double mean = 0;
    for (double r : reach) {
        EXPECT_GE(r, 0.0);
        EXPECT_LE(r, 1.0);
        mean += r / reach.size();
    }
    // smooth: far below the full reach (so the rasteriser gains)
    EXPECT_LT(mean, 0.5);
    EXPECT_EQ(violations(m, reach, 1.0, 3000), 0);
    // and the bound is tight enough that half of it misses nearest points
    EXPECT_GT(violations(m, reach, 0.5, 3000), 0);
}

TEST(NearestReach, CubeCornersAndEdgesGetTheFullReachFlatFacesNone) {
    const TriangleMesh m = cube();
    const auto reach = nearest_lateral_reach(m, build_topology(m), normals(m));
    int full = 0, none = 0;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        bool on_rim = false;  // a vertex on the cube's edges
        for (int v : m.triangles[t]) {
            const Vec3& p = m.vertices[v];
            int at_face = (std::fabs(std::fabs(p.x) - 0.5) < 1e-12) + (std::fabs(std::fabs(p.y) - 0.5) < 1e-12) +
                          (std::fabs(std::fabs(p.z) - 0.5) < 1e-12);
            on_rim = on_rim || at_face >= 2;
        }
        if (on_rim) {
            EXPECT_EQ(reach[t], 1.0) << "triangle " << t;
            ++full;
        } else {
            EXPECT_LT(reach[t], 1e-5) << "triangle " << t;
            ++none;
        }
    }
    EXPECT_GT(full, 0);
    EXPECT_GT(none, 0);
    EXPECT_EQ(violations(m, reach, 1.0, 3000), 0);
}

TEST(NearestReach, OpenEdgesGetTheFullReach) {
    TriangleMesh m = bumpy_sphere(1);
    m.triangles.pop_back();  // a hole
    const auto topo = build_topology(m);
    const auto reach = nearest_lateral_reach(m, topo, normals(m));
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
        for (int e = 0; e < 3; ++e)
            if (topo.neighbor[t][e] < 0) EXPECT_EQ(reach[t], 1.0);
    EXPECT_EQ(violations(m, reach, 1.0, 2000), 0);
}

}  // namespace
}  // namespace strata
