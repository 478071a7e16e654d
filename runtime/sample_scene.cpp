// Choosing the lattice for a scene and sampling every volume's field on it.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "runtime/errors.h"
#include "runtime/huge_pages.h"
#include "runtime/progress.h"
#include "runtime/sampled_scene.h"
#include "runtime/velocity_field.h"

namespace strata {

std::string format_bytes(double bytes) {
    const double gb = 1024.0 * 1024.0 * 1024.0, mb = 1024.0 * 1024.0;
    char buf[64];
    if (bytes >= gb) {
        double v = bytes / gb;
        if (std::fabs(v - std::round(v)) < 0.05) std::snprintf(buf, sizeof buf, "%.0f GB", std::round(v));
        else std::snprintf(buf, sizeof buf, "%.1f GB", v);
    } else {
        std::snprintf(buf, sizeof buf, "%.0f MB", std::max(1.0, std::round(bytes / mb)));
    }
    return buf;
}

SampledScene sample_scene(const Scene& scene, const SamplingOptions& options) {
    if (scene.precedence.empty()) throw RuntimeError(ErrorKind::BadInput, "the scene has no volumes to sample");
    // The lattice box: the finite volumes' bounds grown by their exterior
    // stacks (in space: a velocity field's units reach further). Unbounded
    // volumes (planes) are clipped to it.
    Box box;
    for (const LayeredVolume& v : scene.precedence) {
        if (!v.field) throw RuntimeError(ErrorKind::Internal, "volume '" + v.name + "' has no distance field");
        Box b = v.field->bounds();
        if (b.empty() || !b.finite()) continue;
        double ext = v.exterior_thickness();
        if (std::isfinite(ext) && ext > 0) b = b.grown(ext * spatial_reach(*v.field));
        box.extend(b);
    }
    if (box.empty())
        throw RuntimeError(ErrorKind::BadInput,
                           "every volume in the scene is unbounded (e.g. a plane) or empty, so there is no region "
                           "to build; intersect the unbounded fields with a bounded shape such as a box");

    int resolution = options.resolution;
    bool volume_sets = false;
    for (const LayeredVolume& v : scene.precedence)
        if (v.resolution) {
            resolution = volume_sets ? std::max(resolution, *v.resolution) : *v.resolution;
            volume_sets = true;
        }
    if (resolution < 1)
        throw RuntimeError(ErrorKind::BadInput,
                           "resolution must be at least 1 cell, got " + std::to_string(resolution));

    Vec3 size = box.size();
    double longest = std::max({size.x, size.y, size.z});
    if (!(longest > 0)) longest = 1.0;  // a degenerate (flat or point) scene: give it a unit of room
    const double h = longest / resolution;
    Box grown = box.grown(options.margin_cells * h);
    Vec3 gs = grown.size();
    auto count = [&](double extent) { return std::max(2.0, std::ceil(extent / h - 1e-9) + 1); };
    double cx = count(gs.x), cy = count(gs.y), cz = count(gs.z);

    // Memory: the samples of every volume, fast marching's working copy for
    // one field at a time, and the mesher's tetrahedra (tets_per_cell),
    // estimated before anything is allocated.
    double vertices = cx * cy * cz, cells = (cx - 1) * (cy - 1) * (cz - 1);
    double bytes = vertices * 4.0 * static_cast<double>(scene.precedence.size()) + vertices * 12.0 +
                   cells * std::max(0.0, options.tets_per_cell) * kBytesPerLatticeTet;
    if (bytes > static_cast<double>(options.max_memory) || vertices > 4.0e9) {
        std::ostringstream m;
        m << "sampling the scene on a " << static_cast<long long>(cx) << " x " << static_cast<long long>(cy) << " x "
          << static_cast<long long>(cz) << " lattice (resolution " << resolution << ") needs about "
          << format_bytes(bytes) << ", more than --max-memory " << format_bytes(static_cast<double>(options.max_memory))
          << "; lower --resolution or raise --max-memory";
        throw RuntimeError(ErrorKind::Resource, m.str());
    }

    SampledScene out;
    Grid& g = out.grid;
    g.h = h;
    g.nx = static_cast<int>(cx);
    g.ny = static_cast<int>(cy);
    g.nz = static_cast<int>(cz);
    // Centre the lattice on the box so the rounding slack is split evenly.
    Vec3 span{(g.nx - 1) * h, (g.ny - 1) * h, (g.nz - 1) * h};
    g.origin = grown.center() - span * 0.5;

    out.volumes.resize(scene.precedence.size());
    Progress progress("sampling", scene.precedence.size());
    // Each volume is sampled into its own slot; every field's sample() is
    // deterministic, so the result does not depend on the thread count.
    tbb::parallel_for(std::size_t(0), scene.precedence.size(), [&](std::size_t i) {
        const LayeredVolume& v = scene.precedence[i];
        SampledVolume& s = out.volumes[i];
        s.name = v.name;
        s.ranges = v.lattice_ranges(h);
        s.wrapped = v.wrapped;
        reserve_huge(s.values, g.size());
        // The margin covers a wrapping volume's reach below 0 (lattice_ranges)
        // and, for every volume, the 4x4x4 stencils of the BCC centres next to
        // its outermost levels: with exact samples there they stay tricubic
        // (a 2 h margin left the demo candy at 8.7 degrees after repair
        // instead of 10.1).
        v.field->sample(g, v.depth_needed() + (LayeredVolume::kWrapGapCells + 2) * h, s.values);
        if (s.values.size() != g.size())
            throw RuntimeError(ErrorKind::Internal, "volume '" + v.name + "': its field returned the wrong sample count");
        progress.advance();
    });
    return out;
}

}  // namespace strata
