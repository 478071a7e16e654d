#include "runtime/volume_surface_field.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "runtime/errors.h"
#include "runtime/fast_marching.h"
#include "runtime/grid_field.h"
#include "runtime/narrow_band.h"
#include "runtime/velocity_field.h"

namespace strata {
namespace {

bool gives_material(const Substance& s) { return s.is_procedural() || s.material != kNoMaterial; }

// The ranges of one volume's values that hold material, merged where adjacent.
std::vector<std::pair<double, double>> material_intervals(const LayeredVolume& v) {
    std::vector<std::pair<double, double>> out;
    for (const LayerRange& r : v.ranges()) {
        if (!gives_material(r.substance)) continue;
        if (!out.empty() && out.back().second == r.lo)
            out.back().second = r.hi;
        else
            out.push_back({r.lo, r.hi});
    }
    return out;
}

// Where every inner volume holds fixed (not procedural) materials, each
// one's material and the cavities it encloses are {value_v <= hi_v}, hi_v
// the top of its outermost material interval (its levels are nested), so
// the inside of the outer surface is {min_v (value_v - hi_v) <= 0}, the
// cavities included as they should be: that expression (the union's signed
// distance where the inner fields are distances) lets the band start from
// |phi| / |grad phi| rather than from the axis crossings alone, which
// overestimate the distance to a curved surface (by 0.05 h on balls of
// 9 h radius; a wrapper of 0.15 around a hollow shell came out 1 % thin).
// Empty if some volume has no finite top.
void union_of_fixed_materials(const std::vector<std::vector<float>>& values,
                              const std::vector<std::vector<std::pair<double, double>>>& intervals,
                              std::vector<float>& phi) {
    std::vector<double> hi;
    for (const auto& iv : intervals) {
        if (iv.empty() || !std::isfinite(iv.back().second)) return;
        hi.push_back(iv.back().second);
    }
    if (values.empty()) return;
    phi.assign(values[0].size(), std::numeric_limits<float>::infinity());
    for (std::size_t v = 0; v < values.size(); ++v)
        for (std::size_t u = 0; u < phi.size(); ++u)
            phi[u] = std::min(phi[u], static_cast<float>(values[v][u] - hi[v]));
}

}  // namespace

VolumeSurfaceField::VolumeSurfaceField(Scene inner, VolumeSurfaceOptions options)
    : inner_(std::move(inner)), options_(options) {
    for (const LayeredVolume& v : inner_.precedence) {
        if (!v.field) continue;
        Box b = v.field->bounds();
        if (b.empty()) continue;
        double ext = v.exterior_thickness();
        if (std::isfinite(ext)) b = b.grown(ext * spatial_reach(*v.field));
        bounds_.extend(b);
    }
}

void VolumeSurfaceField::sample(const Grid& g, double band, std::vector<float>& out) const {
    const std::size_t n = g.size();
    const std::size_t nv = inner_.precedence.size();
    // The inner volumes' values, as their layers need them.
    std::vector<std::vector<float>> values(nv);
    std::vector<std::vector<std::pair<double, double>>> intervals(nv);
    for (std::size_t v = 0; v < nv; ++v) {
        const LayeredVolume& vol = inner_.precedence[v];
        intervals[v] = material_intervals(vol);
        vol.field->sample(g, vol.depth_needed() + 2 * g.h, values[v]);
    }
    // 1. Material or none at every vertex (procedural substances asked at the vertex).
    std::vector<std::uint8_t> material(n, 0);
    tbb::parallel_for(0, g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                std::size_t u = g.index(i, j, k);
                for (std::size_t v = 0; v < nv; ++v) {
                    const Substance* s = inner_.precedence[v].substance_for_value(values[v][u]);
                    if (s && s->at(g.point(i, j, k)) != kNoMaterial) {
                        material[u] = 1;
                        break;
                    }
                }
            }
    });
    // 2. Outside = "none" reachable from the lattice border (6-connected);
    // everything else, including enclosed cavities, is inside.
    std::vector<std::uint8_t> inside(n, 1);
    std::deque<std::size_t> queue;
    auto seed = [&](std::size_t u) {
        if (!material[u] && inside[u]) {
            inside[u] = 0;
            queue.push_back(u);
        }
    };
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                if (i == 0 || j == 0 || k == 0 || i == g.nx - 1 || j == g.ny - 1 || k == g.nz - 1)
                    seed(g.index(i, j, k));
    const std::size_t layer = static_cast<std::size_t>(g.nx) * g.ny;
    while (!queue.empty()) {
        std::size_t u = queue.front();
        queue.pop_front();
        int k = static_cast<int>(u / layer), j = static_cast<int>((u % layer) / g.nx), i = static_cast<int>(u % g.nx);
        if (i > 0) seed(u - 1);
        if (i + 1 < g.nx) seed(u + 1);
        if (j > 0) seed(u - g.nx);
        if (j + 1 < g.ny) seed(u + g.nx);
        if (k > 0) seed(u - layer);
        if (k + 1 < g.nz) seed(u + layer);
    }
    // 3. Where the interface crosses an inside-outside edge: the outside end
    // has no material, so walking from the inside end the material ends where
    // the last inner volume's linear interpolation leaves its material range.
    auto fraction = [&](std::size_t u, std::size_t w) {
        bool flip = !inside[u];
        std::size_t a = flip ? w : u, b = flip ? u : w;  // a inside, b outside
        double t_exit = -1;
        for (std::size_t v = 0; v < nv; ++v) {
            double va = values[v][a], vb = values[v][b];
            for (const auto& [lo, hi] : intervals[v]) {
                if (!(va > lo && va <= hi)) continue;
                double t = 1.0;
                if (vb > hi && vb != va) t = (hi - va) / (vb - va);
                else if (vb <= lo && vb != va) t = (lo - va) / (vb - va);
                t_exit = std::max(t_exit, t);
            }
        }
        // An inside vertex without material (a cavity or a procedural gap):
        // no crossing information, put the interface half way.
        if (t_exit < 0) t_exit = 0.5;
        t_exit = std::clamp(t_exit, 0.0, 1.0);
        return flip ? 1.0 - t_exit : t_exit;
    };
    std::vector<float> dist;
    std::vector<std::uint8_t> known;
    std::vector<float> phi;
    bool procedural = false;  // a procedural substance may give no material anywhere
    for (const LayeredVolume& vol : inner_.precedence)
        for (const LayerRange& r : vol.ranges()) procedural = procedural || r.substance.is_procedural();
    if (!procedural) union_of_fixed_materials(values, intervals, phi);
    band_from_crossings(g, inside, fraction, phi.empty() ? nullptr : &phi, dist, known);
    bool any = false;
    for (std::size_t u = 0; u < n && !any; ++u) any = known[u] != 0;
    out.swap(dist);
    const float lim = static_cast<float>(std::min(band + 2 * g.h, static_cast<double>(std::numeric_limits<float>::max())));
    if (!any) {
        for (std::size_t u = 0; u < n; ++u) out[u] = inside[u] ? -lim : lim;
        return;
    }
    for (std::size_t u = 0; u < n; ++u)
        if (!known[u]) out[u] = inside[u] ? -0.0f : 0.0f;  // sign hints
    FastMarchingOptions opt;
    opt.limit = band + 2 * g.h;
    fast_march(g, out, known, opt);
}

