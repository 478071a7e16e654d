// Helpers for the tet model / mesher / export tests: analytic sampled
// scenes, and a conformity checker written independently of model_check
// (plain std::map, no shared code with the runtime).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "runtime/lattice_mesher.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_model.h"

namespace strata::test {

// Lattice options for tests: no progress bar on the test's stderr.
inline LatticeOptions quiet_lattice() {
    LatticeOptions o;
    o.progress = false;
    return o;
}

inline Substance mat(MaterialId m) {
    Substance s;
    s.material = m;
    return s;
}

// A cubic lattice over [-half, half]^3 with `cells` cells per axis.
inline Grid cube_grid(double half, int cells) {
    Grid g;
    g.h = 2 * half / cells;
    g.nx = g.ny = g.nz = cells + 1;
    g.origin = Vec3{-half, -half, -half};
    return g;
}

inline SampledVolume sample(const Grid& g, const std::string& name, const std::function<double(const Vec3&)>& f,
                            std::vector<LayerRange> ranges) {
    SampledVolume v;
    v.name = name;
    v.values.resize(g.size());
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) v.values[g.index(i, j, k)] = static_cast<float>(f(g.point(i, j, k)));
    v.ranges = std::move(ranges);
    return v;
}

inline std::function<double(const Vec3&)> sphere(Vec3 c, double r) {
    return [c, r](const Vec3& p) { return length(p - c) - r; };
}

inline MaterialTable table(std::vector<std::string> names) {
    MaterialTable t;
    int i = 0;
    for (auto& n : names) {
        Material m;
        m.name = n;
        m.color = Vec3{0.2 + 0.25 * (i % 4), 0.9 - 0.2 * (i % 3), 0.3 + 0.15 * (i % 5)};
        m.density = 1000 + 100 * i;
        m.youngs_modulus = 1e9 * (i + 1);
        m.poisson_ratio = 0.25 + 0.01 * i;
        m.toughness = 10.0 * (i + 1);
        m.shininess = 0.1 * i;
        t.add(m);
        ++i;
    }
    return t;
}

// Three nested spheres r = 1, 0.8, 0.5 as one volume with interior layers:
// material 0 in 0.8..1, 1 in 0.5..0.8, 2 inside 0.5.
inline SampledScene nested_layers(int cells) {
    SampledScene s;
    s.grid = cube_grid(1.1, cells);
    const double inf = INFINITY;
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 1.0),
                               {{-inf, -0.5, mat(2)}, {-0.5, -0.2, mat(1)}, {-0.2, 0.0, mat(0)}}));
    return s;
}

// The same as three volumes in precedence: r = 0.5 (2), 0.8 (1), 1 (0).
inline SampledScene nested_precedence(int cells) {
    SampledScene s;
    s.grid = cube_grid(1.1, cells);
    const double inf = INFINITY;
    s.volumes.push_back(sample(s.grid, "core", sphere({0, 0, 0}, 0.5), {{-inf, 0.0, mat(2)}}));
    s.volumes.push_back(sample(s.grid, "mantle", sphere({0, 0, 0}, 0.8), {{-inf, 0.0, mat(1)}}));
    s.volumes.push_back(sample(s.grid, "crust", sphere({0, 0, 0}, 1.0), {{-inf, 0.0, mat(0)}}));
    return s;
}

// A ball of radius 0.8 split by the procedural plane x = 0.137: material 0
// left of it, 1 right of it.
inline SampledScene ball_halved_by_plane(int cells) {
    SampledScene s;
    s.grid = cube_grid(1.0, cells);
    Substance proc;
    proc.procedural = [](const Vec3& p) { return p.x > 0.137 ? 1 : 0; };
    proc.procedural_name = "halves";
    s.volumes.push_back(sample(s.grid, "ball", sphere({0, 0, 0}, 0.8), {{-INFINITY, 0.0, proc}}));
    return s;
}

inline double ball_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

