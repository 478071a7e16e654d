// TetModel basics: copies, measures, adjacency, boundary triangles and their
// render data, default colours.
#include "runtime/tet_model.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include <cmath>

#include "runtime/huge_pages.h"
#include "runtime/tet_index.h"

namespace strata {

TetModel::TetModel(const TetModel& o)
    : positions(o.positions),
      colors(o.colors),
      tets(o.tets),
      neighbors(o.neighbors),
      tet_material(o.tet_material),
      tet_params(o.tet_params),
      boundary(o.boundary),
      materials(o.materials),
      lattice_spacing(o.lattice_spacing) {}

TetModel& TetModel::operator=(const TetModel& o) {
    if (this == &o) return *this;
    TetModel copy(o);
    *this = std::move(copy);
    return *this;
}

double SurfaceMesh::area() const {
    double a = 0;
    for (const auto& t : triangles)
        a += 0.5 * length(cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]));
    return a;
}

double TetModel::tet_volume(int32_t t) const {
    const Tet& k = tets[t];
    return signed_volume(positions[k[0]], positions[k[1]], positions[k[2]], positions[k[3]]);
}

Vec3 TetModel::tet_centroid(int32_t t) const {
    const Tet& k = tets[t];
    return (positions[k[0]] + positions[k[1]] + positions[k[2]] + positions[k[3]]) * 0.25;
}

Box TetModel::bounds() const {
    Box b;
    for (const Vec3& p : positions) b.extend(p);
    return b;
}

void TetModel::rebuild_adjacency(bool render_data) {
    // Each face is matched at its smallest vertex: that vertex gathers the
    // faces it owns from its incident tets and pairs those with the same
    // other two vertices. Every face slot is written by exactly
    // one vertex, so this is parallel and deterministic.
    invalidate_index();
    const Topology& topo = topology();
    reserve_huge(neighbors, tets.size());
    neighbors.assign(tets.size(), {kNoNeighbor, kNoNeighbor, kNoNeighbor, kNoNeighbor});
    struct Owned {
        uint64_t key;  // the other two vertices
        int32_t tet;
        int32_t face;
    };
    tbb::parallel_for(tbb::blocked_range<int32_t>(0, num_vertices(), 2048), [&](const tbb::blocked_range<int32_t>& r) {
        std::vector<Owned> owned;
        std::vector<int32_t> table;
        owned.reserve(64);
        for (int32_t v = r.begin(); v != r.end(); ++v) {
            owned.clear();
            for (const int32_t* it = topo.begin(v); it != topo.end(v); ++it) {
                const Tet& t = tets[*it];
                // Face f (opposite vertex f) is v's if it contains v and no
                // smaller vertex: with no vertex of t below v, the three
                // faces through v; with one, the face opposite it; else none.
                int p = 0, below = -1, nbelow = 0;
                for (int i = 0; i < 4; ++i) {
                    if (t[i] == v) p = i;
                    else if (t[i] < v) below = i, ++nbelow;
                }
                if (nbelow > 1) continue;
                for (int f = 0; f < 4; ++f) {
                    if (f == p || (nbelow == 1 && f != below)) continue;
                    int32_t o[2], k = 0;
                    for (int i = 0; i < 4; ++i)
                        if (i != f && i != p) o[k++] = t[i];
                    int32_t u = std::min(o[0], o[1]), w = std::max(o[0], o[1]);
                    owned.push_back({(static_cast<uint64_t>(static_cast<uint32_t>(u)) << 32) | static_cast<uint32_t>(w), *it, f});
                }
            }
            // Pair equal keys by a small open-addressing table: the first
            // two of a key in the order above (ascending tet, then face) are
            // matched, as a stable sort by key would pair them, at a probe
            // or two each (the insertion sort this replaces was half of
            // the whole pass). A slot holds an entry's index, plus n once
            // its key is paired.
            const int32_t n = static_cast<int32_t>(owned.size());
            int bits = 4;
            while ((1 << bits) < 2 * n) ++bits;
            table.assign(std::size_t(1) << bits, -1);
            const std::size_t mask = table.size() - 1;
            for (int32_t i = 0; i < n; ++i) {
                const uint64_t key = owned[i].key;
                std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits));
                while (table[h] >= 0 && owned[table[h] >= n ? table[h] - n : table[h]].key != key) h = (h + 1) & mask;
                const int32_t j = table[h];
                if (j < 0) {
                    table[h] = i;
                } else if (j < n) {  // a face in more than two tets stays unmatched beyond the first pair
                    neighbors[owned[j].tet][owned[j].face] = owned[i].tet;
                    neighbors[owned[i].tet][owned[i].face] = owned[j].tet;
                    table[h] = j + n;
                }
            }
        }
    });
    rebuild_boundary(render_data);
}

