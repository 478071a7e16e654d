// Scene pieces shared by the benchmarks: a substance of one material, a
// material table from names, the three nested spheres most of them mesh,
// and the layered armadillo.
#pragma once
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "runtime/implicit_fields.h"
#include "runtime/material.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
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

// A mesh (the armadillo) in a skin of 3 % of its size over a flesh core:
// interfaces at the mesh distance 0 (skin | air) and -skin (skin | flesh).
struct LayeredMesh {
    Scene scene;
    std::shared_ptr<MeshField> field;  // exact mesh distance, for error measures
    double skin = 0;
};

inline LayeredMesh layered_armadillo(const std::string& path) {
    LayeredMesh out;
    out.scene.materials = table({"skin", "flesh"});
    MeshFieldOptions mo;
    mo.warn = false;
    out.field = std::make_shared<MeshField>(read_mesh(path), "armadillo.obj", mo);
    const Box b = out.field->bounds();
    out.skin = 0.03 * std::max({b.size().x, b.size().y, b.size().z});
    LayeredVolume v;
    v.name = "armadillo";
    v.field = out.field;
    v.interior = {LayerSpec{mat(0), out.skin, false}, LayerSpec{mat(1), 0, true}};
    out.scene.precedence.push_back(v);
    return out;
}

}  // namespace strata::bench
