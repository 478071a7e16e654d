#include "runtime/mesh_sdf.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <memory>

#include "runtime/band_sign_fill.h"
#include "runtime/errors.h"
#include "runtime/closest_point_transform.h"
#include "runtime/mesh_distance.h"
#include "runtime/mesh_io.h"
#include "runtime/nearest_reach.h"
#include "runtime/point_triangle.h"
#include "runtime/progress.h"
#include "runtime/winding_number.h"

namespace strata {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// A ball rejects a triangle only when it is clearly farther than a vertex's
// value, so a triangle whose distance rounds to the same float still gets
// the chance to win the tie.
constexpr double kTieMargin = 1 + 1e-5;

bool repeated_index(const std::array<int, 3>& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

double corner_angle(const Vec3& p, const Vec3& q, const Vec3& r) {
    Vec3 u = normalize(q - p), v = normalize(r - p);
    return std::acos(std::clamp(dot(u, v), -1.0, 1.0));
}

// Index range [lo, hi] of lattice coordinates within [a, b] along one axis.
bool lattice_range(double a, double b, double origin, double h, int n, int& lo, int& hi) {
    lo = std::max(0, static_cast<int>(std::ceil((a - origin) / h)));
    hi = std::min(n - 1, static_cast<int>(std::floor((b - origin) / h)));
    return lo <= hi;
}

}  // namespace

MeshField::MeshField(TriangleMesh mesh, std::string name, const MeshFieldOptions& options)
    : mesh_(std::move(mesh)), name_(std::move(name)), options_(options) {
    validate_mesh(mesh_, name_);
    MeshTopology topo = build_topology(mesh_);
    defects_ = analyze_defects(mesh_, topo);
    if (options_.check_self_intersections) defects_.self_intersecting_pairs = count_self_intersections(mesh_);

    switch (options_.inside) {
        case MeshFieldOptions::Inside::Automatic: winding_ = !defects_.closed_manifold(); break;
        case MeshFieldOptions::Inside::PseudoNormals: winding_ = false; break;
        case MeshFieldOptions::Inside::WindingNumbers: winding_ = true; break;
    }
    if (winding_ && options_.warn && options_.inside == MeshFieldOptions::Inside::Automatic)
        warn(name_ + ": " + defects_.describe() + "; using generalized winding numbers for the inside test");
    if (!winding_ && mesh_.signed_volume() < 0) {
        // Pseudo-normal signs assume outward normals; winding numbers use |w| and do not care.
        mesh_.flip_orientation();
        topo = build_topology(mesh_);
        if (options_.warn) warn(name_ + ": the surface is oriented inward (negative volume); flipping it");
    }
    bounds_ = mesh_.bounds();

    const std::size_t nt = mesh_.triangles.size();
    face_normal_.resize(nt);
    vertex_normal_.assign(mesh_.vertices.size(), Vec3{0, 0, 0});
    for (std::size_t t = 0; t < nt; ++t) {
        const auto& tri = mesh_.triangles[t];
        const Vec3 &a = mesh_.vertices[tri[0]], &b = mesh_.vertices[tri[1]], &c = mesh_.vertices[tri[2]];
        face_normal_[t] = repeated_index(tri) ? Vec3{0, 0, 0} : normalize(cross(b - a, c - a));
        if (repeated_index(tri)) continue;
        vertex_normal_[tri[0]] += face_normal_[t] * corner_angle(a, b, c);
        vertex_normal_[tri[1]] += face_normal_[t] * corner_angle(b, c, a);
        vertex_normal_[tri[2]] += face_normal_[t] * corner_angle(c, a, b);
    }
    edge_normal_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t)
        for (int e = 0; e < 3; ++e) {
            int nb = topo.neighbor[t][e];
            edge_normal_[t][e] = nb >= 0 ? face_normal_[t] + face_normal_[nb] : face_normal_[t];
        }
    if (winding_) {
        // Holes and non-manifold edges are where the band stops separating
        // inside from outside, so far-away signs are re-checked near them.
        std::vector<std::pair<int, int>> edges;
        for (std::size_t t = 0; t < nt; ++t) {
            const auto& tri = mesh_.triangles[t];
            if (repeated_index(tri)) continue;
            for (int e = 0; e < 3; ++e)
                if (topo.neighbor[t][e] < 0)
                    edges.push_back({std::min(tri[e], tri[(e + 1) % 3]), std::max(tri[e], tri[(e + 1) % 3])});
        }
        std::sort(edges.begin(), edges.end());
        edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
        for (auto [a, b] : edges) {
            defect_edges_.push_back(a);
            defect_edges_.push_back(b);
        }
        // Each connected chain of such edges (a hole's rim) spans a virtual
        // cap where w crosses 1/2 away from the surface; the cap stays near
        // the rim, within about half the rim's extent of its box.
        std::vector<int> parent(mesh_.vertices.size());
        for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = static_cast<int>(v);
        auto find = [&](int x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        for (auto [a, b] : edges) {
            int ra = find(a), rb = find(b);
            if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
        }
        std::vector<int> component(mesh_.vertices.size(), -1);
        for (auto [a, b] : edges)
            for (int v : {a, b}) {
                int r = find(v);
                if (component[r] < 0) {
                    component[r] = static_cast<int>(cap_boxes_.size());
                    cap_boxes_.emplace_back();
                }
                cap_boxes_[component[r]].extend(mesh_.vertices[v]);
            }
        for (Box& b : cap_boxes_) b = b.grown(0.5 * length(b.size()));
    }
    // A manifold, consistently oriented surface whose only defect is holes
    // has valid pseudo-normal signs away from the holes: the winding number
    // is then only needed near the hole rims (a large saving in the band).
    local_signs_ = winding_ && defects_.nonmanifold_edges == 0 && defects_.nonmanifold_vertices == 0 &&
                   defects_.inconsistent_edges == 0 && defects_.degenerate_faces == 0 &&
                   defects_.self_intersecting_pairs == 0;
    // On a closed, consistently oriented surface, how far beside each
    // triangle its Voronoi region reaches: the rasteriser searches that far
    // instead of the whole band (on the armadillo 0.39 of it on average).
    if (!winding_) tri_reach_ = nearest_lateral_reach(mesh_, topo, face_normal_);
    // Each triangle's bounding ball, and the triangles along a Morton curve
    // of their centres (for sample()'s patches).
    tri_centre_.resize(nt);
    tri_radius_.resize(nt);
    double radius_sum = 0;
    for (std::size_t t = 0; t < nt; ++t) {
        Box b;
        for (int v : mesh_.triangles[t]) b.extend(mesh_.vertices[v]);
        tri_centre_[t] = (b.lo + b.hi) * 0.5;
        double r2 = 0;
        for (int v : mesh_.triangles[t]) {
            const Vec3 d = mesh_.vertices[v] - tri_centre_[t];
            r2 = std::max(r2, dot(d, d));
        }
        tri_radius_[t] = std::sqrt(r2);
        radius_sum += tri_radius_[t];
    }
    mean_radius_ = nt ? std::max(radius_sum / static_cast<double>(nt), 1e-300) : 1.0;
    {
        const Vec3 lo = bounds_.lo, size = bounds_.size();
        const double scale = static_cast<double>((1 << 21) - 1) / std::max({size.x, size.y, size.z, 1e-300});
        auto spread = [](std::uint64_t x) {  // 21 bits to every third of 63
            x &= 0x1fffff;
            x = (x | x << 32) & 0x1f00000000ffffULL;
            x = (x | x << 16) & 0x1f0000ff0000ffULL;
            x = (x | x << 8) & 0x100f00f00f00f00fULL;
            x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
            x = (x | x << 2) & 0x1249249249249249ULL;
            return x;
        };
        std::vector<std::pair<std::uint64_t, int>> keyed(nt);
        for (std::size_t t = 0; t < nt; ++t) {
            const Vec3 q = (tri_centre_[t] - lo) * scale;
            auto cell = [](double c) { return static_cast<std::uint64_t>(std::clamp(c, 0.0, 2097151.0)); };
            keyed[t] = {spread(cell(q.x)) | spread(cell(q.y)) << 1 | spread(cell(q.z)) << 2, static_cast<int>(t)};
        }
        std::sort(keyed.begin(), keyed.end());
        morton_.resize(nt);
        for (std::size_t q = 0; q < nt; ++q) morton_[q] = keyed[q].second;
    }
    distance_ = std::make_unique<MeshDistance>(mesh_);
    if (winding_) winding();
    if (local_signs_ && orientation_from_winding() < 0) {
        // Inward-facing open surface: flip it so pseudo-normals point out
        // (the winding-number test uses |w| and is unaffected).
        mesh_.flip_orientation();
        for (auto& n : face_normal_) n = -n;
        for (auto& n : vertex_normal_) n = -n;
        for (auto& e : edge_normal_)
            for (auto& n : e) n = -n;
    }
}

double MeshField::orientation_from_winding() const {
    // Crossing the surface along its normal, w drops by one if the normals
    // point out (w ~ 1 behind the surface, ~0 in front) and rises if not.
    const WindingNumber& wn = winding();
    const std::size_t nt = mesh_.triangles.size();
    const std::size_t step = std::max<std::size_t>(1, nt / 64);
    double sum = 0;
    for (std::size_t t = 0; t < nt; t += step) {
        const auto& tri = mesh_.triangles[t];
        if (repeated_index(tri)) continue;
        const Vec3 &a = mesh_.vertices[tri[0]], &b = mesh_.vertices[tri[1]], &c = mesh_.vertices[tri[2]];
        const double area = 0.5 * length(cross(b - a, c - a));
        const Vec3 centre = (a + b + c) / 3.0, offset = face_normal_[t] * (0.05 * std::sqrt(area));
        sum += wn(centre - offset) - wn(centre + offset);
    }
    return sum;
}

MeshField::~MeshField() = default;

Box MeshField::bounds() const { return bounds_; }

const WindingNumber& MeshField::winding() const {
    std::call_once(winding_once_, [&] { winding_number_ = std::make_unique<WindingNumber>(mesh_); });
    return *winding_number_;
}

double MeshField::winding_number(const Vec3& p) const { return winding()(p); }

double MeshField::pseudo_normal_sign(const Vec3& p, const Vec3& closest, int t, int feature) const {
    const auto& tri = mesh_.triangles[t];
    Vec3 n;
    switch (static_cast<TriangleFeature>(feature)) {
        case TriangleFeature::Face: n = face_normal_[t]; break;
        case TriangleFeature::Vertex0: n = vertex_normal_[tri[0]]; break;
        case TriangleFeature::Vertex1: n = vertex_normal_[tri[1]]; break;
        case TriangleFeature::Vertex2: n = vertex_normal_[tri[2]]; break;
        case TriangleFeature::Edge01: n = edge_normal_[t][0]; break;
        case TriangleFeature::Edge12: n = edge_normal_[t][1]; break;
        case TriangleFeature::Edge20: n = edge_normal_[t][2]; break;
    }
    return dot(p - closest, n) < 0 ? -1.0 : 1.0;
}

double MeshField::eval(const Vec3& p) const {
    const MeshDistance::Closest c = distance_->closest(p);
    if (c.distance == 0) return 0.0;
    if (winding_) return std::fabs(winding()(p)) > 0.5 ? -c.distance : c.distance;
    const auto& tri = mesh_.triangles[c.triangle];
    ClosestOnTriangle f = closest_on_triangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]);
    return pseudo_normal_sign(p, f.point, c.triangle, static_cast<int>(f.feature)) * c.distance;
}

