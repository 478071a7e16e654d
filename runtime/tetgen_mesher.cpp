// mesh_tetgen: the lattice model's surfaces -> TetGen PLC -> TetModel.
#include "runtime/tetgen_mesher.h"

#include <tetgen.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "runtime/errors.h"
#include "runtime/mesh_improve.h"
#include "runtime/mesh_work.h"
#include "runtime/surface_remesh.h"
#include "runtime/tet_quality.h"

namespace strata {

namespace {

// One seed per connected region of one material (faces shared between
// tets of the same material connect), in order of each region's first tet.
std::vector<int32_t> region_seeds(const TetModel& m) {
    const int32_t nt = m.num_tets();
    std::vector<int32_t> parent(nt);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (int32_t t = 0; t < nt; ++t)
        for (int f = 0; f < 4; ++f) {
            int32_t n = m.neighbors[t][f];
            if (n < 0 || m.tet_material[n] != m.tet_material[t]) continue;
            int32_t a = find(t), b = find(n);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
    std::vector<int32_t> seeds;
    for (int32_t t = 0; t < nt; ++t)
        if (find(t) == t) seeds.push_back(t);
    // the seed tet: the largest tet of each region keeps the centroid well inside
    std::vector<int32_t> best(nt, -1);
    for (int32_t t = 0; t < nt; ++t) {
        int32_t r = find(t);
        if (best[r] < 0 || m.tet_volume(t) > m.tet_volume(best[r])) best[r] = t;
    }
    for (int32_t& s : seeds) s = best[s];
    return seeds;
}

std::string fmt(double x) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", x);
    return buf;
}

void fill_points_and_facets(const LabeledSurface& surf, tetgenio& in) {
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(surf.positions.size());
    in.pointlist = new REAL[3 * surf.positions.size()];
    for (std::size_t i = 0; i < surf.positions.size(); ++i) {
        in.pointlist[3 * i] = surf.positions[i].x;
        in.pointlist[3 * i + 1] = surf.positions[i].y;
        in.pointlist[3 * i + 2] = surf.positions[i].z;
    }
    const auto& tris = surf.triangles;
    in.numberoffacets = static_cast<int>(tris.size());
    in.facetlist = new tetgenio::facet[tris.size()];
    for (std::size_t i = 0; i < tris.size(); ++i) {
        tetgenio::facet& f = in.facetlist[i];
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        f.numberofholes = 0;
        f.holelist = nullptr;
        f.polygonlist[0].numberofvertices = 3;
        f.polygonlist[0].vertexlist = new int[3]{tris[i][0], tris[i][1], tris[i][2]};
    }
}

// Does any pair of triangles intersect (other than in shared vertices or
// edges)? TetGen's -d check: it returns the intersecting faces.
bool surfaces_intersect(const LabeledSurface& surf) {
    tetgenio in, out;
    fill_points_and_facets(surf, in);
    char sw[] = "dQ";
    try {
        tetrahedralize(sw, &in, &out);
    } catch (...) {
        return true;
    }
    return out.numberoftrifaces > 0;
}

// Runs TetGen on the surfaces with one region per seed; throws RuntimeError.
void run_tetgen(const LabeledSurface& surf, const TetModel& m, const std::vector<int32_t>& seeds, double total,
                const TetgenOptions& o, tetgenio& out) {
    tetgenio in;
    fill_points_and_facets(surf, in);
    in.numberofregions = static_cast<int>(seeds.size());
    in.regionlist = new REAL[5 * seeds.size()];
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        Vec3 c = m.tet_centroid(seeds[i]);
        REAL* r = in.regionlist + 5 * i;
        r[0] = c.x, r[1] = c.y, r[2] = c.z;
        r[3] = m.tet_material[seeds[i]] + 1;  // 0 marks tets in no region
        r[4] = -1;
    }
    // built by appending: GCC 12 warns (-Wrestrict, falsely) on "literal" + string
    std::string sw = "pq";
    sw += fmt(o.radius_edge);
    sw += '/';
    sw += fmt(o.min_dihedral_deg);
    sw += "AQ";
    if (o.target_tets > 0) {
        sw += 'a';
        sw += fmt(o.volume_slack * total / static_cast<double>(o.target_tets));
    }
    if (o.preserve_surfaces) sw += 'Y';
    sw += 'O';
    sw += std::to_string(std::clamp(o.optimize_level, 0, 10));
    std::vector<char> switches(sw.begin(), sw.end());
    switches.push_back('\0');
    try {
        tetrahedralize(switches.data(), &in, &out);
    } catch (int code) {
        static const char* why[] = {"", "out of memory", "internal error (a bug in TetGen)",
                                    "a self-intersection of the surfaces", "a very small input feature",
                                    "", "two very close input facets", "", "", "", "an input error"};
        std::string reason = code >= 1 && code <= 10 && why[code][0] ? why[code] : "error " + std::to_string(code);
        throw RuntimeError(ErrorKind::BadInput, "TetGen could not mesh the model's surfaces (" + reason +
                                                    "); try the lattice mesher, or a different resolution");
    } catch (...) {
        throw RuntimeError(ErrorKind::BadInput, "TetGen could not mesh the model's surfaces");
    }
    if (out.numberoftetrahedronattributes < 1 || out.numberofcorners < 4)
        throw RuntimeError(ErrorKind::Internal, "TetGen returned no region attributes");
}

}  // namespace