// The face of t opposite its vertex f, as sorted vertex ids (a key that
// matches the same face seen from either side).
inline std::array<int32_t, 3> sorted_face(const Tet& t, int f) {
    std::array<int32_t, 3> key;
    int n = 0;
    for (int i = 0; i < 4; ++i)
        if (i != f) key[n++] = t[i];
    std::sort(key.begin(), key.end());
    return key;
}

inline std::vector<double> material_volumes(const TetModel& m) {
    std::vector<double> v(m.materials.size(), 0.0);
    for (int32_t t = 0; t < m.num_tets(); ++t) v[m.tet_material[t]] += m.tet_volume(t);
    return v;
}

// nested_layers / nested_precedence models: the worst relative error of the
// three material volumes against the analytic shells ...
inline double nested_volume_error(const TetModel& m) {
    const double want[3] = {ball_volume(1) - ball_volume(0.8), ball_volume(0.8) - ball_volume(0.5), ball_volume(0.5)};
    auto v = material_volumes(m);
    double e = 0;
    for (int i = 0; i < 3; ++i) e = std::max(e, std::abs(v[i] - want[i]) / want[i]);
    return e;
}

// ... and the largest distance from an interface vertex to its sphere.
inline double nested_interface_distance(const TetModel& m) {
    double worst = 0;
    for (const InterfaceSurface& s : m.interface_surfaces()) {
        double r = s.b == kNoMaterial ? 1.0 : ((s.a == 2 || s.b == 2) ? 0.5 : 0.8);
        for (const Vec3& p : s.mesh.positions) worst = std::max(worst, std::abs(length(p) - r));
    }
    return worst;
}

// Independent conformity check. Returns "" if the tets form a proper mesh:
// positive volumes, each face in one or two tets (two: opposite
// orientation), boundary faces forming a closed 2-manifold (each edge in
// exactly two boundary triangles, traversed in opposite directions).
// Restrict to the tets with keep(t) true to check a sub-region.
inline std::string conformity_problems(const TetModel& m, const std::function<bool(int)>& keep = nullptr) {
    static const int F[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    std::map<std::array<int, 3>, std::vector<std::array<int, 3>>> faces;  // sorted -> oriented copies
    for (int t = 0; t < m.num_tets(); ++t) {
        if (keep && !keep(t)) continue;
        const auto& k = m.tets[t];
        Vec3 a = m.positions[k[0]], b = m.positions[k[1]], c = m.positions[k[2]], d = m.positions[k[3]];
        double vol = dot(cross(b - a, c - a), d - a);
        if (!(vol > 0)) return "tet " + std::to_string(t) + " has volume " + std::to_string(vol / 6);
        for (int f = 0; f < 4; ++f) {
            std::array<int, 3> o{k[F[f][0]], k[F[f][1]], k[F[f][2]]}, s = o;
            std::sort(s.begin(), s.end());
            faces[s].push_back(o);
        }
    }
    auto even = [](std::array<int, 3> o) {  // is o an even permutation of its sorted order
        int inv = (o[0] > o[1]) + (o[0] > o[2]) + (o[1] > o[2]);
        return inv % 2 == 0;
    };
    std::map<std::pair<int, int>, int> edges;  // directed boundary edges
    for (auto& [s, list] : faces) {
        if (list.size() > 2) return "a face is shared by " + std::to_string(list.size()) + " tets";
        if (list.size() == 2) {
            if (even(list[0]) == even(list[1])) return "a shared face has the same orientation in both tets";
            continue;
        }
        auto o = list[0];
        for (int e = 0; e < 3; ++e) edges[{o[e], o[(e + 1) % 3]}]++;
    }
    for (auto& [e, n] : edges) {
        if (n != 1) return "a boundary edge is traversed twice in the same direction";
        auto it = edges.find({e.second, e.first});
        if (it == edges.end() || it->second != 1) return "the boundary is not closed at an edge";
    }
    return "";
}

}  // namespace strata::test
