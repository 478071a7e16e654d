#include "runtime/material.h"

namespace strata {

MaterialId MaterialTable::add(Material m) {
    MaterialId existing = find(m.name);
    if (existing != kNoMaterial) return existing;
    materials_.push_back(std::move(m));
    return static_cast<MaterialId>(materials_.size() - 1);
}

MaterialId MaterialTable::find(const std::string& name) const {
    for (std::size_t i = 0; i < materials_.size(); ++i)
        if (materials_[i].name == name) return static_cast<MaterialId>(i);
    return kNoMaterial;
}

}  // namespace strata
