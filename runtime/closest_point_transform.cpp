// Closest-point propagation by diagonal sweeps (the orderings of Zhao's fast
// sweeping method, "A fast sweeping method for Eikonal equations", 2005):
// each sweep visits the lattice from one corner to the opposite one and
// offers every vertex the points of its three upwind neighbours (the ones
// already visited in that sweep). A point thus travels along staircase
// paths that hug the straight line from the surface to the vertex, where
// the vertices on the way share the vertex's nearest point, so the greedy
// choice at each vertex rarely loses it. Eight sweeps cover every direction.
//
// Parallel and deterministic (after Detrixhe, Gibou & Min, "A parallel fast
// sweeping method for the Eikonal equation", 2013, here over bricks): the
// lattice is cut into bricks, and in one sweep a brick only reads the bricks
// before it along the three axes, so the bricks on one diagonal plane
// I + J + K = w (in sweep order) are independent and run in parallel, the
// planes in turn. Every vertex then reads exactly the neighbour values a
// sequential sweep would give it, whatever the thread count.
#include "runtime/closest_point_transform.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "runtime/errors.h"

namespace strata {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

class Sweeper {
public:
    // Brick edge in vertices: a 32 x 8 x 8 brick (rows of 32 floats) keeps a
    // brick's working set in L2 while leaving dozens of bricks per diagonal.
    static constexpr int kBx = 32, kBy = 8, kBz = 8;

    Sweeper(const Grid& g, std::vector<float>& v, const std::vector<std::uint8_t>& known, std::span<std::int32_t> site,
            std::span<const SurfacePoint> points)
        : g_(g), v_(v.data()), known_(known.data()), site_(site.data()), points_(points.data()) {
        for (int d = 0; d < 3; ++d) {
            const int n = d == 0 ? g.nx : (d == 1 ? g.ny : g.nz);
            coord_[d].resize(n);
            for (int i = 0; i < n; ++i) coord_[d][i] = static_cast<float>(i * g.h);
        }
        layer_ = static_cast<std::ptrdiff_t>(g.nx) * g.ny;
        bricks_ = {(g.nx + kBx - 1) / kBx, (g.ny + kBy - 1) / kBy, (g.nz + kBz - 1) / kBz};
        // Bricks by diagonal plane, in sweep coordinates (flipped per sweep).
        planes_.resize(bricks_[0] + bricks_[1] + bricks_[2] - 2);
        for (int c = 0; c < bricks_[2]; ++c)
            for (int b = 0; b < bricks_[1]; ++b)
                for (int a = 0; a < bricks_[0]; ++a) planes_[a + b + c].push_back({a, b, c});
    }

    // One sweep from the corner where each axis runs in direction s[d] (+-1).
    void sweep(const std::array<int, 3>& s) {
        for (const auto& plane : planes_) {
            tbb::parallel_for(std::size_t{0}, plane.size(), [&](std::size_t b) {
                std::array<int, 3> brick = plane[b];
                for (int d = 0; d < 3; ++d)
                    if (s[d] < 0) brick[d] = bricks_[d] - 1 - brick[d];
                sweep_brick(brick, s);
            });
        }
    }

