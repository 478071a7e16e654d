// BCC cells in the adaptive lattice's fine band (see adaptive_bcc_band.h).
#include "runtime/adaptive_bcc_band.h"

#include "runtime/bcc_lattice.h"

#include <algorithm>
#include <cstdint>
#include <utility>

namespace strata::detail {
std::vector<std::array<int, 3>> make_bcc_band(int nx, int ny, int nz, std::vector<Tet>& tets,
                                              const std::function<bool(int, int, int)>& wants, int32_t first) {
    std::vector<std::array<int, 3>> out;
    if (nx < 2 || ny < 2 || nz < 2) return out;
    const int cn[3] = {nx - 1, ny - 1, nz - 1};
    const std::size_t ncells = static_cast<std::size_t>(cn[0]) * cn[1] * cn[2];
    auto cell_id = [&](int i, int j, int k) { return (static_cast<std::size_t>(k) * cn[1] + j) * cn[0] + i; };
    auto coords = [&](int32_t v) {
        std::size_t x = static_cast<std::size_t>(v);
        return std::array<int, 3>{static_cast<int>(x % nx), static_cast<int>((x / nx) % ny), static_cast<int>(x / (static_cast<std::size_t>(nx) * ny))};
    };
    auto point_id = [&](int i, int j, int k) { return static_cast<int32_t>((static_cast<std::size_t>(k) * ny + j) * nx + i); };

    // Per cell: its Kuhn (one-cell) tets.
    std::vector<uint8_t> finest(ncells, 0);
    std::vector<int64_t> cell_of(tets.size(), -1);
    for (std::size_t t = 0; t < tets.size(); ++t) {
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) lo[a] = INT32_MAX, hi[a] = -1;
        for (int32_t v : tets[t]) {
            auto x = coords(v);
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
        }
        if (hi[0] - lo[0] == 1 && hi[1] - lo[1] == 1 && hi[2] - lo[2] == 1) {
            const std::size_t c = cell_id(lo[0], lo[1], lo[2]);
            cell_of[t] = static_cast<int64_t>(c);
            ++finest[c];
        }
    }
    std::vector<int32_t> slot(ncells, -1);
    for (int k = 0; k < cn[2]; ++k)
        for (int j = 0; j < cn[1]; ++j)
            for (int i = 0; i < cn[0]; ++i) {
                const std::size_t c = cell_id(i, j, k);
                if (finest[c] != 6 || !wants(i, j, k)) continue;
                slot[c] = static_cast<int32_t>(out.size());
                out.push_back({i, j, k});
            }
    if (out.empty()) return out;

    // The Kuhn tets of the BCC cells leave the list (kept for their faces).
    std::vector<std::array<Tet, 6>> kuhn(out.size());
    std::vector<uint8_t> nk(out.size(), 0);
    std::size_t w = 0;
    for (std::size_t t = 0; t < tets.size(); ++t) {
        if (cell_of[t] >= 0 && slot[cell_of[t]] >= 0) {
            const int32_t s = slot[cell_of[t]];
            kuhn[s][nk[s]++] = tets[t];
            continue;
        }
        tets[w++] = tets[t];
    }
    tets.resize(w);
    tets.reserve(w + 12 * out.size());

    auto point = [&](int32_t v) -> BccPoint {
        if (v >= first) {
            const auto& c = out[static_cast<std::size_t>(v - first)];
            return {2 * c[0] + 1, 2 * c[1] + 1, 2 * c[2] + 1};
        }
        auto x = coords(v);
        return {2 * x[0], 2 * x[1], 2 * x[2]};
    };
    auto add = [&](int32_t a, int32_t b, int32_t c, int32_t d) {
        if (bcc_orient(point(a), point(b), point(c), point(d)) < 0) std::swap(c, d);
        tets.push_back(Tet{a, b, c, d});
    };
    static const int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    for (std::size_t r = 0; r < out.size(); ++r) {
        const auto& c = out[r];
        const int32_t C = first + static_cast<int32_t>(r);
        for (int a = 0; a < 3; ++a)
            for (int s = 0; s < 2; ++s) {
                int nb[3] = {c[0], c[1], c[2]};
                nb[a] += s ? 1 : -1;
                const bool inside = nb[a] >= 0 && nb[a] < cn[a];
                const int32_t other = inside ? slot[cell_id(nb[0], nb[1], nb[2])] : -1;
                if (other >= 0) {
                    if (!s) continue;  // the lower cell makes the shared face's tets
                    // the face's four edges: corners with x_a = c_a + 1
                    const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
                    auto corner = [&](int u, int v) {
                        int q[3];
                        q[a] = c[a] + 1, q[b1] = c[b1] + u, q[b2] = c[b2] + v;
                        return point_id(q[0], q[1], q[2]);
                    };
                    const int32_t D = first + other;
                    add(C, D, corner(0, 0), corner(1, 0));
                    add(C, D, corner(1, 0), corner(1, 1));
                    add(C, D, corner(1, 1), corner(0, 1));
                    add(C, D, corner(0, 1), corner(0, 0));
                } else {
                    // the two triangles the cell's Kuhn tets have on this face
                    const int plane = c[a] + s;
                    for (int q = 0; q < 6; ++q)
                        for (const auto& f : kFace) {
                            const int32_t x = kuhn[r][q][f[0]], y = kuhn[r][q][f[1]], z = kuhn[r][q][f[2]];
                            if (coords(x)[a] == plane && coords(y)[a] == plane && coords(z)[a] == plane) add(C, x, y, z);
                        }
                }
            }
    }
    return out;
}

}  // namespace strata::detail
