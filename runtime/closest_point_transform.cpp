// Closest-point propagation by sweeps (after Zhao's fast sweeping method,
// "A fast sweeping method for Eikonal equations", 2005, and Danielsson's
// vector distance transform): each sweep visits the lattice's rows from one
// edge of the (y, z) square to the opposite one; every row first takes the
// points of the rows before it along y and z, then passes points along
// itself forward and backward in x. A point thus travels along staircase
// paths that hug the straight line from the surface to the vertex, where
// the vertices on the way share the vertex's nearest point, so the greedy
// choice at each vertex rarely loses it. Four sweeps (the four (y, z)
// directions, both x directions in each) cover every direction.
//
// Parallel and deterministic (after Detrixhe, Gibou & Min, "A parallel fast
// sweeping method for the Eikonal equation", 2013, here over bricks): the
// rows are grouped into bricks of 8 x 8 rows, and in one sweep a brick only
// reads the bricks before it along y and z, so the bricks on one diagonal
// J + K = w (in sweep order) are independent and run in parallel, the
// diagonals in turn. Every vertex then reads exactly the neighbour values a
// sequential sweep would give it, whatever the thread count.
//
// Speed: during the sweeps an unknown vertex holds its signed squared
// distance (no square roots until the end). Each row takes the offers of
// the rows before it all vertices at once (branch-free, so the compiler
// vectorises it); the recurrences along x keep the previous vertex's point
// in registers and run several independent rows interleaved.
#include "runtime/closest_point_transform.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>

#include "runtime/errors.h"

namespace strata {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr std::uint32_t kSign = 0x80000000u, kMagnitude = 0x7fffffffu;

inline std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }
inline float from_bits(std::uint32_t u) { return std::bit_cast<float>(u); }

// Offers each vertex of a row (values v, sites `site`, at x = xs[i], y, z)
// the point of the matching vertex of another row (values sv, sites ss).
// Band vertices (known) keep theirs. Masks instead of branches.
void offer_row(float* __restrict v, std::int32_t* __restrict site, const std::uint8_t* __restrict known,
               const float* __restrict sv, const std::int32_t* __restrict ss, const SurfacePoint* __restrict points,
               const float* __restrict xs, int count, float y, float z) {
    for (int i = 0; i < count; ++i) {
        const std::int32_t s = ss[i];
        const SurfacePoint c = points[s];
        const float dx = xs[i] - c.x, dy = y - c.y, dz = z - c.z;
        const float d2 = dx * dx + dy * dy + dz * dz;
        const std::uint32_t vt = bits(v[i]);
        const std::uint32_t take =
            (0u - static_cast<std::uint32_t>(d2 < from_bits(vt & kMagnitude))) & (static_cast<std::uint32_t>(known[i]) - 1u);
        const std::uint32_t offered = bits(d2) | (bits(sv[i]) & kSign);
        v[i] = from_bits((offered & take) | (vt & ~take));
        site[i] = static_cast<std::int32_t>((static_cast<std::uint32_t>(s) & take) |
                                            (static_cast<std::uint32_t>(site[i]) & ~take));
    }
}

class Sweeper {
public:
    // Rows per brick along y and z: 8 x 8 rows (a few hundred KB at 256^3,
    // in L2) leave dozens of bricks per diagonal at 256^3.
    static constexpr int kBy = 8, kBz = 8;

    // v: signed squared distances of unknown vertices, the band's values for
    // known ones (only their signs and sites are read).
    Sweeper(const Grid& g, float* v, const std::uint8_t* known, std::int32_t* site, const SurfacePoint* points)
        : g_(g), v_(v), known_(known), site_(site), points_(points) {
        for (int d = 0; d < 3; ++d) {
            const int n = d == 0 ? g.nx : (d == 1 ? g.ny : g.nz);
            coord_[d].resize(n);
            for (int i = 0; i < n; ++i) coord_[d][i] = static_cast<float>(i * g.h);
        }
        layer_ = static_cast<std::ptrdiff_t>(g.nx) * g.ny;
        bricks_ = {(g.ny + kBy - 1) / kBy, (g.nz + kBz - 1) / kBz};
        // Bricks by diagonal, in sweep coordinates (flipped per sweep).
        diagonals_.resize(bricks_[0] + bricks_[1] - 1);
        for (int c = 0; c < bricks_[1]; ++c)
            for (int b = 0; b < bricks_[0]; ++b) diagonals_[b + c].push_back({b, c});
    }