void TetModel::rebuild_boundary(bool render_data) {
    // blocks counted in parallel, filled in order: same list for any thread count
    const std::size_t block = 16384, nb = (tets.size() + block - 1) / block;
    std::vector<std::size_t> start(nb + 1, 0);
    tbb::parallel_for(std::size_t(0), nb, [&](std::size_t b) {
        std::size_t n = 0;
        for (std::size_t t = b * block; t < std::min(tets.size(), (b + 1) * block); ++t)
            for (int f = 0; f < 4; ++f) n += neighbors[t][f] == kNoNeighbor;
        start[b + 1] = n;
    });
    for (std::size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
    reserve_huge(boundary, start[nb]);
    boundary.assign(start[nb], BoundaryTriangle{});
    tbb::parallel_for(std::size_t(0), nb, [&](std::size_t b) {
        std::size_t o = start[b];
        for (std::size_t t = b * block; t < std::min(tets.size(), (b + 1) * block); ++t)
            for (int f = 0; f < 4; ++f)
                if (neighbors[t][f] == kNoNeighbor) {
                    BoundaryTriangle& bt = boundary[o++];
                    bt.tet = static_cast<int32_t>(t);
                    bt.face = f;
                    for (int k = 0; k < 3; ++k) bt.v[k] = tets[t][kTetFaces[f][k]];
                }
    });
    if (render_data) update_render_data();
    invalidate_geometry();
}

void TetModel::update_render_data() {
    // Angle-weighted vertex normals; a corner whose face turns more than 60
    // degrees away from the vertex normal keeps the face normal (creases).
    std::vector<Vec3> vn, fn;
    reserve_huge(vn, positions.size());
    vn.assign(positions.size(), Vec3{0, 0, 0});
    reserve_huge(fn, boundary.size());
    fn.resize(boundary.size());
    // Face normals and corner angles in parallel; the sums into the vertex
    // normals in boundary order (the same sums for any thread count).
    std::vector<double> angle(3 * boundary.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, boundary.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const auto& b = boundary[i];
            Vec3 p[3] = {positions[b.v[0]], positions[b.v[1]], positions[b.v[2]]};
            fn[i] = normalize(cross(p[1] - p[0], p[2] - p[0]));
            for (int k = 0; k < 3; ++k) {
                Vec3 e1 = normalize(p[(k + 1) % 3] - p[k]), e2 = normalize(p[(k + 2) % 3] - p[k]);
                angle[3 * i + k] = std::acos(std::clamp(dot(e1, e2), -1.0, 1.0));
            }
        }
    });
    for (std::size_t i = 0; i < boundary.size(); ++i)
        for (int k = 0; k < 3; ++k) vn[boundary[i].v[k]] += fn[i] * angle[3 * i + k];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vn.size(), 16384), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t v = r.begin(); v != r.end(); ++v) vn[v] = normalize(vn[v]);
    });
    Box bb = bounds();
    double scale = bb.empty() ? 1.0 : 1.0 / std::max({bb.size().x, bb.size().y, bb.size().z, 1e-300});
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, boundary.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        auto& b = boundary[i];
        int axis = 0;
        Vec3 a{std::abs(fn[i].x), std::abs(fn[i].y), std::abs(fn[i].z)};
        if (a.y > a.x && a.y >= a.z) axis = 1;
        else if (a.z > a.x && a.z > a.y) axis = 2;
        for (int k = 0; k < 3; ++k) {
            Vec3 n = vn[b.v[k]];
            if (dot(n, fn[i]) < 0.5) n = fn[i];
            b.normal[k] = {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)};
            Vec3 q = (positions[b.v[k]] - bb.lo) * scale;
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            b.uv[k] = {static_cast<float>(q[u]), static_cast<float>(q[v])};
        }
      }
    });
}

void TetModel::set_default_colors() {
    const Topology& topo = topology();
    reserve_huge(colors, positions.size());
    colors.resize(positions.size());
    tbb::parallel_for(int32_t(0), num_vertices(), [&](int32_t v) {
        Vec3 sum{0, 0, 0};
        int n = 0;
        for (const int32_t* it = topo.begin(v); it != topo.end(v); ++it, ++n) {
            MaterialId m = tet_material[*it];
            sum += (m >= 0 && m < materials.size()) ? materials[m].color : Vec3{0.8, 0.8, 0.8};
        }
        Vec3 c = n ? sum / n : Vec3{0.8, 0.8, 0.8};
        colors[v] = {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)};
    });
}

void TetModel::ensure_tet_params() {
    if (tet_params.size() == tets.size()) return;
    tet_params.resize(tets.size());
    for (std::size_t t = 0; t < tets.size(); ++t) {
        MaterialId m = tet_material[t];
        if (m < 0 || m >= materials.size()) continue;
        const Material& mat = materials[m];
        tet_params[t] = {static_cast<float>(mat.density), static_cast<float>(mat.youngs_modulus),
                         static_cast<float>(mat.poisson_ratio), static_cast<float>(mat.toughness)};
    }
}

void TetModel::blend_tet_params(int32_t t, const Material& m, double w) {
    ensure_tet_params();
    TetParams& p = tet_params[t];
    auto mix = [w](float& a, double b) { a = static_cast<float>((1 - w) * a + w * b); };
    mix(p.density, m.density);
    mix(p.youngs_modulus, m.youngs_modulus);
    mix(p.poisson_ratio, m.poisson_ratio);
    mix(p.toughness, m.toughness);
}

void TetModel::blend_vertex_color(int32_t v, const Vec3& c, double w) {
    Color3& k = colors[v];
    for (int i = 0; i < 3; ++i) k[i] = static_cast<float>((1 - w) * k[i] + w * c[i]);
}

}  // namespace strata
