// Indices a TetModel builds on demand: vertex -> incident tets, and uniform
// grids of boxes over tets, vertices and boundary triangles for the spatial
// queries the operators use.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "runtime/tet_model.h"

namespace strata {

// Compressed lists of the tets around each vertex (tet ids ascending).
struct TetModel::Topology {
    std::vector<int32_t> offset;  // num_vertices + 1
    std::vector<int32_t> tets;
    const int32_t* begin(int32_t v) const { return tets.data() + offset[v]; }
    const int32_t* end(int32_t v) const { return tets.data() + offset[v + 1]; }
    static Topology build(const std::vector<Tet>& tets, int32_t num_vertices);
};

// A uniform grid of cells, each listing the items whose box overlaps it.
struct BoxGrid {
    Vec3 lo;
    double cell = 1;
    int n[3] = {1, 1, 1};
    std::vector<int32_t> offset, items;

    void build(const std::vector<Box>& boxes, const Box& bounds, double cell_size);
    int coord(double x, int axis) const {
        int c = static_cast<int>(std::floor((x - lo[axis]) / cell));
        return std::clamp(c, 0, n[axis] - 1);
    }
    // Calls f(item) for items in cells overlapping q (an item may repeat).
    template <class F>
    void visit(const Box& q, F&& f) const {
        if (items.empty()) return;
        int a[3], b[3];
        for (int i = 0; i < 3; ++i) a[i] = coord(q.lo[i], i), b[i] = coord(q.hi[i], i);
        for (int z = a[2]; z <= b[2]; ++z)
            for (int y = a[1]; y <= b[1]; ++y)
                for (int x = a[0]; x <= b[0]; ++x) {
                    std::size_t c = (static_cast<std::size_t>(z) * n[1] + y) * n[0] + x;
                    for (int32_t k = offset[c]; k < offset[c + 1]; ++k) f(items[k]);
                }
    }
};

struct TetModel::Geometry {
    BoxGrid tets, vertices, boundary;
    static Geometry build(const TetModel& m);
};

// Closest point to p on triangle abc, with its barycentric coordinates.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double bary[3]);

}  // namespace strata
