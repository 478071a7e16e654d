// The bounded edge-removal programme (runtime/polygon_triangulation.h)
// against the programme that scores every triangle: above the floor the
// same value and triangles, at or below it a value no higher than the floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "runtime/polygon_triangulation.h"

namespace strata::improve {
namespace {

// Klincsek's programme as written down, with no bound: every cell, every k.
PolygonTriangulation full_programme(int s, const std::map<std::array<int, 3>, double>& score,
                                    const std::vector<std::vector<char>>& allowed) {
    PolygonTriangulation r;
    std::vector<double> best(s * s, INFINITY);
    std::vector<int> split(s * s, -1);
    for (int len = 2; len < s; ++len)
        for (int i = 0; i + len < s; ++i) {
            const int j = i + len;
            double b = -INFINITY;
            int arg = -1;
            if (j - i < s - 1 && !allowed[i][j]) {
                best[i * s + j] = -INFINITY;
                continue;
            }
            for (int k = i + 1; k < j; ++k) {
                const double v = std::min({best[i * s + k], best[k * s + j], score.at({i, k, j})});
                if (v > b) b = v, arg = k;
            }
            best[i * s + j] = b;
            split[i * s + j] = arg;
        }
    r.value = best[s - 1];
    if (!(r.value > -INFINITY)) return r;
    std::vector<std::pair<int, int>> stack{{0, s - 1}};
    while (!stack.empty()) {
        auto [i, j] = stack.back();
        stack.pop_back();
        if (j - i < 2) continue;
        const int k = split[i * s + j];
        r.tris.push_back({i, k, j});
        stack.push_back({i, k});
        stack.push_back({k, j});
    }
    return r;
}

TEST(PolygonTriangulation, TheBoundedProgrammeFindsWhatTheFullOneFindsAboveTheFloor) {
    std::mt19937 rng(7);
    int above = 0, below = 0, scored_less = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        const int s = 3 + static_cast<int>(rng() % 6);  // rings of 3..8 vertices
        // scores on a coarse grid, so that ties between triangulations occur
        // (the first k reaching a cell's maximum must still be the one taken)
        std::map<std::array<int, 3>, double> score;
        std::map<std::array<int, 3>, std::array<double, 2>> halves;  // the two tets of a ring triangle
        for (int i = 0; i < s; ++i)
            for (int k = i + 1; k < s; ++k)
                for (int j = k + 1; j < s; ++j) {
                    const double a = static_cast<double>(rng() % 12), b = static_cast<double>(rng() % 12);
                    halves[{i, k, j}] = {a, b};
                    score[{i, k, j}] = std::min(a, b);
                }
        std::vector<std::vector<char>> allowed(s, std::vector<char>(s, 1));
        for (int i = 0; i < s; ++i)
            for (int j = i + 2; j < s; ++j) allowed[i][j] = rng() % 7 != 0;
        const double floor = static_cast<double>(rng() % 10) - 1.5;
        int calls = 0, full_calls = 0;
        const PolygonTriangulation bounded = triangulate_polygon(
            s, floor,
            [&](int i, int k, int j, double bound) {
                ++calls;
                const auto& h = halves.at({i, k, j});
                return h[0] > bound ? std::min(h[0], h[1]) : h[0];  // may stop at the first tet
            },
            [&](int i, int j) { return allowed[i][j] != 0; });
        for (int len = 2; len < s; ++len) full_calls += (s - len) * (len - 1);
        const PolygonTriangulation full = full_programme(s, score, allowed);
        if (full.value > floor) {
            ++above;
            EXPECT_EQ(bounded.value, full.value) << "trial " << trial;
            EXPECT_EQ(bounded.tris, full.tris) << "trial " << trial;
        } else {
            ++below;
            EXPECT_FALSE(bounded.value > floor) << "trial " << trial;
        }
        scored_less += calls < full_calls;
    }
    // both outcomes occur, and the bound does skip triangles
    EXPECT_GT(above, 500);
    EXPECT_GT(below, 500);
    EXPECT_GT(scored_less, 1000);
}

}  // namespace
}  // namespace strata::improve
