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
};

// Chooses the grid (the union of the volumes' bounds grown by their exterior
// stacks and the margin), estimates memory, and samples every field.
// Throws strata::RuntimeError with an actionable message on failure.
SampledScene sample_scene(const Scene& scene, const SamplingOptions& options);

}  // namespace strata