void MeshField::sample(const Grid& grid, double band, std::vector<float>& out) const {
    const std::size_t n = grid.size();
    // STRATA_MESH_TIMING=1 prints the time of each stage (for bench/bench_mesh_sdf_vdb).
    static const bool timing = std::getenv("STRATA_MESH_TIMING") != nullptr;
    auto t0 = std::chrono::steady_clock::now();
    auto lap = [&](const char* what) {
        if (!timing) return;
        auto t1 = std::chrono::steady_clock::now();
        std::fprintf(stderr, "  [mesh_sdf] %-12s %.3f s\n", what, std::chrono::duration<double>(t1 - t0).count());
        t0 = t1;
    };
    out.assign(n, kInf);
    lap("assign");
    if (n == 0) return;
    const double h = grid.h;
    const double width = std::max(options_.exact_band_cells, 1.0) * h;  // >= h keeps the band closed
    const float fwidth = static_cast<float>(width);

    // Patches: runs of triangles along a Morton curve, about a cell across
    // (one triangle each where triangles are a cell or larger). Each patch
    // is rasterised over the vertices within the band of its bounding ball,
    // and a vertex that already holds a value nearer than the ball (or than
    // a triangle's own ball) skips the exact tests: where triangles are far
    // smaller than a cell (a fine scan on a coarse lattice) dozens of them
    // reach each vertex, and this rejects most of them.
    const int nt = static_cast<int>(mesh_.triangles.size());
    const int per_patch = std::clamp(static_cast<int>(0.25 * h * h / (mean_radius_ * mean_radius_)), 1, 64);
    struct Patch {
        int first, count;  // into morton_
        Vec3 centre;
        double radius;
        std::array<int, 6> range;  // i0 i1 j0 j1 k0 k1, i0 > i1 when outside the grid
    };
    std::vector<Patch> patches;
    patches.reserve(nt / per_patch + 1);
    for (int first = 0; first < nt; first += per_patch) {
        Patch P;
        P.first = first;
        P.count = std::min(per_patch, nt - first);
        Box b;
        for (int q = first; q < first + P.count; ++q)
            for (int v : mesh_.triangles[morton_[q]]) b.extend(mesh_.vertices[v]);
        P.centre = (b.lo + b.hi) * 0.5;
        P.radius = 0;
        for (int q = first; q < first + P.count; ++q)
            for (int v : mesh_.triangles[morton_[q]]) {
                const Vec3 d = mesh_.vertices[v] - P.centre;
                P.radius = std::max(P.radius, dot(d, d));
            }
        P.radius = std::sqrt(P.radius);
        b = b.grown(width);
        auto& r = P.range;
        if (!(lattice_range(b.lo.x, b.hi.x, grid.origin.x, h, grid.nx, r[0], r[1]) &&
              lattice_range(b.lo.y, b.hi.y, grid.origin.y, h, grid.ny, r[2], r[3]) &&
              lattice_range(b.lo.z, b.hi.z, grid.origin.z, h, grid.nz, r[4], r[5])))
            continue;
        patches.push_back(P);
    }
    // Bin patches by slabs of k planes; each slab is one task, and within a
    // slab patches are visited in order, so the result (the first triangle
    // reaching the smallest distance) is independent of threads.
    constexpr int kSlab = 4;
    const int nslab = (grid.nz + kSlab - 1) / kSlab;
    std::vector<std::size_t> start(nslab + 1, 0);
    for (const Patch& P : patches)
        for (int sl = P.range[4] / kSlab; sl <= P.range[5] / kSlab; ++sl) ++start[sl + 1];
    for (int sl = 0; sl < nslab; ++sl) start[sl + 1] += start[sl];
    std::vector<int> binned(start[nslab]);
    {
        std::vector<std::size_t> fill(start.begin(), start.end() - 1);
        for (int q = 0; q < static_cast<int>(patches.size()); ++q)
            for (int sl = patches[q].range[4] / kSlab; sl <= patches[q].range[5] / kSlab; ++sl) binned[fill[sl]++] = q;
    }

    // The band records the triangle nearest to each vertex: ties go to the
    // lowest index (as if the triangles were visited in index order, so the
    // patches change no value), and beyond the band the distance is carried
    // outward as closest points from it (runtime/closest_point_transform.h).
    // (Left uninitialised: only entries the band writes are read.)
    std::unique_ptr<std::int32_t[]> nearest_triangle(new std::int32_t[n]);
    {
        Progress progress("distance to " + name_, static_cast<std::size_t>(nslab));
        tbb::parallel_for(0, nslab, [&](int sl) {
            const double w2 = width * width;
            // The exact test of triangle t at vertex p (row index `at`).
            // in_patch: p was not clipped to t's own region (nearest_reach.h)
            auto visit = [&](int t, const Vec3& p, std::size_t at, bool in_patch) {
                float& slot = out[at];
                const Vec3 pc = p - tri_centre_[t];
                const double pc2 = dot(pc, pc);
                {
                    const double held = std::fabs(slot) * kTieMargin + tri_radius_[t];
                    if (pc2 > held * held) return;
                }
                if (in_patch && !tri_reach_.empty()) {
                    // beside the triangle's ball, in its plane, farther than
                    // its Voronoi region reaches (one dot product: the
                    // prism of the planar raster costs as much as it saves)
                    const double a = dot(pc, face_normal_[t]), beside = tri_radius_[t] + width * tri_reach_[t] + 1e-9 * h;
                    if (pc2 - a * a > beside * beside) return;
                }
                const auto& tri = mesh_.triangles[t];
                const ClosestOnTriangle c =
                    closest_on_triangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]], mesh_.vertices[tri[2]]);
                const Vec3 d = p - c.point;
                const double dd = dot(d, d);
                if (dd > w2) return;
                const float dist = static_cast<float>(std::sqrt(dd));
                const float held = std::fabs(slot);
                if (!(dist < held || (dist == held && t < nearest_triangle[at]))) return;
                slot = (winding_ && !local_signs_) ? dist
                                : static_cast<float>(pseudo_normal_sign(p, c.point, t, static_cast<int>(c.feature))) * dist;
                nearest_triangle[at] = t;
            };
            for (std::size_t bi = start[sl]; bi < start[sl + 1]; ++bi) {
                const Patch& P = patches[binned[bi]];
                const auto& r = P.range;
                const int k0 = std::max(r[4], sl * kSlab), k1 = std::min(r[5], sl * kSlab + kSlab - 1);
                // A single triangle: along each lattice row, the vertices
                // that can be within the band form an interval of i: inside
                // the slab |n.(p - A)| <= width and inside the three
                // half-spaces m_e.(p - e0) >= -width bounding the triangle's
                // prism (m_e the inward in-plane edge normals). Each
                // constraint is linear in i. A patch: the interval where the
                // row is within width of the patch's ball.
                const int t0 = morton_[P.first];
                const Vec3& fn = face_normal_[t0];
                const bool planar_reject = P.count == 1 && dot(fn, fn) > 0.5;
                const auto& tri0 = mesh_.triangles[t0];
                const Vec3* corner[3] = {&mesh_.vertices[tri0[0]], &mesh_.vertices[tri0[1]], &mesh_.vertices[tri0[2]]};
                Vec3 m[3];
                if (planar_reject)
                    for (int e = 0; e < 3; ++e) m[e] = normalize(cross(fn, *corner[(e + 1) % 3] - *corner[e]));
                const double reach = P.radius + width;
                // how far beside the triangle (in its plane) it can be the nearest
                const double beside = tri_reach_.empty() ? width : width * tri_reach_[t0] + 1e-9 * h;
                const double inv_h = 1.0 / h;
                for (int k = k0; k <= k1; ++k) {
                    // the ball's rows in this plane (all rows for a planar triangle)
                    int j0 = r[2], j1 = r[3];
                    if (!planar_reject) {
                        const double dz = grid.origin.z + k * h - P.centre.z, room = reach * reach - dz * dz;
                        if (room < 0) continue;
                        const double half = std::sqrt(room), cy = (P.centre.y - grid.origin.y) * inv_h;
                        j0 = std::max(j0, static_cast<int>(std::ceil(cy - half * inv_h - 1e-9)));
                        j1 = std::min(j1, static_cast<int>(std::floor(cy + half * inv_h + 1e-9)));
                    }
                    for (int j = j0; j <= j1; ++j) {
                        const std::size_t row = grid.index(0, j, k);
                        int ia = r[0], ib = r[1];
                        const Vec3 p0 = grid.point(0, j, k);
                        // Clip [ia, ib] to { i : lo <= slope * i + offset <= hi }.
                        auto clip = [&](double slope, double offset, double lo, double hi) {
                            if (std::fabs(slope) > 1e-12 * h) {
                                const double inv = 1.0 / slope;
                                double a = (lo - offset) * inv, b = (hi - offset) * inv;
                                if (a > b) std::swap(a, b);
                                a = std::clamp(a, -1e9, 1e9);
                                b = std::clamp(b, -1e9, 1e9);
                                ia = std::max(ia, static_cast<int>(std::ceil(a - 1e-9)));
                                ib = std::min(ib, static_cast<int>(std::floor(b + 1e-9)));
                            } else if (offset < lo || offset > hi) {
                                ib = ia - 1;
                            }
                        };
                        if (planar_reject) {
                            clip(fn.x * h, dot(p0 - *corner[0], fn), -width, width);
                            for (int e = 0; e < 3 && ia <= ib; ++e)
                                clip(m[e].x * h, dot(p0 - *corner[e], m[e]), -beside, 1e300);
                        } else {
                            // (x - cx)^2 <= reach^2 - (y - cy)^2 - (z - cz)^2
                            const double dy = p0.y - P.centre.y, dz = p0.z - P.centre.z;
                            const double room = reach * reach - dy * dy - dz * dz;
                            if (room < 0) continue;
                            const double half = std::sqrt(room);
                            clip(h, p0.x - P.centre.x, -half, half);
                        }
                        if (ia > ib) continue;
                        for (int i = ia; i <= ib; ++i) {
                            const Vec3 p = grid.point(i, j, k);
                            const std::size_t at = row + i;
                            if (P.count == 1) {
                                visit(t0, p, at, !planar_reject);
                                continue;
                            }
                            const double held = std::fabs(out[at]) * kTieMargin + P.radius;
                            const Vec3 pc = p - P.centre;
                            if (dot(pc, pc) > held * held) continue;
                            for (int q = P.first; q < P.first + P.count; ++q) visit(morton_[q], p, at, true);
                        }
                    }
                }
            }
            progress.advance();
        });
    }

    lap("rasterise");
    // The band: vertices whose exact distance is within the width (beyond
    // it a value may come from a triangle that is not the nearest).
    std::vector<std::uint8_t> known(n, 0);
    std::vector<std::vector<std::size_t>> plane_band(grid.nz);
    std::vector<std::size_t> plane_count(grid.nz, 0);
    tbb::parallel_for(0, grid.nz, [&](int k) {
        const std::size_t first = grid.index(0, 0, k), last = first + static_cast<std::size_t>(grid.nx) * grid.ny;
        std::size_t count = 0;
        for (std::size_t i = first; i < last; ++i) {
            if (std::fabs(out[i]) <= fwidth) {
                known[i] = 1;
                ++count;
                if (winding_) plane_band[k].push_back(i);
            } else {
                out[i] = kInf;
            }
        }
        plane_count[k] = count;
    });
    std::size_t band_count = 0;
    for (std::size_t c : plane_count) band_count += c;
    std::vector<std::size_t> band_index;
    if (winding_) {
        band_index.reserve(band_count);
        for (auto& b : plane_band) band_index.insert(band_index.end(), b.begin(), b.end());
    }
    if (band_count == 0) {
        // The surface does not come near this grid: no band to march from.
        Field::sample(grid, band, out);
        return;
    }
    auto point_of = [&](std::size_t idx) {
        const std::size_t layer = static_cast<std::size_t>(grid.nx) * grid.ny;
        int k = static_cast<int>(idx / layer);
        std::size_t rest = idx - static_cast<std::size_t>(k) * layer;
        int j = static_cast<int>(rest / grid.nx);
        int i = static_cast<int>(rest - static_cast<std::size_t>(j) * grid.nx);
        return grid.point(i, j, k);
    };
    // Coarse cells (stride s) near holes and non-manifold edges, for the
    // winding-number passes below.
    constexpr int s = 4;
    auto cells = [](int m) { return std::max(1, (m - 1 + s - 1) / s); };
    const int cx = cells(grid.nx), cy = cells(grid.ny), cz = cells(grid.nz);
    const std::size_t ncells = static_cast<std::size_t>(cx) * cy * cz;
    auto cell_index = [&](int a, int b, int c) { return (static_cast<std::size_t>(c) * cy + b) * cx + a; };
    auto cell_of = [&](std::size_t idx) {
        const std::size_t layer = static_cast<std::size_t>(grid.nx) * grid.ny;
        int k = static_cast<int>(idx / layer);
        std::size_t rest = idx - static_cast<std::size_t>(k) * layer;
        int j = static_cast<int>(rest / grid.nx);
        int i = static_cast<int>(rest - static_cast<std::size_t>(j) * grid.nx);
        return cell_index(std::min(i / s, cx - 1), std::min(j / s, cy - 1), std::min(k / s, cz - 1));
    };
    auto near_defects = [&](double reach) {
        std::vector<std::uint8_t> mask(ncells, 0);
        auto crange = [&](double lo, double hi, double o, int m, int& c0, int& c1) {
            c0 = std::max(0, static_cast<int>(std::floor(std::max(-1e9, (lo - o) / (s * h)))));
            c1 = std::min(m - 1, static_cast<int>(std::floor(std::min(1e9, (hi - o) / (s * h)))));
            return c0 <= c1;
        };
        for (std::size_t e = 0; e + 1 < defect_edges_.size(); e += 2) {
            Box b;
            b.extend(mesh_.vertices[defect_edges_[e]]);
            b.extend(mesh_.vertices[defect_edges_[e + 1]]);
            b = b.grown(reach);
            int a0, a1, b0, b1, c0, c1;
            if (!crange(b.lo.x, b.hi.x, grid.origin.x, cx, a0, a1) ||
                !crange(b.lo.y, b.hi.y, grid.origin.y, cy, b0, b1) ||
                !crange(b.lo.z, b.hi.z, grid.origin.z, cz, c0, c1))
                continue;
            for (int c = c0; c <= c1; ++c)
                for (int bb = b0; bb <= b1; ++bb)
                    for (int a = a0; a <= a1; ++a) mask[cell_index(a, bb, c)] = 1;
        }
        return mask;
    };
    if (winding_) {
        // With local signs, only band vertices near a rim need the winding
        // number; within a few band widths of it w drifts from the local side.
        const WindingNumber& wn = winding();
        std::vector<std::uint8_t> near_rim;
        if (local_signs_) {
            near_rim = near_defects(6 * width);
            std::vector<std::size_t> keep;
            for (std::size_t idx : band_index)
                if (near_rim[cell_of(idx)]) keep.push_back(idx);
            band_index.swap(keep);
        }
        tbb::parallel_for(std::size_t{0}, band_index.size(), [&](std::size_t b) {
            const std::size_t idx = band_index[b];
            const float mag = std::fabs(out[idx]);
            out[idx] = std::fabs(wn(point_of(idx))) > 0.5 ? -mag : mag;
        });
    }
    const std::vector<std::uint8_t> band_mask = winding_ ? known : std::vector<std::uint8_t>{};

    lap("band/signs");
    if (band <= width) {
        // Nothing beyond the exact band is asked for: signs suffice there.
        fill_signs_outside_band(grid, out, known, fwidth);
    } else {
        // Sites: the band vertices in index order (numbered per plane, so
        // the numbering does not depend on threads), each with its closest
        // point and triangle; nearest_triangle then holds each vertex's site.
        if (band_count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
            throw RuntimeError(ErrorKind::Resource, name_ + ": the grid is too large for the distance extension; lower --resolution");
        std::vector<std::size_t> plane_first(grid.nz + 1, 0);
        for (int k = 0; k < grid.nz; ++k) plane_first[k + 1] = plane_first[k] + plane_count[k];
        std::vector<SurfacePoint> site_point(band_count);
        std::vector<std::int32_t> site_triangle(band_count);
        std::int32_t* site = nearest_triangle.get();
        tbb::parallel_for(0, grid.nz, [&](int k) {
            std::size_t next = plane_first[k];
            for (int j = 0; j < grid.ny; ++j)
                for (int i = 0; i < grid.nx; ++i) {
                    const std::size_t idx = grid.index(i, j, k);
                    if (!known[idx]) continue;
                    const int t = site[idx];
                    const auto& tri = mesh_.triangles[t];
                    const Vec3 q = closest_on_triangle(grid.point(i, j, k), mesh_.vertices[tri[0]], mesh_.vertices[tri[1]],
                                                       mesh_.vertices[tri[2]]).point - grid.origin;
                    site_point[next] = {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)};
                    site_triangle[next] = t;
                    site[idx] = static_cast<std::int32_t>(next++);
                }
        });
        propagate_closest_points(grid, out, known, {site, n}, site_point);
        lap("propagate");
        // The exact distance to the triangle each vertex's point came from:
        // never larger than the distance to that point, and exact wherever
        // the triangle is the nearest one.
        const float limit = static_cast<float>(std::min(band, static_cast<double>(std::numeric_limits<float>::max())));
        tbb::parallel_for(0, grid.nz, [&](int k) {
            for (int j = 0; j < grid.ny; ++j)
                for (int i = 0; i < grid.nx; ++i) {
                    const std::size_t idx = grid.index(i, j, k);
                    if (known[idx]) continue;
                    float v = out[idx];
                    if (std::isfinite(v)) {
                        const int t = site_triangle[site[idx]];
                        const auto& tri = mesh_.triangles[t];
                        const Vec3 p = grid.point(i, j, k);
                        const Vec3 c = closest_on_triangle(p, mesh_.vertices[tri[0]], mesh_.vertices[tri[1]],
                                                           mesh_.vertices[tri[2]]).point;
                        const float d = static_cast<float>(length(p - c));
                        if (d < std::fabs(v)) v = std::copysign(d, v);
                    }
                    if (std::fabs(v) <= limit) {
                        known[idx] = 1;
                    } else {
                        v = std::copysign(limit, v);
                    }
                    out[idx] = v;
                }
        });
    }
    lap("extend");

    if (!winding_) return;

    // The extension gives each far vertex the sign of the band it came from.
    // Across a hole the band has a gap, so near the hole's virtual cap that
    // sign can be wrong; there signs are re-derived from the winding number,
    // per coarse cell (stride s) of the cap region: copied from the corners
    // where the cell holds no band and the corners agree, evaluated at every
    // vertex where they disagree (the cap passes through) or the cell is
    // next to a rim. Elsewhere the nearest band is on the right side.
    const WindingNumber& wn = winding();
    auto coarse_index = [&](int a, int b, int c) {
        return (static_cast<std::size_t>(c) * (cy + 1) + b) * (cx + 1) + a;
    };
    // Coarse cells that meet a cap region (grown by a cell diagonal and the band).
    const double margin = width + s * h * std::sqrt(3.0);
    std::vector<std::uint8_t> in_cap(ncells, 0);
    for (const Box& cap : cap_boxes_) {
        Box b = cap.grown(margin);
        auto crange = [&](double lo, double hi, double o, int m, int& c0, int& c1) {
            c0 = std::max(0, static_cast<int>(std::floor(std::max(-1e9, (lo - o) / (s * h)))));
            c1 = std::min(m - 1, static_cast<int>(std::floor(std::min(1e9, (hi - o) / (s * h)))));
            return c0 <= c1;
        };
        int a0, a1, b0, b1, c0, c1;
        if (!crange(b.lo.x, b.hi.x, grid.origin.x, cx, a0, a1) || !crange(b.lo.y, b.hi.y, grid.origin.y, cy, b0, b1) ||
            !crange(b.lo.z, b.hi.z, grid.origin.z, cz, c0, c1))
            continue;
        for (int c = c0; c <= c1; ++c)
            for (int bb = b0; bb <= b1; ++bb)
                for (int a = a0; a <= a1; ++a) in_cap[cell_index(a, bb, c)] = 1;
    }
    // The winding number at the corners of those cells (band corners keep their sign).
    std::vector<std::int8_t> coarse_inside(static_cast<std::size_t>(cx + 1) * (cy + 1) * (cz + 1), -1);
    tbb::parallel_for(0, cz + 1, [&](int c) {
        for (int b = 0; b <= cy; ++b)
            for (int a = 0; a <= cx; ++a) {
                bool needed = false;
                for (int corner = 0; corner < 8 && !needed; ++corner) {
                    int ca = a - (corner & 1), cb = b - ((corner >> 1) & 1), cc = c - ((corner >> 2) & 1);
                    needed = ca >= 0 && cb >= 0 && cc >= 0 && ca < cx && cb < cy && cc < cz && in_cap[cell_index(ca, cb, cc)];
                }
                if (!needed) continue;
                int i = std::min(a * s, grid.nx - 1), j = std::min(b * s, grid.ny - 1), k = std::min(c * s, grid.nz - 1);
                std::size_t f = grid.index(i, j, k);
                bool inside = (band_mask[f] && out[f] != 0) ? out[f] < 0 : std::fabs(wn(grid.point(i, j, k))) > 0.5;
                coarse_inside[coarse_index(a, b, c)] = inside ? 1 : 0;
            }
    });
    // Per cell: 0 copy the corners' common sign (no band inside, corners
    // agree), 1 keep the marched sign (away from every cap), 2 evaluate w at
    // each vertex (a cap or the surface passes through, near a rim).
    std::vector<std::uint8_t> action(ncells, 1);
    std::vector<std::int8_t> cell_sign(ncells, 0);
    const std::vector<std::uint8_t> near_rim = near_defects(margin);
    tbb::parallel_for(0, cz, [&](int c) {
        for (int b = 0; b < cy; ++b)
            for (int a = 0; a < cx; ++a) {
                const std::size_t ci = cell_index(a, b, c);
                if (!in_cap[ci]) continue;
                int sum = 0;
                for (int corner = 0; corner < 8; ++corner)
                    sum += coarse_inside[coarse_index(a + (corner & 1), b + ((corner >> 1) & 1), c + ((corner >> 2) & 1))];
                bool agree = sum == 0 || sum == 8;
                bool has_band = false;
                for (int k = c * s; k <= std::min(c * s + s, grid.nz - 1) && !has_band; ++k)
                    for (int j = b * s; j <= std::min(b * s + s, grid.ny - 1) && !has_band; ++j)
                        for (int i = a * s; i <= std::min(a * s + s, grid.nx - 1); ++i)
                            if (band_mask[grid.index(i, j, k)]) {
                                has_band = true;
                                break;
                            }
                if (!has_band && agree) {
                    action[ci] = 0;
                    cell_sign[ci] = sum == 8 ? -1 : 1;
                } else if (!has_band || near_rim[ci]) {
                    action[ci] = 2;
                }  // else: the surface passes through, away from a rim: the band separates
            }
    });
    tbb::parallel_for(0, grid.nz, [&](int k) {
        const int c = std::min(k / s, cz - 1);
        for (int j = 0; j < grid.ny; ++j) {
            const int b = std::min(j / s, cy - 1);
            for (int i = 0; i < grid.nx; ++i) {
                const std::size_t idx = grid.index(i, j, k);
                if (band_mask[idx]) continue;
                const std::size_t ci = cell_index(std::min(i / s, cx - 1), b, c);
                float mag = std::fabs(out[idx]);
                if (action[ci] == 0) {
                    out[idx] = cell_sign[ci] < 0 ? -mag : mag;
                } else if (action[ci] == 2) {
                    out[idx] = std::fabs(wn(grid.point(i, j, k))) > 0.5 ? -mag : mag;
                }
            }
        }
    });
    lap("far signs");
}

std::shared_ptr<const MeshField> make_mesh_field(TriangleMesh mesh, const std::string& name,
                                                 const MeshFieldOptions& options) {
    return std::make_shared<const MeshField>(std::move(mesh), name, options);
}

std::shared_ptr<const MeshField> make_mesh_field(const std::string& path, const MeshFieldOptions& options) {
    return make_mesh_field(read_mesh(path), path, options);
}

}  // namespace strata
