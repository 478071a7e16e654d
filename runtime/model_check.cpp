#include "runtime/model_check.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace strata {
namespace {

struct FaceRec {
    int32_t v[3];  // sorted
    int32_t tet;
    int8_t face;
    int8_t parity;  // orientation of the outward face relative to the sorted order
    bool operator<(const FaceRec& o) const {
        if (v[0] != o.v[0]) return v[0] < o.v[0];
        if (v[1] != o.v[1]) return v[1] < o.v[1];
        if (v[2] != o.v[2]) return v[2] < o.v[2];
        return tet != o.tet ? tet < o.tet : face < o.face;
    }
    bool same(const FaceRec& o) const { return v[0] == o.v[0] && v[1] == o.v[1] && v[2] == o.v[2]; }
};

FaceRec make_face(const Tet& t, int32_t ti, int f) {
    int32_t a = t[kTetFaces[f][0]], b = t[kTetFaces[f][1]], c = t[kTetFaces[f][2]];
    FaceRec r;
    r.tet = ti;
    r.face = static_cast<int8_t>(f);
    // rotate the smallest first (keeps the cyclic order), then compare the rest
    while (a > b || a > c) {
        int32_t x = a;
        a = b, b = c, c = x;
    }
    r.parity = b < c ? 0 : 1;
    r.v[0] = a, r.v[1] = std::min(b, c), r.v[2] = std::max(b, c);
    return r;
}

}  // namespace

std::string ModelCheck::summary() const {
    if (conforming()) return "conforming";
    std::ostringstream s;
    const char* sep = "";
    auto item = [&](std::size_t n, const char* what) {
        if (n) s << sep << n << ' ' << what, sep = ", ";
    };
    item(bad_vertex_refs, "tets with bad vertex indices");
    item(nonpositive_tets, "non-positive tets");
    item(overshared_faces, "faces in more than two tets");
    item(misoriented_faces, "faces with inconsistent orientation");
    item(neighbor_errors, "wrong neighbour entries");
    item(boundary_list_errors, "boundary list mismatches");
    item(nonmanifold_edges, "non-manifold boundary edges");
    return s.str();
}

ModelCheck check_model(const TetModel& m) {
    ModelCheck r;
    const int32_t nt = m.num_tets(), nv = m.num_vertices();
    for (int32_t t = 0; t < nt; ++t) {
        const Tet& k = m.tets[t];
        bool bad = false;
        for (int i = 0; i < 4; ++i) {
            if (k[i] < 0 || k[i] >= nv) bad = true;
            for (int j = 0; j < i; ++j)
                if (k[i] == k[j]) bad = true;
        }
        if (bad) ++r.bad_vertex_refs;
    }
    if (r.bad_vertex_refs) return r;
    r.nonpositive_tets = tbb::parallel_reduce(
        tbb::blocked_range<int32_t>(0, nt), std::size_t(0),
        [&](const tbb::blocked_range<int32_t>& rg, std::size_t acc) {
            for (int32_t t = rg.begin(); t != rg.end(); ++t)
                if (!(m.tet_volume(t) > 0)) ++acc;
            return acc;
        },
        std::plus<>());
    std::vector<FaceRec> faces(static_cast<std::size_t>(nt) * 4);
    tbb::parallel_for(int32_t(0), nt, [&](int32_t t) {
        for (int f = 0; f < 4; ++f) faces[static_cast<std::size_t>(t) * 4 + f] = make_face(m.tets[t], t, f);
    });
    tbb::parallel_sort(faces.begin(), faces.end());
    bool have_nb = m.neighbors.size() == m.tets.size();
    std::vector<std::pair<int32_t, int>> boundary;  // (tet, face) sorted
    for (std::size_t i = 0; i < faces.size();) {
        std::size_t j = i + 1;
        while (j < faces.size() && faces[j].same(faces[i])) ++j;
        std::size_t n = j - i;
        if (n == 1) {
            boundary.emplace_back(faces[i].tet, faces[i].face);
            if (have_nb && m.neighbors[faces[i].tet][faces[i].face] != kNoNeighbor) ++r.neighbor_errors;
        } else if (n == 2) {
            const FaceRec &a = faces[i], &b = faces[i + 1];
            if (a.parity == b.parity) ++r.misoriented_faces;
            if (have_nb && m.neighbors[a.tet][a.face] == kNoNeighbor && m.neighbors[b.tet][b.face] == kNoNeighbor) {
                // a crack (separate_along_faces where the vertices stay shared): boundary on both sides
                ++r.crack_faces;
                boundary.emplace_back(a.tet, a.face);
                boundary.emplace_back(b.tet, b.face);
            } else if (have_nb && (m.neighbors[a.tet][a.face] != b.tet || m.neighbors[b.tet][b.face] != a.tet)) {
                ++r.neighbor_errors;
            }
        } else {
            ++r.overshared_faces;
        }
        i = j;
    }
    if (!have_nb) r.neighbor_errors += m.tets.size();
    r.boundary_faces = boundary.size();
    std::sort(boundary.begin(), boundary.end());
    std::vector<std::pair<int32_t, int>> listed;
    for (const auto& b : m.boundary) listed.emplace_back(b.tet, b.face);
    std::sort(listed.begin(), listed.end());
    if (listed != boundary) {
        std::vector<std::pair<int32_t, int>> diff;
        std::set_symmetric_difference(listed.begin(), listed.end(), boundary.begin(), boundary.end(),
                                      std::back_inserter(diff));
        r.boundary_list_errors = std::max<std::size_t>(1, diff.size());
    }
    // closed 2-manifold: each directed boundary edge matched by its reverse exactly once
    std::vector<std::pair<uint64_t, int>> edges;  // (undirected key, +1/-1 direction)
    edges.reserve(boundary.size() * 3);
    for (auto [t, f] : boundary) {
        const Tet& k = m.tets[t];
        for (int e = 0; e < 3; ++e) {
            uint32_t a = static_cast<uint32_t>(k[kTetFaces[f][e]]), b = static_cast<uint32_t>(k[kTetFaces[f][(e + 1) % 3]]);
            edges.emplace_back(a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a), a < b ? 1 : -1);
        }
    }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i + 1;
        while (j < edges.size() && edges[j].first == edges[i].first) ++j;
        if (j - i != 2 || edges[i].second == edges[i + 1].second) ++r.nonmanifold_edges;
        i = j;
    }
    return r;
}

