// CGAL Mesh_3 on a labelled function domain, every interface seeded, then
// sliver perturbation and exudation; the result converted to a TetModel so
// the benchmarks measure it with the same functions as Strata's meshers.
//
// Include from exactly one bench translation unit, after defining
// CGAL_LINKED_WITH_TBB and CGAL_CONCURRENT_MESH_3 (Parallel_tag) and
// providing scalable_malloc/scalable_free (see bench_quality.cpp).
//
// Seeding: CGAL 5.5's Labeled_mesh_domain_3 finds its initial points by
// shooting random segments from the centre of the bounding sphere, which can
// miss small, thin or inner interface components; the refinement then never
// discovers them. Here every edge of a seeding lattice whose two ends carry
// different labels is bisected on the label function itself, so each point
// lies on the domain's own interface (to the bisection tolerance) with the
// surface patch of the two labels it separates; the points are thinned per
// patch to a spacing and inserted as dimension-2 vertices, the pattern of
// CGAL's initialize_triangulation_from_labeled_image. Every interface
// component the lattice resolves gets at least one seed.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/refine_mesh_3.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "runtime/errors.h"
#include "runtime/grid.h"
#include "runtime/tet_model.h"

namespace strata::bench {

struct CgalMeshOptions {
    double size = 0.1;                    // facet_size and cell_size
    double facet_distance_ratio = 1.0 / 20;  // facet_distance = size * ratio
    double facet_angle_deg = 25;
    double cell_radius_edge_ratio = 3;
    double seed_spacing = 0;              // 0: 2 * size
    double relative_error_bound = 1e-6;   // the domain's bisection tolerance (of the bbox diagonal)
};

struct CgalMeshStats {
    std::size_t seeds = 0;                // inserted initial points
    std::size_t patches_seeded = 0;       // distinct label pairs among them
    std::size_t complex_facets = 0;       // c3t3.number_of_facets_in_complex()
    std::size_t model_interface_triangles = 0;  // faces between different labels in the converted model
    std::size_t complex_facets_same_label = 0;  // facets in the complex with one label on both sides
    // (none of those and equal counts: the model's interfaces are exactly CGAL's surface facets)
    std::size_t cells_outside_table = 0;  // cells in the complex whose label names no material (dropped)
    double seed_seconds = 0, refine_seconds = 0;  // refine includes perturb + exude
};

// label(p): 0 outside, material + 1 inside. `bounds` is the domain's
// bounding box (label must be defined on it); `seed_grid` the lattice whose
// edges are scanned for seeds. Returns the tets of the complex as a model
// with `materials` as its table, adjacency and colours rebuilt.
inline TetModel cgal_mesh_labeled(const std::function<int(const Vec3&)>& label, const Box& bounds,
                                  const Grid& seed_grid, const MaterialTable& materials,
                                  const CgalMeshOptions& opt, CgalMeshStats* stats = nullptr) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    using Domain = CGAL::Labeled_mesh_domain_3<K>;
    using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Parallel_tag>::type;
    using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
    using Criteria = CGAL::Mesh_criteria_3<Tr>;
    namespace params = CGAL::parameters;
    CgalMeshStats st;
    auto t0 = std::chrono::steady_clock::now();

    std::function<int(const K::Point_3&)> fn = [&label](const K::Point_3& p) {
        return label(Vec3{p.x(), p.y(), p.z()});
    };
    Domain domain(fn, CGAL::Bbox_3(bounds.lo.x, bounds.lo.y, bounds.lo.z, bounds.hi.x, bounds.hi.y, bounds.hi.z),
                  opt.relative_error_bound);
    Criteria criteria(params::facet_angle = opt.facet_angle_deg, params::facet_size = opt.size,
                      params::facet_distance = opt.size * opt.facet_distance_ratio,
                      params::cell_radius_edge_ratio = opt.cell_radius_edge_ratio, params::cell_size = opt.size);

