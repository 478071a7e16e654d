// On-demand indices of a TetModel and the spatial queries built on them.
#include "runtime/tet_index.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include <limits>

#include "runtime/huge_pages.h"

namespace strata {

TetModel::Topology TetModel::Topology::build(const std::vector<Tet>& tets, int32_t num_vertices) {
    // A counting sort in blocks of tets: each block counts its vertices'
    // incidences in its own row, the rows are turned into each block's
    // first slot per vertex (blocks in tet order), and each block fills its
    // slots. Every list comes out in ascending tet order without atomics
    // or sorting, the same for any number of blocks, and each tet is read
    // twice in all (the vertex ranges this replaces read every tet twice
    // per range: 2.4 -> 1.3 ms on the spheres' 193 k tets at 30 cells).
    Topology t;
    const std::size_t nv = static_cast<std::size_t>(std::max(num_vertices, 0));
    reserve_huge(t.offset, nv + 1);
    t.offset.assign(nv + 1, 0);
    const std::size_t nt = tets.size();
    const std::size_t blocks = nt > 65536 ? std::clamp<std::size_t>(
                                                static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()), 1, 8)
                                          : 1;
    const std::size_t per = (nt + blocks - 1) / blocks;
    // rows[b * nv + v]: block b's count of v, then its first slot for v (at
    // most 8 rows: 32 bytes a vertex, next to the tets' 16 * 6 a vertex)
    std::vector<int32_t> rows;
    reserve_huge(rows, blocks * nv);
    rows.assign(blocks * nv, 0);
    auto for_blocks = [&](auto&& body) {
        if (blocks == 1) return body(std::size_t(0));
        tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t b) { body(b); });
    };
    for_blocks([&](std::size_t b) {
        int32_t* const row = rows.data() + b * nv;
        for (std::size_t i = b * per, e = std::min(nt, i + per); i < e; ++i)
            for (int32_t v : tets[i]) ++row[v];
    });
    int32_t* const off = t.offset.data();
    for (std::size_t v = 0; v < nv; ++v) {
        int32_t n = 0;
        for (std::size_t b = 0; b < blocks; ++b) n += rows[b * nv + v];
        off[v + 1] = off[v] + n;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 16384), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t v = r.begin(); v != r.end(); ++v) {
            int32_t at = off[v];
            for (std::size_t b = 0; b < blocks; ++b) {
                const int32_t n = rows[b * nv + v];
                rows[b * nv + v] = at;
                at += n;
            }
        }
    });
    reserve_huge(t.tets, static_cast<std::size_t>(t.offset.back()));
    t.tets.resize(static_cast<std::size_t>(t.offset.back()));
    int32_t* const out = t.tets.data();
    for_blocks([&](std::size_t b) {
        int32_t* const row = rows.data() + b * nv;
        for (std::size_t i = b * per, e = std::min(nt, i + per); i < e; ++i)
            for (int32_t v : tets[i]) out[row[v]++] = static_cast<int32_t>(i);  // ascending
    });
    return t;
}

void BoxGrid::build(const std::vector<Box>& boxes, const Box& bounds, double cell_size) {
    items.clear();
    offset.clear();
    if (boxes.empty() || bounds.empty()) return;
    lo = bounds.lo;
    Vec3 s = bounds.size();
    cell = std::max(cell_size, 1e-12 * std::max({s.x, s.y, s.z, 1e-300}));
    for (int i = 0; i < 3; ++i) n[i] = std::clamp(static_cast<int>(s[i] / cell) + 1, 1, 1024);
    std::size_t ncells = static_cast<std::size_t>(n[0]) * n[1] * n[2];
    offset.assign(ncells + 1, 0);
    auto for_cells = [&](const Box& b, auto&& f) {
        int a[3], e[3];
        for (int i = 0; i < 3; ++i) a[i] = coord(b.lo[i], i), e[i] = coord(b.hi[i], i);
        for (int z = a[2]; z <= e[2]; ++z)
            for (int y = a[1]; y <= e[1]; ++y)
                for (int x = a[0]; x <= e[0]; ++x) f((static_cast<std::size_t>(z) * n[1] + y) * n[0] + x);
    };
    for (const Box& b : boxes) for_cells(b, [&](std::size_t c) { ++offset[c + 1]; });
    for (std::size_t c = 0; c < ncells; ++c) offset[c + 1] += offset[c];
    items.resize(offset.back());
    std::vector<int32_t> fill(offset.begin(), offset.end() - 1);
    for (std::size_t i = 0; i < boxes.size(); ++i)
        for_cells(boxes[i], [&](std::size_t c) { items[fill[c]++] = static_cast<int32_t>(i); });
}

TetModel::Geometry TetModel::Geometry::build(const TetModel& m) {
    Geometry g;
    Box all = m.bounds();
    if (all.empty()) return g;
    double vol = std::max(all.size().x, 1e-30) * std::max(all.size().y, 1e-30) * std::max(all.size().z, 1e-30);
    double cell = 2.0 * std::cbrt(vol / std::max<std::size_t>(1, m.tets.size()));
    std::vector<Box> boxes(m.tets.size());
    tbb::parallel_for(std::size_t(0), m.tets.size(), [&](std::size_t t) {
        Box b;
        for (int32_t v : m.tets[t]) b.extend(m.positions[v]);
        boxes[t] = b;
    });
    g.tets.build(boxes, all, cell);
    boxes.resize(m.positions.size());
    for (std::size_t v = 0; v < m.positions.size(); ++v) boxes[v] = Box{m.positions[v], m.positions[v]};
    g.vertices.build(boxes, all, cell);
    boxes.resize(m.boundary.size());
    for (std::size_t i = 0; i < m.boundary.size(); ++i) {
        Box b;
        for (int32_t v : m.boundary[i].v) b.extend(m.positions[v]);
        boxes[i] = b;
    }
    g.boundary.build(boxes, all, cell);
    return g;
}

