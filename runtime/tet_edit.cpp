// In-place edits of a TetModel for the operators (CSG, fracture, FEM), each
// leaving neighbours and boundary triangles consistent.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

#include "runtime/errors.h"
#include "runtime/tet_cutting.h"
#include "runtime/tet_index.h"

namespace strata {
namespace {

// The local face of tet u equal to the face (a, b, c), or -1.
int matching_face(const Tet& u, int32_t a, int32_t b, int32_t c) {
    for (int i = 0; i < 4; ++i)
        if (u[i] != a && u[i] != b && u[i] != c) return i;
    return -1;
}

int32_t find_root(std::vector<int32_t>& parent, int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

}  // namespace

void TetModel::remove_tets(const std::vector<int32_t>& ids) {
    std::vector<uint8_t> gone(tets.size(), 0);
    for (int32_t t : ids)
        if (t >= 0 && t < num_tets()) gone[t] = 1;
    std::vector<int32_t> tmap(tets.size(), -1);
    int32_t n = 0;
    for (std::size_t t = 0; t < tets.size(); ++t)
        if (!gone[t]) tmap[t] = n++;
    bool params = tet_params.size() == tets.size();
    for (std::size_t t = 0; t < tets.size(); ++t) {
        if (gone[t]) continue;
        int32_t d = tmap[t];
        tets[d] = tets[t];
        tet_material[d] = tet_material[t];
        if (params) tet_params[d] = tet_params[t];
        for (int f = 0; f < 4; ++f) {
            int32_t o = neighbors[t][f];
            neighbors[d][f] = (o == kNoNeighbor) ? kNoNeighbor : tmap[o];
        }
    }
    tets.resize(n);
    tet_material.resize(n);
    neighbors.resize(n);
    if (params) tet_params.resize(n);
    // drop the vertices no tet uses any more
    std::vector<int32_t> vmap(positions.size(), -1);
    for (const Tet& t : tets)
        for (int32_t v : t) vmap[v] = 0;
    int32_t nv = 0;
    for (std::size_t v = 0; v < vmap.size(); ++v)
        if (vmap[v] == 0) {
            vmap[v] = nv;
            positions[nv] = positions[v];
            if (v < colors.size()) colors[nv] = colors[v];
            ++nv;
        }
    positions.resize(nv);
    colors.resize(nv);
    for (Tet& t : tets)
        for (int32_t& v : t) v = vmap[v];
    invalidate_index();
    rebuild_boundary();
}

int32_t TetModel::separate_along_faces(const std::vector<std::pair<int32_t, int>>& faces) {
    std::vector<uint8_t> cut(tets.size(), 0);  // bit f: face f is cut
    std::vector<int32_t> touched;
    for (auto [t, f] : faces) {
        if (t < 0 || t >= num_tets() || f < 0 || f > 3) continue;
        int32_t o = neighbors[t][f];
        if (o == kNoNeighbor) continue;
        const Tet& k = tets[t];
        int32_t a = k[kTetFaces[f][0]], b = k[kTetFaces[f][1]], c = k[kTetFaces[f][2]];
        int g = matching_face(tets[o], a, b, c);
        if (g < 0) throw RuntimeError(ErrorKind::Internal, "separate_along_faces: inconsistent neighbours");
        cut[t] |= static_cast<uint8_t>(1u << f);
        cut[o] |= static_cast<uint8_t>(1u << g);
        touched.insert(touched.end(), {a, b, c});
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    const Topology& topo = topology();
    const int32_t first_new = num_vertices();
    std::vector<int32_t> parent;
    for (int32_t v : touched) {
        // Fans of tets around v connected through uncut faces containing v.
        const int32_t* b = topo.begin(v);
        int32_t n = static_cast<int32_t>(topo.end(v) - b);
        parent.resize(n);
        std::iota(parent.begin(), parent.end(), 0);
        auto local = [&](int32_t t) { return static_cast<int32_t>(std::lower_bound(b, b + n, t) - b); };
        for (int32_t i = 0; i < n; ++i) {
            int32_t t = b[i];
            const Tet& k = tets[t];
            int vi = static_cast<int>(std::find(k.begin(), k.end(), v) - k.begin());
            for (int f = 0; f < 4; ++f) {
                if (f == vi || (cut[t] >> f & 1u)) continue;
                int32_t o = neighbors[t][f];
                if (o == kNoNeighbor) continue;
                int32_t j = local(o);
                if (j < n && b[j] == o) parent[find_root(parent, i)] = find_root(parent, j);
            }
        }
        // The fan holding the lowest tet keeps v; every other fan gets a copy.
        std::vector<int32_t> copy_of(n, -2);
        int32_t keep = find_root(parent, 0);
        for (int32_t i = 0; i < n; ++i) {
            int32_t r = find_root(parent, i);
            if (r == keep) continue;
            if (copy_of[r] == -2) {
                copy_of[r] = num_vertices();
                positions.push_back(positions[v]);
                colors.push_back(v < static_cast<int32_t>(colors.size()) ? colors[v] : Color3{0.8f, 0.8f, 0.8f});
            }
            for (int32_t& x : tets[b[i]])
                if (x == v) x = copy_of[r];
        }
    }
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (int f = 0; f < 4; ++f)
            if (cut[t] >> f & 1u) neighbors[t][f] = kNoNeighbor;
    invalidate_index();
    rebuild_boundary();
    return num_vertices() - first_new;
}

bool TetModel::move_vertex(int32_t v, const Vec3& p) {
    positions[v] = p;
    invalidate_geometry();
    const Topology& topo = topology();
    bool ok = true;
    for (const int32_t* it = topo.begin(v); it != topo.end(v); ++it) ok = ok && tet_volume(*it) > 0;
    return ok;
}

std::vector<int32_t> TetModel::cut_at_level(std::vector<double>& values, double level, double eps) {
    if (values.size() != positions.size())
        throw RuntimeError(ErrorKind::Internal, "cut_at_level: one value per vertex expected");
    const std::size_t chunk = 16384;
    std::vector<detail::TetChunk> chunks((tets.size() + chunk - 1) / chunk);
    for (std::size_t c = 0; c < chunks.size(); ++c) {
        std::size_t a = c * chunk, b = std::min(tets.size(), a + chunk);
        chunks[c].tets.assign(tets.begin() + a, tets.begin() + b);
        chunks[c].tag.resize(b - a);
        std::iota(chunks[c].tag.begin(), chunks[c].tag.end(), static_cast<int32_t>(a));
    }
    std::vector<int8_t> cls(values.size());
    for (std::size_t v = 0; v < values.size(); ++v)
        cls[v] = values[v] < level - eps ? -1 : (values[v] > level + eps ? 1 : 0);
    std::vector<uint64_t> keys = detail::collect_crossing_edges(chunks, cls.data());
    const int32_t first = num_vertices();
    positions.resize(first + keys.size());
    colors.resize(first + keys.size());
    values.resize(first + keys.size());
    for (std::size_t r = 0; r < keys.size(); ++r) {
        int32_t a = detail::key_lo(keys[r]), b = detail::key_hi(keys[r]);
        double t = (level - values[a]) / (values[b] - values[a]);
        t = (t >= 1e-4) ? std::min(t, 1.0 - 1e-4) : 1e-4;  // off the vertices, even for huge values
        positions[first + r] = positions[a] + (positions[b] - positions[a]) * t;
        for (int i = 0; i < 3; ++i)
            colors[first + r][i] = static_cast<float>(colors[a][i] + (colors[b][i] - colors[a][i]) * t);
        values[first + r] = level;
    }
    detail::cut_chunks(chunks, cls.data(), keys, first);
    std::vector<int32_t> parents;
    std::vector<Tet> out;
    for (auto& ch : chunks) {
        out.insert(out.end(), ch.tets.begin(), ch.tets.end());
        parents.insert(parents.end(), ch.tag.begin(), ch.tag.end());
    }
    tets = std::move(out);
    std::vector<MaterialId> mats(tets.size());
    for (std::size_t t = 0; t < tets.size(); ++t) mats[t] = tet_material[parents[t]];
    tet_material = std::move(mats);
    if (!tet_params.empty()) {
        std::vector<TetParams> ps(tets.size());
        for (std::size_t t = 0; t < tets.size(); ++t) ps[t] = tet_params[parents[t]];
        tet_params = std::move(ps);
    }
    rebuild_adjacency();
    return parents;
}

}  // namespace strata