    // Offers each unknown vertex next to the band (within one step along
    // every axis) the points of all the band vertices around it. A vertex
    // just outside the band may have its nearest point at a diagonal band
    // neighbour; band vertices keep their own points, so the sweeps, which
    // only look along the axes, would never carry it over. Reads only band
    // vertices and writes only others, so the vertices are independent.
    void seed_next_to_band() {
        const int nx = g_.nx, ny = g_.ny, nz = g_.nz;
        tbb::parallel_for(0, nz, [&](int k) {
            const int k0 = std::max(k - 1, 0), k1 = std::min(k + 1, nz - 1);
            for (int j = 0; j < ny; ++j) {
                const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, ny - 1);
                // Band vertices in the 3 x 3 column around each vertex of the
                // row, counted per i, so rows far from the band are skipped fast.
                std::vector<std::uint8_t> column(nx, 0);
                bool any = false;
                for (int kk = k0; kk <= k1; ++kk)
                    for (int jj = j0; jj <= j1; ++jj) {
                        const std::uint8_t* row = known_ + g_.index(0, jj, kk);
                        for (int i = 0; i < nx; ++i) {
                            column[i] |= row[i];
                            any |= row[i] != 0;
                        }
                    }
                if (!any) continue;
                const float y = coord_[1][j], z = coord_[2][k];
                for (int i = 0; i < nx; ++i) {
                    const int i0 = std::max(i - 1, 0), i1 = std::min(i + 1, nx - 1);
                    const std::ptrdiff_t t = static_cast<std::ptrdiff_t>(g_.index(i, j, k));
                    if (known_[t] || !(column[i0] | column[i] | column[i1])) continue;
                    // The sign comes from the band vertices along the axes
                    // (as in the sweeps: a band at least h wide puts them on
                    // the vertex's side), the one farthest from the surface
                    // if they differ; a diagonal one may lie across a thin
                    // band. Without one the sweeps reach the vertex instead.
                    float sign = 0;
                    const std::ptrdiff_t face[6] = {i > 0 ? t - 1 : t, i + 1 < nx ? t + 1 : t,
                                                    j > 0 ? t - nx : t, j + 1 < ny ? t + nx : t,
                                                    k > 0 ? t - layer_ : t, k + 1 < nz ? t + layer_ : t};
                    for (std::ptrdiff_t n : face)
                        if (n != t && known_[n] && std::fabs(v_[n]) > std::fabs(sign)) sign = v_[n];
                    if (sign == 0) continue;
                    // Points, though, may come from any band neighbour: each is on the surface.
                    const float x = coord_[0][i];
                    float best = std::numeric_limits<float>::infinity(), ignored = 0;
                    std::int32_t best_site = site_[t];
                    for (int kk = k0; kk <= k1; ++kk)
                        for (int jj = j0; jj <= j1; ++jj)
                            for (int ii = i0; ii <= i1; ++ii) {
                                const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g_.index(ii, jj, kk));
                                if (known_[n]) offer(n, x, y, z, best, best_site, ignored);
                            }
                    v_[t] = std::copysign(std::sqrt(best), sign);
                    site_[t] = best_site;
                }
            }
        });
    }

private:
    void sweep_brick(const std::array<int, 3>& brick, const std::array<int, 3>& s) {
        const int edge[3] = {kBx, kBy, kBz};
        const int dims[3] = {g_.nx, g_.ny, g_.nz};
        int first[3], last[3];  // vertex range of the brick, in visiting order (last inclusive)
        for (int d = 0; d < 3; ++d) {
            int lo = brick[d] * edge[d], hi = std::min(lo + edge[d], dims[d]) - 1;
            first[d] = s[d] > 0 ? lo : hi;
            last[d] = s[d] > 0 ? hi : lo;
        }
        // The vertex where each axis starts in this sweep has no upwind
        // neighbour along it (the vertex itself stands in: it offers nothing new).
        const int start[3] = {s[0] > 0 ? 0 : g_.nx - 1, s[1] > 0 ? 0 : g_.ny - 1, s[2] > 0 ? 0 : g_.nz - 1};
        const std::ptrdiff_t up_x = s[0], up_y = static_cast<std::ptrdiff_t>(s[1]) * g_.nx, up_z = s[2] * layer_;
        const int len_x = (last[0] - first[0]) * s[0] + 1, len_y = (last[1] - first[1]) * s[1] + 1;
        for (int k = first[2];; k += s[2]) {
            const float z = coord_[2][k];
            const bool has_z = k != start[2];
            // The brick's rows in this plane are visited skewed: at step m
            // row r is at position m - r along x. Each vertex's upwind
            // neighbours along x and y were visited at step m - 1, so the
            // rows' dependency chains (through the x neighbour just
            // written) are independent within a step and the processor
            // overlaps them, instead of waiting on one chain at a time.
            for (int m = 0; m < len_x + len_y - 1; ++m) {
                const int r_lo = std::max(0, m - (len_x - 1)), r_hi = std::min(len_y - 1, m);
                for (int r = r_lo; r <= r_hi; ++r) {
                    const int j = first[1] + r * s[1], i = first[0] + (m - r) * s[0];
                    const std::ptrdiff_t t = static_cast<std::ptrdiff_t>(g_.index(i, j, k));
                    if (known_[t]) continue;
                    // Branch-free choice among the three upwind points: which
                    // one wins is data dependent and would mispredict; a
                    // missing neighbour is stood in for by the vertex itself.
                    const std::ptrdiff_t nx = i == start[0] ? t : t - up_x;
                    const std::ptrdiff_t ny = j == start[1] ? t : t - up_y;
                    const std::ptrdiff_t nz = has_z ? t - up_z : t;
                    const float x = coord_[0][i], y = coord_[1][j];
                    const std::int32_t own = site_[t];
                    float vt = v_[t];
                    float best = vt * vt;
                    std::int32_t best_site = own;
                    offer(nx, x, y, z, best, best_site, vt);
                    offer(ny, x, y, z, best, best_site, vt);
                    offer(nz, x, y, z, best, best_site, vt);
                    if (best_site != own) {
                        v_[t] = std::copysign(std::sqrt(best), vt);
                        site_[t] = best_site;
                    }
                }
            }
            if (k == last[2]) break;
        }
    }

    // Offers the point of neighbour n to a vertex at (x, y, z) whose best so
    // far is at squared distance `best` (site best_site, signed value `sign`).
    void offer(std::ptrdiff_t n, float x, float y, float z, float& best, std::int32_t& best_site, float& sign) const {
        const std::int32_t sn = site_[n];
        const SurfacePoint c = points_[sn];
        const float dx = x - c.x, dy = y - c.y, dz = z - c.z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        const bool take = d2 < best;
        best = take ? d2 : best;
        best_site = take ? sn : best_site;
        sign = take ? v_[n] : sign;
    }

    const Grid& g_;
    float* v_;
    const std::uint8_t* known_;
    std::int32_t* site_;
    const SurfacePoint* points_;
    std::vector<float> coord_[3];
    std::ptrdiff_t layer_ = 0;
    std::array<int, 3> bricks_;
    std::vector<std::vector<std::array<int, 3>>> planes_;
};

}  // namespace

