// Scene pieces shared by the benchmarks: a substance of one material, a
// material table from names, and the three nested spheres most of them mesh.
#pragma once
#include <string>
#include <vector>

#include "runtime/implicit_fields.h"
#include "runtime/material.h"
#include "runtime/scene.h"

namespace strata::bench {

inline Substance mat(MaterialId m) {
    Substance s;
    s.material = m;
    return s;
}

inline MaterialTable table(const std::vector<std::string>& names) {
    MaterialTable t;
    for (const auto& n : names) {
        Material m;
        m.name = n;
        t.add(m);
    }
    return t;
}

// The unit ball in three interior layers: crust (`crust` thick), mantle
// (0.3), core (the rest): interfaces at r = 1, 1 - crust, 0.7 - crust.
inline Scene nested_spheres(double crust = 0.2) {
    Scene scene;
    scene.materials = table({"crust", "mantle", "core"});
    LayeredVolume v;
    v.name = "ball";
    v.field = make_sphere({0, 0, 0}, 1.0);
    v.interior = {LayerSpec{mat(0), crust, false}, LayerSpec{mat(1), 0.3, false}, LayerSpec{mat(2), 0, true}};
    scene.precedence.push_back(v);
    return scene;
}

}  // namespace strata::bench