    // One sweep from the edge where y and z run in directions sy, sz (+-1).
    void sweep(int sy, int sz) {
        for (const auto& diagonal : diagonals_) {
            tbb::parallel_for(std::size_t{0}, diagonal.size(), [&](std::size_t b) {
                const int by = sy > 0 ? diagonal[b][0] : bricks_[0] - 1 - diagonal[b][0];
                const int bz = sz > 0 ? diagonal[b][1] : bricks_[1] - 1 - diagonal[b][1];
                sweep_brick(by, bz, sy, sz);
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
            std::vector<std::uint8_t> column(nx);
            for (int j = 0; j < ny; ++j) {
                const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, ny - 1);
                // Band vertices in the 3 x 3 column around each vertex of the
                // row, so rows far from the band are skipped fast.
                std::fill(column.begin(), column.end(), std::uint8_t{0});
                std::uint8_t any = 0;
                for (int kk = k0; kk <= k1; ++kk)
                    for (int jj = j0; jj <= j1; ++jj) {
                        const std::uint8_t* row = known_ + g_.index(0, jj, kk);
                        for (int i = 0; i < nx; ++i) {
                            column[i] |= row[i];
                            any |= row[i];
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
                    const std::ptrdiff_t face[6] = {i > 0 ? t - 1 : t,      i + 1 < nx ? t + 1 : t,
                                                    j > 0 ? t - nx : t,     j + 1 < ny ? t + nx : t,
                                                    k > 0 ? t - layer_ : t, k + 1 < nz ? t + layer_ : t};
                    for (std::ptrdiff_t n : face)
                        if (n != t && known_[n] && std::fabs(v_[n]) > std::fabs(sign)) sign = v_[n];
                    if (sign == 0) continue;
                    // Points, though, may come from any band neighbour: each is on the surface.
                    const float x = coord_[0][i];
                    float best = kInf;
                    std::int32_t best_site = site_[t];
                    for (int kk = k0; kk <= k1; ++kk)
                        for (int jj = j0; jj <= j1; ++jj)
                            for (int ii = i0; ii <= i1; ++ii) {
                                const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(g_.index(ii, jj, kk));
                                if (!known_[n]) continue;
                                const SurfacePoint c = points_[site_[n]];
                                const float dx = x - c.x, dy = y - c.y, dz = z - c.z;
                                const float d2 = dx * dx + dy * dy + dz * dz;
                                if (d2 < best) {
                                    best = d2;
                                    best_site = site_[n];
                                }
                            }
                    v_[t] = std::copysign(best, sign);
                    site_[t] = best_site;
                }
            }
        });
    }

private:
    void sweep_brick(int by, int bz, int sy, int sz) {
        // Rows of the brick in visiting order (last inclusive).
        const int y_lo = by * kBy, y_hi = std::min(y_lo + kBy, g_.ny) - 1;
        const int z_lo = bz * kBz, z_hi = std::min(z_lo + kBz, g_.nz) - 1;
        const int first_y = sy > 0 ? y_lo : y_hi, first_z = sz > 0 ? z_lo : z_hi;
        // The row where each axis starts in this sweep has no row before it.
        const int start_y = sy > 0 ? 0 : g_.ny - 1, start_z = sz > 0 ? 0 : g_.nz - 1;
        const std::ptrdiff_t up_y = static_cast<std::ptrdiff_t>(sy) * g_.nx, up_z = sz * layer_;
        const int nx = g_.nx;
        const float* xs = coord_[0].data();
        const int rows_y = y_hi - y_lo + 1, rows_z = z_hi - z_lo + 1;
        // Rows in diagonal order: row (a, b) (a-th along y, b-th along z in
        // sweep order) only depends on (a - 1, b) and (a, b - 1), so the rows
        // with a + b = d are independent once diagonal d - 1 is done. Their
        // x recurrences, each a chain of dependent steps, run interleaved so
        // the processor overlaps them.
        for (int d = 0; d < rows_y + rows_z - 1; ++d) {
            Lane lanes[std::min(kBy, kBz)];  // a diagonal holds at most this many rows
            int nlanes = 0;
            for (int b = std::max(0, d - (rows_y - 1)); b <= std::min(d, rows_z - 1); ++b) {
                const int j = first_y + (d - b) * sy, k = first_z + b * sz;
                const float y = coord_[1][j], z = coord_[2][k];
                const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(g_.index(0, j, k));
                if (j != start_y)
                    offer_row(v_ + row, site_ + row, known_ + row, v_ + row - up_y, site_ + row - up_y, points_, xs, nx, y, z);
                if (k != start_z)
                    offer_row(v_ + row, site_ + row, known_ + row, v_ + row - up_z, site_ + row - up_z, points_, xs, nx, y, z);
                lanes[nlanes++] = Lane{row, y, z, 0, {}, 0};
            }
            along_x(lanes, nlanes, 1, 0, nx - 1);
            along_x(lanes, nlanes, -1, nx - 1, 0);
        }
    }

    // One row's recurrence along x: the point its previous vertex ended with.
    struct Lane {
        std::ptrdiff_t row;
        float y, z;
        std::int32_t prev_site;
        SurfacePoint prev;
        std::uint32_t prev_sign;
    };

    // The recurrence along x over rows, from `first` to `last` in steps sx:
    // each vertex is offered the point its predecessor ended with, kept in
    // the lane (the critical path is one distance and one comparison per
    // vertex, and the lanes' paths are independent).
    void along_x(Lane* lanes, int nlanes, int sx, int first, int last) {
        if (first == last) return;
        int i = first + sx;
        const float* xs = coord_[0].data();
        for (int l = 0; l < nlanes; ++l) {
            Lane& ln = lanes[l];
            const std::ptrdiff_t p = ln.row + i - sx;
            ln.prev_site = site_[p];
            ln.prev = points_[ln.prev_site];
            ln.prev_sign = bits(v_[p]) & kSign;
        }
        for (;; i += sx) {
            const float x = xs[i];
            for (int l = 0; l < nlanes; ++l) {
                Lane& ln = lanes[l];
                const std::ptrdiff_t t = ln.row + i;
                const float dx = x - ln.prev.x, dy = ln.y - ln.prev.y, dz = ln.z - ln.prev.z;
                const float d2 = dx * dx + dy * dy + dz * dz;
                const std::uint32_t vt = bits(v_[t]);
                const std::int32_t own_site = site_[t];
                const SurfacePoint own = points_[own_site];
                const bool take = (d2 < from_bits(vt & kMagnitude)) & (known_[t] == 0);
                const std::uint32_t now = take ? (bits(d2) | ln.prev_sign) : vt;
                v_[t] = from_bits(now);
                ln.prev_site = take ? ln.prev_site : own_site;
                site_[t] = ln.prev_site;
                ln.prev.x = take ? ln.prev.x : own.x;
                ln.prev.y = take ? ln.prev.y : own.y;
                ln.prev.z = take ? ln.prev.z : own.z;
                ln.prev_sign = now & kSign;
            }
            if (i == last) break;
        }
    }

    const Grid& g_;
    float* v_;
    const std::uint8_t* known_;
    std::int32_t* site_;
    const SurfacePoint* points_;
    std::vector<float> coord_[3];
    std::ptrdiff_t layer_ = 0;
    std::array<int, 2> bricks_;                        // along y, z
    std::vector<std::vector<std::array<int, 2>>> diagonals_;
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
    for (std::size_t i = 0; i < n; ++i)
        if (known[i] && (site[i] < 0 || static_cast<std::size_t>(site[i]) >= points.size()))
            throw RuntimeError(ErrorKind::Internal, "propagate_closest_points: a band vertex has no surface point");
    // The points with a sentinel last, infinitely far: the site of vertices
    // no point has reached yet (+inf, which every point beats).
    std::vector<SurfacePoint> sites(points.begin(), points.end());
    const std::int32_t none = static_cast<std::int32_t>(sites.size());
    sites.push_back({kInf, kInf, kInf});
    const std::size_t layer = static_cast<std::size_t>(grid.nx) * grid.ny;
    tbb::parallel_for(0, grid.nz, [&](int k) {
        for (std::size_t i = k * layer; i < (k + 1) * layer; ++i)
            if (!known[i]) {
                values[i] = kInf;
                site[i] = none;
            }
    });
    Sweeper sweeper(grid, values.data(), known.data(), site.data(), sites.data());
    sweeper.seed_next_to_band();
    for (int round = 0; round < std::max(options.rounds, 1); ++round) {
        sweeper.sweep(1, 1);
        sweeper.sweep(-1, -1);
        sweeper.sweep(-1, 1);
        sweeper.sweep(1, -1);
    }
    // Squared distances back to distances.
    tbb::parallel_for(0, grid.nz, [&](int k) {
        for (std::size_t i = k * layer; i < (k + 1) * layer; ++i)
            if (!known[i]) {
                values[i] = std::copysign(std::sqrt(std::fabs(values[i])), values[i]);
                if (site[i] == none) site[i] = -1;
            }
    });
}

}  // namespace strata
