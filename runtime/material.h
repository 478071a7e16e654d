// Materials: rendering and simulation parameters, indexed by id in a table.
#pragma once
#include <string>
#include <vector>

#include "runtime/vec3.h"

namespace strata {

struct Material {
    std::string name;  // written into output files
    Vec3 color{0.8, 0.8, 0.8};
    double density = 1000.0;         // kg/m^3
    double youngs_modulus = 1.0e9;   // Pa
    double poisson_ratio = 0.3;
    double toughness = 1.0e3;        // fracture threshold (J/m^2)
    double shininess = 0.0;          // 0..1
    // Adaptive lattice (LatticeOptions::adaptive): every interface of this
    // material is held to this accuracy (distance units; 0 = lattice
    // spacing); < 0: none of its own. A meshing setting, not written out.
    double accuracy = -1;
};

using MaterialId = int;
constexpr MaterialId kNoMaterial = -1;  // air: "nothing"

class MaterialTable {
public:
    MaterialId add(Material m);  // returns the existing id if the name is known
    MaterialId find(const std::string& name) const;  // kNoMaterial if absent
    const Material& operator[](MaterialId id) const { return materials_[id]; }
    Material& operator[](MaterialId id) { return materials_[id]; }
    int size() const { return static_cast<int>(materials_.size()); }
    const std::vector<Material>& all() const { return materials_; }

private:
    std::vector<Material> materials_;
};

}  // namespace strata