const TetModel::Topology& TetModel::topology() const {
    std::lock_guard<std::mutex> lock(*cache_mutex_);
    if (!topo_) topo_ = std::make_shared<const Topology>(Topology::build(tets, num_vertices()));
    return *topo_;
}

const TetModel::Geometry& TetModel::geometry() const {
    std::lock_guard<std::mutex> lock(*cache_mutex_);
    if (!geo_) geo_ = std::make_shared<const Geometry>(Geometry::build(*this));
    return *geo_;
}

void TetModel::invalidate_index() const {
    std::lock_guard<std::mutex> lock(*cache_mutex_);
    topo_.reset();
    geo_.reset();
}

void TetModel::invalidate_geometry() const {
    std::lock_guard<std::mutex> lock(*cache_mutex_);
    geo_.reset();
}

std::vector<int32_t> TetModel::tets_of_vertex(int32_t v) const {
    const Topology& t = topology();
    if (v < 0 || v >= num_vertices()) return {};
    return std::vector<int32_t>(t.begin(v), t.end(v));
}

std::vector<int32_t> TetModel::tets_in_sphere(const Vec3& c, double r) const {
    std::vector<int32_t> out;
    Box q{c - Vec3{r, r, r}, c + Vec3{r, r, r}};
    geometry().tets.visit(q, [&](int32_t t) {
        Vec3 d = tet_centroid(t) - c;
        if (dot(d, d) <= r * r) out.push_back(t);
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

std::vector<int32_t> TetModel::vertices_in_sphere(const Vec3& c, double r) const {
    std::vector<int32_t> out;
    Box q{c - Vec3{r, r, r}, c + Vec3{r, r, r}};
    geometry().vertices.visit(q, [&](int32_t v) {
        Vec3 d = positions[v] - c;
        if (dot(d, d) <= r * r) out.push_back(v);
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

int32_t TetModel::locate(const Vec3& p) const {
    int32_t found = -1;
    geometry().tets.visit(Box{p, p}, [&](int32_t t) {
        if (found >= 0 && found < t) return;
        const Tet& k = tets[t];
        const Vec3 &a = positions[k[0]], &b = positions[k[1]], &c = positions[k[2]], &d = positions[k[3]];
        double v = signed_volume(a, b, c, d);
        if (v <= 0) return;
        double tol = -1e-12 * v;
        if (signed_volume(p, b, c, d) >= tol && signed_volume(a, p, c, d) >= tol && signed_volume(a, b, p, d) >= tol &&
            signed_volume(a, b, c, p) >= tol)
            found = t;
    });
    return found;
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double bary[3]) {
    // Voronoi-region walk (Ericson, Real-Time Collision Detection, §5.1.5).
    Vec3 ab = b - a, ac = c - a, ap = p - a;
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    auto set = [&](double u, double v, double w) { bary[0] = u, bary[1] = v, bary[2] = w; };
    if (d1 <= 0 && d2 <= 0) return set(1, 0, 0), a;
    Vec3 bp = p - b;
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return set(0, 1, 0), b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        return set(1 - v, v, 0), a + ab * v;
    }
    Vec3 cp = p - c;
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return set(0, 0, 1), c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        return set(1 - w, 0, w), a + ac * w;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return set(0, 1 - w, w), b + (c - b) * w;
    }
    double denom = 1.0 / (va + vb + vc);
    double v = vb * denom, w = vc * denom;
    return set(1 - v - w, v, w), a + ab * v + ac * w;
}

Vec3 TetModel::normal_at(const Vec3& p) const {
    if (boundary.empty()) return {0, 0, 0};
    const Geometry& g = geometry();
    double best = std::numeric_limits<double>::infinity();
    int32_t best_tri = -1;
    double best_bary[3] = {1, 0, 0};
    // Grow the search box until it holds a triangle closer than its half size.
    double r = g.boundary.cell;
    Vec3 span = bounds().size();
    double limit = 2.0 * std::max({span.x, span.y, span.z}) + length(p - bounds().center()) + r;
    for (;; r *= 2) {
        Box q{p - Vec3{r, r, r}, p + Vec3{r, r, r}};
        g.boundary.visit(q, [&](int32_t i) {
            const auto& tri = boundary[i];
            double bary[3];
            Vec3 c = closest_point_on_triangle(p, positions[tri.v[0]], positions[tri.v[1]], positions[tri.v[2]], bary);
            double d = length(c - p);
            if (d < best || (d == best && i < best_tri)) {
                best = d, best_tri = i;
                std::copy(bary, bary + 3, best_bary);
            }
        });
        if (best <= r || r > limit) break;
    }
    if (best_tri < 0) return {0, 0, 0};
    const auto& tri = boundary[best_tri];
    Vec3 n{0, 0, 0};
    for (int k = 0; k < 3; ++k) n += Vec3{tri.normal[k][0], tri.normal[k][1], tri.normal[k][2]} * best_bary[k];
    return normalize(n);
}

}  // namespace strata
