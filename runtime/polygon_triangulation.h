// The best triangulation of a polygon by a max-min score (internal to the
// edge removal of mesh improvement, runtime/tet_flips.cpp): Klincsek's
// dynamic programme ("Minimal triangulations of polygonal domains", 1980),
// as Shewchuk's edge removal uses it ("Two discrete optimization algorithms
// for the topological improvement of tetrahedral meshes", 2002).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace strata::improve {

// Best triangulation of a polygon P[0..s-1] (closed by the edge P[s-1]P[0])
// by Klincsek's dynamic programme: maximises the minimum over triangles of
// tri(i, k, j), i < k < j. Returns -inf if every triangulation is refused.
// Only a value above `floor` is of use to the caller, so a triangle is not
// scored where the two sub-polygons it joins already give no more than the
// cell's best so far or the floor, and tri(i, k, j, bound) may stop at its
// first tet scoring no more than bound (returning that score). Whenever
// the best value is above the floor, it and its triangulation are the ones
// the full programme finds (every cell on its path is above the floor, and
// the first k reaching a cell's maximum is still the one taken); otherwise
// the value is at most the floor, as it would have been. (Scoring every
// triangle was an eighth of improve_mesh's time: the spheres at 20 cells,
// simplified to half, 7.1 -> 6.2 s with this, the same model.)
struct PolygonTriangulation {
    double value = -INFINITY;
    std::vector<std::array<int, 3>> tris;  // polygon indices, i < k < j
};

template <class TriScore, class DiagonalOk>
inline PolygonTriangulation triangulate_polygon(int s, double floor, const TriScore& tri, const DiagonalOk& diagonal_ok) {
    PolygonTriangulation r;
    if (s < 3) {
        r.value = INFINITY;  // nothing to fill
        return r;
    }
    std::vector<double> best(s * s, INFINITY);
    std::vector<int> split(s * s, -1);
    auto at = [&](int i, int j) -> double& { return best[i * s + j]; };
    for (int len = 2; len < s; ++len)
        for (int i = 0; i + len < s; ++i) {
            const int j = i + len;
            double b = -INFINITY;
            int arg = -1;
            if (j - i < s - 1 && !diagonal_ok(i, j)) {
                at(i, j) = -INFINITY;
                continue;
            }
            for (int k = i + 1; k < j; ++k) {
                const double sub = std::min(at(i, k), at(k, j));
                const double bound = std::max(b, floor);
                if (!(sub > bound)) continue;
                const double v = std::min(sub, tri(i, k, j, bound));
                if (v > b) b = v, arg = k;
            }
            at(i, j) = b;
            split[i * s + j] = arg;
        }
    r.value = at(0, s - 1);
    if (!(r.value > -INFINITY)) return r;
    std::vector<std::pair<int, int>> stack{{0, s - 1}};
    while (!stack.empty()) {
        auto [i, j] = stack.back();
        stack.pop_back();
        if (j - i < 2) continue;
        int k = split[i * s + j];
        r.tris.push_back({i, k, j});
        stack.push_back({i, k});
        stack.push_back({k, j});
    }
    return r;
}

}  // namespace strata::improve
