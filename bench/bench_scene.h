// Scene pieces shared by the benchmarks: a substance of one material and a
// material table from names.
#pragma once
#include <string>
#include <vector>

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

}  // namespace strata::bench