double VolumeSurfaceField::eval(const Vec3& p) const {
    std::call_once(once_, [&] {
        int res = options_.resolution;
        if (res <= 0) {
            for (const LayeredVolume& v : inner_.precedence)
                if (v.resolution) res = std::max(res, *v.resolution);
            if (res <= 0) res = 64;
        }
        Vec3 s = bounds_.size();
        double longest = std::max({s.x, s.y, s.z});
        Box b = bounds_.grown(0.1 * longest + 1e-9);
        Grid g = Grid::covering(b, res);
        g = Grid::covering(b.grown(2 * g.h), res);  // room for the outside flood
        std::vector<float> values;
        sample(g, std::numeric_limits<double>::infinity(), values);
        internal_ = std::make_shared<GridField>(g, std::move(values), bounds_);
    });
    return internal_->eval(p);
}

FieldPtr make_volume_surface_field(const Scene& inner, const VolumeSurfaceOptions& options) {
    if (inner.precedence.empty())
        throw RuntimeError(ErrorKind::BadInput, "from_volume_surface: the volume has no parts");
    for (const LayeredVolume& v : inner.precedence)
        if (!v.field) throw RuntimeError(ErrorKind::Internal, "from_volume_surface: volume '" + v.name + "' has no field");
    auto f = std::make_shared<VolumeSurfaceField>(inner, options);
    Box b = f->bounds();
    if (b.empty() || !b.finite())
        throw RuntimeError(ErrorKind::BadInput,
                           "from_volume_surface: the volume is unbounded (e.g. a plane with a fill layer); "
                           "intersect it with a bounded shape first");
    return f;
}

}  // namespace strata