TetModel mesh_tetgen(const TetModel& src, const TetgenOptions& o, TetgenStats* stats) {
    const auto start = std::chrono::steady_clock::now();
    if (src.tets.empty()) throw RuntimeError(ErrorKind::BadInput, "TetGen mesher: the model has no tets");
    TetModel lattice_copy;
    const TetModel* m = &src;
    if (src.neighbors.size() != src.tets.size()) {  // neighbours needed for regions and surfaces
        lattice_copy = src;
        lattice_copy.rebuild_adjacency();
        m = &lattice_copy;
    }

    // --- the surfaces: every interface triangle once, vertices merged by position
    LabeledSurface surf;
    {
        std::map<std::array<double, 3>, int> index;
        for (const InterfaceSurface& is : m->interface_surfaces()) {
            std::vector<int32_t> local(is.mesh.positions.size());
            for (std::size_t i = 0; i < is.mesh.positions.size(); ++i) {
                const Vec3& p = is.mesh.positions[i];
                auto [it, fresh] = index.try_emplace({p.x, p.y, p.z}, static_cast<int>(surf.positions.size()));
                if (fresh) surf.positions.push_back(p);
                local[i] = it->second;
            }
            for (const auto& t : is.mesh.triangles) {
                surf.triangles.push_back({local[t[0]], local[t[1]], local[t[2]]});
                surf.labels.push_back(improve::make_label(is.a, is.b));
            }
        }
    }
    const std::vector<int32_t> seeds = region_seeds(*m);
    double total = 0;
    for (int32_t t = 0; t < m->num_tets(); ++t) total += m->tet_volume(t);
    TetgenStats st;
    st.input_points = surf.positions.size();
    st.input_triangles = surf.triangles.size();
    st.regions = seeds.size();

    const double h = o.length_scale > 0 ? o.length_scale : lattice_spacing_estimate(*m);
    tetgenio out;
    bool done = false;
    if (o.remesh_surfaces) {
        LabeledSurface clean = surf;
        SurfaceRemeshOptions ro;
        ro.h = h;
        ro.tolerance = o.surface_tolerance;
        SurfaceRemeshStats rs = remesh_surfaces(clean, ro);
        st.surface_min_angle_before_deg = rs.min_angle_before_deg;
        st.surface_min_angle_deg = rs.min_angle_after_deg;
        // The lattice's surfaces bound its tets, so they never intersect;
        // cleaned ones might (TetGen crashes on that with -Y rather than
        // reporting it), so they are checked first.
        if (!surfaces_intersect(clean)) {
            try {
                run_tetgen(clean, *m, seeds, total, o, out);
                done = true;
                st.remeshed = true;
            } catch (const RuntimeError&) {
                // refused: use the lattice's own surfaces below
            }
        }
    }
    if (!done) run_tetgen(surf, *m, seeds, total, o, out);

    // --- back to a TetModel -------------------------------------------------
    TetModel r;
    r.materials = m->materials;
    std::vector<int32_t> remap(out.numberofpoints, -1);
    std::size_t dropped = 0;
    for (int t = 0; t < out.numberoftetrahedra; ++t) {
        const int mid = static_cast<int>(std::lround(out.tetrahedronattributelist[t * out.numberoftetrahedronattributes])) - 1;
        if (mid < 0 || mid >= r.materials.size()) {
            ++dropped;
            continue;
        }
        Tet k;
        for (int i = 0; i < 4; ++i) {
            int p = out.tetrahedronlist[t * out.numberofcorners + i] - out.firstnumber;
            if (remap[p] < 0) {
                remap[p] = static_cast<int32_t>(r.positions.size());
                r.positions.push_back({out.pointlist[3 * p], out.pointlist[3 * p + 1], out.pointlist[3 * p + 2]});
            }
            k[i] = remap[p];
        }
        if (signed_volume(r.positions[k[0]], r.positions[k[1]], r.positions[k[2]], r.positions[k[3]]) < 0)
            std::swap(k[2], k[3]);
        r.tets.push_back(k);
        r.tet_material.push_back(mid);
    }
    r.rebuild_adjacency();
    r.set_default_colors();
    st.tetgen_tets = r.tets.size();
    if (o.improve && !r.tets.empty()) {
        ImproveOptions io;
        io.progress = o.progress;
        io.length_scale = h;
        io.target_tets = o.target_tets > 0 && r.tets.size() > o.target_tets ? o.target_tets : 0;
        improve_mesh(r, io);
    }
    if (stats) {
        st.output_points = r.positions.size();
        st.tets = r.tets.size();
        st.dropped_tets = dropped;
        st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        *stats = st;
    }
    return r;
}

}  // namespace strata
