// BCC background lattice (see bcc_lattice.h).
#include "runtime/bcc_lattice.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <utility>

#include "runtime/huge_pages.h"

namespace strata::detail {

int32_t number_bcc_centres(const std::vector<uint8_t>& kept, int32_t first, std::vector<int32_t>& centre) {
    reserve_huge(centre, kept.size());
    centre.assign(kept.size(), -1);
    int32_t n = 0;
    for (std::size_t c = 0; c < kept.size(); ++c)
        if (kept[c]) centre[c] = first + n++;
    return n;
}

int64_t bcc_orient(const BccPoint& a, const BccPoint& b, const BccPoint& c, const BccPoint& d) {
    int64_t u[3], v[3], w[3];
    for (int i = 0; i < 3; ++i) u[i] = b[i] - a[i], v[i] = c[i] - a[i], w[i] = d[i] - a[i];
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

void bcc_lattice_tets(int nx, int ny, int nz, const std::vector<int32_t>& centre, int rows,
                      std::vector<TetChunk>& chunks, std::pmr::memory_resource* memory) {
    const int cx = nx - 1, cy = ny - 1, cz = nz - 1;
    const int cn[3] = {cx, cy, cz};
    const int jblocks = (cy + rows - 1) / rows;
    chunks.clear();
    chunks.reserve(static_cast<std::size_t>(cz) * jblocks);
    for (std::size_t c = 0; c < static_cast<std::size_t>(cz) * jblocks; ++c)
        chunks.emplace_back(memory ? memory : std::pmr::get_default_resource());
    // Orientation is translation invariant: decide every tet's vertex order
    // once on the cell at the origin (the same exact integer tests).
    static const int off[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    bool swap_shared[3][4], swap_pyramid[3][2][2];
    for (int a = 0; a < 3; ++a)
        for (int s = 0; s < 2; ++s) {
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            BccPoint pq[4];
            for (int m = 0; m < 4; ++m) {
                int p[3];
                p[a] = s;
                p[b] = off[m][0];
                p[c] = off[m][1];
                pq[m] = BccPoint{2 * p[0], 2 * p[1], 2 * p[2]};
            }
            const BccPoint pc{1, 1, 1};
            BccPoint pn = pc;
            pn[a] += s ? 2 : -2;
            if (s == 1)
                for (int m = 0; m < 4; ++m) swap_shared[a][m] = bcc_orient(pc, pn, pq[m], pq[(m + 1) % 4]) < 0;
            swap_pyramid[a][s][0] = bcc_orient(pc, pq[0], pq[1], pq[2]) < 0;
            swap_pyramid[a][s][1] = bcc_orient(pc, pq[0], pq[2], pq[3]) < 0;
        }
    auto cell_id = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * cy + j) * cx + i; };
    auto point_id = [&](const int* q) { return static_cast<int32_t>((static_cast<std::size_t>(q[2]) * ny + q[1]) * nx + q[0]); };
    tbb::parallel_for(0, static_cast<int>(chunks.size()), [&](int ci) {
        const int k = ci / jblocks, j0 = (ci % jblocks) * rows, j1 = std::min(cy, j0 + rows);
        TetChunk& ch = chunks[ci];
        std::size_t kept = 0;
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < cx; ++i) kept += centre[cell_id(i, j, k)] >= 0;
        // 12 tets per cell, and room for the pieces of later cuts
        ch.tets.reserve(12 * kept + 3 * kept);
        ch.tag.reserve(12 * kept + 3 * kept);
        auto add = [&](int32_t a, int32_t b, int32_t c, int32_t d, bool swap) {
            if (swap) std::swap(c, d);
            ch.tets.push_back(Tet{a, b, c, d});
            ch.tag.push_back(-1);
        };
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < cx; ++i) {
                const int32_t C = centre[cell_id(i, j, k)];
                if (C < 0) continue;
                const int at[3] = {i, j, k};
                for (int a = 0; a < 3; ++a)
                    for (int s = 0; s < 2; ++s) {
                        int nb[3] = {i, j, k};
                        nb[a] += s ? 1 : -1;
                        const bool inside = nb[a] >= 0 && nb[a] < cn[a];
                        const int32_t N = inside ? centre[cell_id(nb[0], nb[1], nb[2])] : -1;
                        // a shared face is made by its lower cell
                        if (N >= 0 && s == 0) continue;
                        // the face's corners, cyclic in the plane of axes b, c
                        const int b = (a + 1) % 3, c = (a + 2) % 3;
                        int32_t q[4];
                        for (int m = 0; m < 4; ++m) {
                            int p[3];
                            p[a] = at[a] + s;
                            p[b] = at[b] + off[m][0];
                            p[c] = at[c] + off[m][1];
                            q[m] = point_id(p);
                        }
                        if (N >= 0) {
                            for (int m = 0; m < 4; ++m) add(C, N, q[m], q[(m + 1) % 4], swap_shared[a][m]);
                        } else {
                            // pyramid over the face, split through its lowest corner q[0]
                            add(C, q[0], q[1], q[2], swap_pyramid[a][s][0]);
                            add(C, q[0], q[2], q[3], swap_pyramid[a][s][1]);
                        }
                    }
            }
    });
}

}  // namespace strata::detail
