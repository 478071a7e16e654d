// Template body of detail::cut_tet (included by tet_cutting.h only).
#pragma once
#include <algorithm>
#include <cstdint>

#include "runtime/tet_model.h"

namespace strata::detail {

// kTetEdges and kEdgeOf (runtime/tet_model.h) number the edges.

// Barycentric coordinates (times two) of the local codes: 0..3 the parent's
// vertices, 4 + e the crossing on edge e, placed at the edge midpoint. The
// pieces' combinatorics are valid for any crossing position inside the
// edges, so their orientation is decided exactly on these integer
// coordinates instead of on rounded positions.
inline constexpr int kBary2[10][4] = {{2, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 2, 0}, {0, 0, 0, 2}, {1, 1, 0, 0},
                                      {1, 0, 1, 0}, {1, 0, 0, 1}, {0, 1, 1, 0}, {0, 1, 0, 1}, {0, 0, 1, 1}};

inline long det3i(long a, long b, long c, long d, long e, long f, long g, long h, long i) {
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
}

inline long bary_det(int c0, int c1, int c2, int c3) {
    const int* r[4] = {kBary2[c0], kBary2[c1], kBary2[c2], kBary2[c3]};
    long d = 0;
    for (int col = 0; col < 4; ++col) {
        int m[3], k = 0;
        for (int j = 0; j < 4; ++j)
            if (j != col) m[k++] = j;
        long minor = det3i(r[1][m[0]], r[1][m[1]], r[1][m[2]], r[2][m[0]], r[2][m[1]], r[2][m[2]], r[3][m[0]],
                           r[3][m[1]], r[3][m[2]]);
        d += (col % 2 == 0 ? 1 : -1) * r[0][col] * minor;
    }
    return d;
}

template <class Cross, class Emit>
void cut_tet(const Tet& t, const int8_t s[4], Cross&& cross, Emit&& emit) {
    int neg[4], pos[4], zer[4], nn = 0, np = 0, nz = 0;
    for (int i = 0; i < 4; ++i) {
        if (s[i] < 0) neg[nn++] = i;
        else if (s[i] > 0) pos[np++] = i;
        else zer[nz++] = i;
    }
    if (nn == 0 || np == 0) {
        emit(t);
        return;
    }
    int32_t gid[10];
    for (int i = 0; i < 4; ++i) gid[i] = t[i];
    for (int e = 0; e < 6; ++e) {
        int a = kTetEdges[e][0], b = kTetEdges[e][1];
        gid[4 + e] = (s[a] * s[b] < 0) ? cross(t[a], t[b]) : -1;
    }
    auto X = [](int i, int j) { return 4 + kEdgeOf[i][j]; };  // code of the crossing on edge ij
    auto out = [&](int c0, int c1, int c2, int c3) {
        long d = bary_det(c0, c1, c2, c3);
        if (d < 0) std::swap(c2, c3);
        emit(Tet{gid[c0], gid[c1], gid[c2], gid[c3]});
    };
    // Pyramid: apex over the quad q0 q1 q2 q3 (cyclic), split through the quad's smallest id.
    auto pyramid = [&](int apex, int q0, int q1, int q2, int q3) {
        int q[4] = {q0, q1, q2, q3}, k = 0;
        for (int i = 1; i < 4; ++i)
            if (gid[q[i]] < gid[q[k]]) k = i;
        out(apex, q[k], q[(k + 1) % 4], q[(k + 2) % 4]);
        out(apex, q[k], q[(k + 2) % 4], q[(k + 3) % 4]);
    };
    // Prism with triangles (a b c), (a2 b2 c2) and lateral edges a-a2, b-b2, c-c2.
    auto prism = [&](int a, int b, int c, int a2, int b2, int c2) {
        int p[6] = {a, b, c, a2, b2, c2}, m = 0;
        for (int i = 1; i < 6; ++i)
            if (gid[p[i]] < gid[p[m]]) m = i;
        if (m >= 3) {  // the smallest id is on the second triangle: swap the triangles
            std::swap(p[0], p[3]);
            std::swap(p[1], p[4]);
            std::swap(p[2], p[5]);
            m -= 3;
        }
        // rotate so the smallest id is p[0]
        int r[6];
        for (int i = 0; i < 3; ++i) {
            r[i] = p[(i + m) % 3];
            r[3 + i] = p[3 + (i + m) % 3];
        }
        // both quads at r0 are split through r0; the corner tet takes the far triangle
        out(r[0], r[3], r[4], r[5]);
        pyramid(r[0], r[1], r[2], r[5], r[4]);
    };

    if (nz == 0) {
        if (nn == 1 || np == 1) {  // one vertex alone: corner tet + prism
            int l = (nn == 1) ? neg[0] : pos[0];
            int o[3], k = 0;
            for (int i = 0; i < 4; ++i)
                if (i != l) o[k++] = i;
            out(l, X(l, o[0]), X(l, o[1]), X(l, o[2]));
            prism(o[0], o[1], o[2], X(l, o[0]), X(l, o[1]), X(l, o[2]));
        } else {  // two and two: two prisms sharing the cut quad
            int a = neg[0], b = neg[1], c = pos[0], d = pos[1];
            prism(a, X(a, c), X(a, d), b, X(b, c), X(b, d));
            prism(c, X(a, c), X(b, c), d, X(a, d), X(b, d));
        }
    } else if (nz == 1) {  // lone vertex, a vertex on the level, a pair: tet + pyramid
        int z = zer[0];
        int l = (nn == 1) ? neg[0] : pos[0];
        const int* pr = (nn == 1) ? pos : neg;
        int b = pr[0], c = pr[1];
        out(l, z, X(l, b), X(l, c));
        pyramid(z, b, c, X(l, c), X(l, b));
    } else {  // two vertices on the level: the tet is bisected at one edge
        int a = neg[0], b = pos[0], z1 = zer[0], z2 = zer[1];
        out(a, z1, z2, X(a, b));
        out(X(a, b), z1, z2, b);
    }
}

}  // namespace strata::detail
