// What `strata info MODEL [--json]` prints: sizes per material, volumes,
// bounding box, the conformity check and the quality measures.
#pragma once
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

struct ModelInfo {
    std::size_t tets = 0, vertices = 0, boundary_triangles = 0;
    Box bounds;
    std::vector<MaterialInfo> materials;  // one per table entry, in table order
    ModelCheck check;
    QualityStats quality;
};

ModelInfo model_info(const TetModel& model);
std::string model_info_text(const TetModel& model);
std::string model_info_json(const TetModel& model);
std::string model_info_text(const ModelInfo& info);
std::string model_info_json(const ModelInfo& info);

}  // namespace strata