void propagate_closest_points(const Grid& grid, std::vector<float>& values, const std::vector<std::uint8_t>& known,
                              std::span<std::int32_t> site, std::span<const SurfacePoint> points,
                              const ClosestPointOptions& options) {
    const std::size_t n = grid.size();
    if (values.size() != n || known.size() != n || site.size() != n)
        throw RuntimeError(ErrorKind::Internal, "propagate_closest_points: arrays do not match the grid size");
    if (n == 0) return;
    if (points.size() >= static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
        throw RuntimeError(ErrorKind::Resource, "propagate_closest_points: too many surface points");
    // Unknown vertices start with no point (+inf, which every point beats).
    tbb::parallel_for(0, grid.nz, [&](int k) {
        const std::size_t first = grid.index(0, 0, k), last = first + static_cast<std::size_t>(grid.nx) * grid.ny;
        for (std::size_t i = first; i < last; ++i) {
            if (known[i]) {
                if (site[i] < 0 || static_cast<std::size_t>(site[i]) >= points.size())
                    throw RuntimeError(ErrorKind::Internal, "propagate_closest_points: a known vertex has no site");
            } else {
                values[i] = kInf;
            }
        }
    });
    // The points with a sentinel last, infinitely far: the site of vertices
    // no point has reached yet.
    std::vector<SurfacePoint> sites(points.begin(), points.end());
    const std::int32_t none = static_cast<std::int32_t>(sites.size());
    sites.push_back({kInf, kInf, kInf});
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        if (!known[i]) site[i] = none;
    });
    Sweeper sweeper(grid, values, known, site, sites);
    sweeper.seed_next_to_band();
    static constexpr std::array<std::array<int, 3>, 8> kOrders = {{{1, 1, 1},
                                                                   {-1, -1, -1},
                                                                   {-1, 1, 1},
                                                                   {1, -1, -1},
                                                                   {1, -1, 1},
                                                                   {-1, 1, -1},
                                                                   {1, 1, -1},
                                                                   {-1, -1, 1}}};
    for (int round = 0; round < std::max(options.rounds, 1); ++round)
        for (const auto& s : kOrders) sweeper.sweep(s);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        if (site[i] == none) site[i] = -1;
    });
}

}  // namespace strata