void tet_dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double out[6]) {
    const Vec3 p[4] = {a, b, c, d};
    Vec3 n[4];  // outward face normals, face i opposite vertex i
    for (int f = 0; f < 4; ++f) {
        const Vec3 &x = p[kTetFaces[f][0]], &y = p[kTetFaces[f][1]], &z = p[kTetFaces[f][2]];
        n[f] = normalize(cross(y - x, z - x));
    }
    // edge (i, j) lies on the faces opposite the other two vertices k, l
    const int e[6][2] = {{2, 3}, {1, 3}, {1, 2}, {0, 3}, {0, 2}, {0, 1}};  // (k, l) for edges 01,02,03,12,13,23
    for (int i = 0; i < 6; ++i) out[i] = M_PI - std::acos(std::clamp(dot(n[e[i][0]], n[e[i][1]]), -1.0, 1.0));
}

double tet_radius_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    double v = std::abs(signed_volume(a, b, c, d));
    double area = 0.5 * (length(cross(b - a, c - a)) + length(cross(b - a, d - a)) + length(cross(c - a, d - a)) +
                         length(cross(c - b, d - b)));
    if (v <= 0 || area <= 0) return 0;
    double rin = 3.0 * v / area;
    Vec3 B = b - a, C = c - a, D = d - a;
    double den = 2.0 * dot(B, cross(C, D));
    Vec3 cc = (cross(C, D) * dot(B, B) + cross(D, B) * dot(C, C) + cross(B, C) * dot(D, D)) / den;
    double rc = length(cc);
    return rc > 0 ? std::clamp(3.0 * rin / rc, 0.0, 1.0) : 0;
}

QualityStats measure_quality(const TetModel& m) {
    struct Acc {
        double dmin = INFINITY, dmax = -INFINITY, rmin = INFINITY, rsum = 0, vmin = INFINITY, vmax = -INFINITY;
        std::array<std::size_t, 10> hist{};
    };
    const int32_t nt = m.num_tets();
    // Fixed blocks summed in order, so the mean is the same for any thread count.
    const int32_t block = 8192;
    const int32_t nblocks = (nt + block - 1) / block;
    std::vector<Acc> parts(nblocks);
    tbb::parallel_for(int32_t(0), nblocks, [&](int32_t bi) {
        Acc& a = parts[bi];
        for (int32_t t = bi * block; t < std::min(nt, (bi + 1) * block); ++t) {
            const Tet& k = m.tets[t];
            const Vec3 &p0 = m.positions[k[0]], &p1 = m.positions[k[1]], &p2 = m.positions[k[2]], &p3 = m.positions[k[3]];
            double ang[6];
            tet_dihedral_angles(p0, p1, p2, p3, ang);
            for (double x : ang) a.dmin = std::min(a.dmin, x), a.dmax = std::max(a.dmax, x);
            double rr = tet_radius_ratio(p0, p1, p2, p3);
            a.rmin = std::min(a.rmin, rr);
            a.rsum += rr;
            a.hist[std::min(9, static_cast<int>(rr * 10))]++;
            double v = signed_volume(p0, p1, p2, p3);
            a.vmin = std::min(a.vmin, v), a.vmax = std::max(a.vmax, v);
        }
    });
    Acc tot;
    for (const Acc& a : parts) {
        tot.dmin = std::min(tot.dmin, a.dmin), tot.dmax = std::max(tot.dmax, a.dmax);
        tot.rmin = std::min(tot.rmin, a.rmin), tot.rsum += a.rsum;
        tot.vmin = std::min(tot.vmin, a.vmin), tot.vmax = std::max(tot.vmax, a.vmax);
        for (int i = 0; i < 10; ++i) tot.hist[i] += a.hist[i];
    }
    QualityStats q;
    if (nt == 0) return q;
    q.min_dihedral_deg = tot.dmin * 180.0 / M_PI;
    q.max_dihedral_deg = tot.dmax * 180.0 / M_PI;
    q.min_radius_ratio = tot.rmin;
    q.mean_radius_ratio = tot.rsum / nt;
    q.radius_ratio_histogram = tot.hist;
    q.min_volume = tot.vmin;
    q.max_volume = tot.vmax;
    return q;
}

}  // namespace strata
