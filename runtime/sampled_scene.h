// A scene sampled on one lattice: every volume's field at every lattice
// vertex, with its layer ranges. The lattice mesher consumes this.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "runtime/grid.h"
#include "runtime/scene.h"

namespace strata {

struct SampledVolume {
    std::string name;
    std::vector<float> values;        // grid.size() samples of the volume's field
    std::vector<LayerRange> ranges;   // copied from LayeredVolume::lattice_ranges()
    int wrapped = 0;                  // LayeredVolume::wrapped
};

struct SampledScene {
    Grid grid;
    std::vector<SampledVolume> volumes;  // precedence order
};

struct SamplingOptions {
    int resolution = 64;  // cells along the longest axis, unless a volume sets its own (the largest wins)
    double margin_cells = 3.0;  // grown beyond bounds + exterior stack, in cells
    std::size_t max_memory = std::size_t(8) << 30;  // bytes; refuse above, with an error naming the estimate
    // The mesher's tets per lattice cell, for the estimate (the uniform
    // lattices': about 5 a cell once air is dropped). The adaptive lattice's
    // count depends on its interfaces and accuracy (at 288 cells the layered
    // armadillo used 322 MB where 5 a cell estimates 9.4 GB), so it passes 0
    // and checks its own count against LatticeOptions::max_memory instead.
    double tets_per_cell = 5.0;
};

// Bytes a background tet costs through cutting and assembly, for the
// estimates above and in the adaptive mesher.
constexpr double kBytesPerLatticeTet = 120.0;

// "512 MB", "2 GB", "9.4 GB": for the memory errors.
std::string format_bytes(double bytes);

// Chooses the grid (the union of the volumes' bounds grown by their exterior
// stacks and the margin), estimates memory, and samples every field.
// Throws strata::RuntimeError with an actionable message on failure.
SampledScene sample_scene(const Scene& scene, const SamplingOptions& options);

}  // namespace strata
