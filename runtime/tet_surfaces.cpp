// Surfaces extracted from a TetModel: the visible boundary, material
// interfaces, the closed boundary of one material.
#include <map>

#include "runtime/tet_model.h"

namespace strata {
namespace {

// Collects triangles over model vertices, then compacts the vertices (in
// increasing model id, so output is deterministic).
struct SurfaceBuilder {
    std::vector<std::array<int32_t, 3>> tris;
    SurfaceMesh finish(const TetModel& m, const Color3* uniform) const {
        SurfaceMesh s;
        std::vector<int32_t> remap(m.positions.size(), -1);
        for (const auto& t : tris)
            for (int32_t v : t) remap[v] = 0;
        int32_t n = 0;
        for (auto& r : remap)
            if (r == 0) r = n++;
        s.positions.resize(n);
        s.colors.resize(n);
        for (std::size_t v = 0; v < remap.size(); ++v)
            if (remap[v] >= 0) {
                s.positions[remap[v]] = m.positions[v];
                s.colors[remap[v]] = uniform ? *uniform : (v < m.colors.size() ? m.colors[v] : Color3{0.8f, 0.8f, 0.8f});
            }
        s.triangles.reserve(tris.size());
        for (const auto& t : tris) s.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
        return s;
    }
};

std::array<int32_t, 3> face_of(const TetModel& m, std::size_t t, int f) {
    return {m.tets[t][kTetFaces[f][0]], m.tets[t][kTetFaces[f][1]], m.tets[t][kTetFaces[f][2]]};
}

Color3 color_of(const TetModel& m, MaterialId id) {
    Vec3 c = (id >= 0 && id < m.materials.size()) ? m.materials[id].color : Vec3{0.8, 0.8, 0.8};
    return {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)};
}

}  // namespace

SurfaceMesh TetModel::boundary_surface() const {
    SurfaceBuilder b;
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (int f = 0; f < 4; ++f)
            if (neighbors[t][f] == kNoNeighbor) b.tris.push_back(face_of(*this, t, f));
    return b.finish(*this, nullptr);
}

std::vector<InterfaceSurface> TetModel::interface_surfaces() const {
    // key (a, b) with b = none sorted last: use materials.size() for none
    std::map<std::pair<int, int>, SurfaceBuilder> groups;
    const int none = materials.size();
    for (std::size_t t = 0; t < tets.size(); ++t)
        for (int f = 0; f < 4; ++f) {
            int32_t n = neighbors[t][f];
            MaterialId a = tet_material[t];
            if (n == kNoNeighbor) groups[{a, none}].tris.push_back(face_of(*this, t, f));
            else if (a < tet_material[n]) groups[{a, tet_material[n]}].tris.push_back(face_of(*this, t, f));
        }
    std::vector<InterfaceSurface> out;
    for (auto& [key, b] : groups) {
        InterfaceSurface s;
        s.a = key.first;
        s.b = key.second == none ? kNoMaterial : key.second;
        Color3 c = color_of(*this, s.a);
        if (s.b != kNoMaterial) {
            Color3 d = color_of(*this, s.b);
            for (int i = 0; i < 3; ++i) c[i] = 0.5f * (c[i] + d[i]);
        }
        s.mesh = b.finish(*this, &c);
        out.push_back(std::move(s));
    }
    return out;
}

SurfaceMesh TetModel::material_boundary(MaterialId m) const {
    SurfaceBuilder b;
    for (std::size_t t = 0; t < tets.size(); ++t) {
        if (tet_material[t] != m) continue;
        for (int f = 0; f < 4; ++f) {
            int32_t n = neighbors[t][f];
            if (n == kNoNeighbor || tet_material[n] != m) b.tris.push_back(face_of(*this, t, f));
        }
    }
    Color3 c = color_of(*this, m);
    return b.finish(*this, &c);
}

}  // namespace strata
