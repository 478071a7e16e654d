// What `strata info MODEL [--json]` prints: sizes per material, volumes,
// bounding box, the conformity check and the quality measures (dihedral
// angles, radius ratios, the paper's quality score, the tets outside the
// default repair bounds 12..162 degrees).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "runtime/model_check.h"
#include "runtime/tet_model.h"

namespace strata {

struct MaterialInfo {
    std::string name;
    std::size_t tets = 0;
    std::size_t vertices = 0;  // vertices of its tets (interface vertices count for each side)
    double volume = 0;
};

// The paper's Quality(t) (§4.4, runtime/tet_quality.h: alpha = 0.7, ideal
// volume = the model's volume / its tet count), 0 (worst) .. 10.
struct PaperQuality {
    double min = 0, mean = 0;
    std::array<std::size_t, 10> histogram{};  // bins of width 1 over [0, 10]
};

struct ModelInfo {
    std::size_t tets = 0, vertices = 0, boundary_triangles = 0;
    Box bounds;
    std::vector<MaterialInfo> materials;  // one per table entry, in table order
    ModelCheck check;
    QualityStats quality;
    PaperQuality paper_quality;
    std::size_t outside_angle_bounds = 0;  // tets with a dihedral angle under 12 or over 162 degrees
};

ModelInfo model_info(const TetModel& model);
std::string model_info_text(const TetModel& model);
std::string model_info_json(const TetModel& model);
std::string model_info_text(const ModelInfo& info);
std::string model_info_json(const ModelInfo& info);

}  // namespace strata