    // --- seeds on every interface ------------------------------------------
    const Grid& g = seed_grid;
    std::vector<int> vlabel(g.size());
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) vlabel[g.index(i, j, k)] = label(g.point(i, j, k));
    const double spacing = opt.seed_spacing > 0 ? opt.seed_spacing : 2 * opt.size;
    const double tol = opt.relative_error_bound * length(bounds.size());
    // per patch: hashed accepted seeds, for the spacing test
    struct Cell {
        int64_t x, y, z;
        bool operator<(const Cell& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
    };
    std::map<std::pair<int, int>, std::map<Cell, std::vector<Vec3>>> accepted;
    std::vector<std::pair<Vec3, std::pair<int, int>>> seeds;
    auto cell_of = [&](const Vec3& p) {
        return Cell{static_cast<int64_t>(std::floor(p.x / spacing)), static_cast<int64_t>(std::floor(p.y / spacing)),
                    static_cast<int64_t>(std::floor(p.z / spacing))};
    };
    auto try_edge = [&](int i, int j, int k, int di, int dj, int dk) {
        int la = vlabel[g.index(i, j, k)], lb = vlabel[g.index(i + di, j + dj, k + dk)];
        if (la == lb) return;
        Vec3 a = g.point(i, j, k), b = g.point(i + di, j + dj, k + dk);
        // bisection keeps label(a) = la, label(b) = lb != la (lb follows a
        // third label if the edge crosses two interfaces)
        while (length(b - a) > tol) {
            Vec3 m = (a + b) * 0.5;
            int lm = label(m);
            if (lm == la) a = m;
            else b = m, lb = lm;
        }
        Vec3 p = (a + b) * 0.5;
        std::pair<int, int> patch{std::min(la, lb), std::max(la, lb)};
        auto& grid = accepted[patch];
        Cell c = cell_of(p);
        for (int64_t z = c.z - 1; z <= c.z + 1; ++z)
            for (int64_t y = c.y - 1; y <= c.y + 1; ++y)
                for (int64_t x = c.x - 1; x <= c.x + 1; ++x) {
                    auto it = grid.find(Cell{x, y, z});
                    if (it == grid.end()) continue;
                    for (const Vec3& q : it->second)
                        if (length(q - p) < spacing) return;
                }
        grid[c].push_back(p);
        seeds.push_back({p, patch});
    };
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                if (i + 1 < g.nx) try_edge(i, j, k, 1, 0, 0);
                if (j + 1 < g.ny) try_edge(i, j, k, 0, 1, 0);
                if (k + 1 < g.nz) try_edge(i, j, k, 0, 0, 1);
            }
    if (seeds.size() < 4)
        throw RuntimeError(ErrorKind::BadInput, "CGAL seeding found fewer than 4 interface points on the seeding lattice");
    st.patches_seeded = accepted.size();

    C3t3 c3t3;
    Tr& tr = c3t3.triangulation();
    auto cwp = tr.geom_traits().construct_weighted_point_3_object();
    for (const auto& [p, patch] : seeds) {
        Tr::Vertex_handle v = tr.insert(cwp(K::Point_3(p.x, p.y, p.z)));
        if (v == Tr::Vertex_handle()) continue;  // hidden (cannot happen with zero weights)
        c3t3.set_dimension(v, 2);
        c3t3.set_index(v, domain.index_from_surface_patch_index(Domain::Surface_patch_index(patch.first, patch.second)));
        ++st.seeds;
    }
    auto t1 = std::chrono::steady_clock::now();
    st.seed_seconds = std::chrono::duration<double>(t1 - t0).count();

    // --- refinement, then sliver perturbation and exudation -----------------
    CGAL::refine_mesh_3(c3t3, domain, criteria, params::no_reset_c3t3(), params::perturb(), params::exude(),
                        params::no_odt(), params::no_lloyd());
    st.refine_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();

    // --- to a TetModel -------------------------------------------------------
    TetModel m;
    m.materials = materials;
    std::unordered_map<const void*, int32_t> id;
    for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
        int sub = c3t3.subdomain_index(c);
        if (sub < 1 || sub > materials.size()) {
            ++st.cells_outside_table;
            continue;
        }
        Tet t;
        for (int i = 0; i < 4; ++i) {
            auto v = c->vertex(i);
            auto [it, fresh] = id.try_emplace(&*v, static_cast<int32_t>(m.positions.size()));
            if (fresh) {
                const auto& q = v->point().point();
                m.positions.push_back(Vec3{q.x(), q.y(), q.z()});
            }
            t[i] = it->second;
        }
        if (signed_volume(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], m.positions[t[3]]) < 0)
            std::swap(t[2], t[3]);
        m.tets.push_back(t);
        m.tet_material.push_back(static_cast<MaterialId>(sub - 1));
    }
    m.rebuild_adjacency();
    m.set_default_colors();
    st.complex_facets = c3t3.number_of_facets_in_complex();
    for (auto f = c3t3.facets_in_complex_begin(); f != c3t3.facets_in_complex_end(); ++f) {
        auto side = [&](Tr::Cell_handle c) { return c3t3.is_in_complex(c) ? c3t3.subdomain_index(c) : 0; };
        if (side(f->first) == side(f->first->neighbor(f->second))) ++st.complex_facets_same_label;
    }
    for (int32_t t = 0; t < m.num_tets(); ++t)
        for (int f = 0; f < 4; ++f) {
            int32_t o = m.neighbors[t][f];
            if (o < 0 || (o > t && m.tet_material[o] != m.tet_material[t])) ++st.model_interface_triangles;
        }
    if (stats) *stats = st;
    return m;
}

}  // namespace strata::bench
