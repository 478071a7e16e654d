// The original interfaces of a model under improvement (internal to
// mesh_improve and surface_remesh): labelled triangles in a uniform grid of
// cell h, each listed in every cell its box grown by `reach` touches, so one
// cell lookup finds every triangle within `reach` of a point.
//
// Cells are filled on their first lookup, from the triangles binned by the
// cell of their grown box's low corner, and a triangle's corners are asked
// for (from a Source) only when a cell first needs it: a repair that looks
// at a few hundred cells pays for binning keys, not for copying and
// bucketing every triangle of the model.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "runtime/material.h"
#include "runtime/vec3.h"

namespace strata::improve {

// An unordered pair of materials (air = kNoMaterial) naming one interface.
using Label = int64_t;
inline Label make_label(MaterialId a, MaterialId b) {
    if (a > b) std::swap(a, b);
    return (static_cast<int64_t>(a + 1) << 32) | static_cast<uint32_t>(b + 1);
}

// An interface triangle at a vertex, oriented outward from its lower
// material (the only one on the outer boundary).
struct IFace {
    std::array<int32_t, 3> v;
    Label label;
};

class InterfaceReference {
public:
    struct Triangle {
        std::array<Vec3, 3> p;
        Label label = 0;
        std::array<int32_t, 3> rank{};  // orders a cell's triangles (distance ties go to the first)
    };
    // Gives triangle `id`'s corners and label; called at build time (for
    // its box) and when a cell first needs it, so it must give the same
    // (original) triangle both times.
    using Source = std::function<void(int64_t id, Triangle& out)>;

    // Explicit triangles, ranked in their order; the grid's corner is pos's bounding box's.
    void build(const std::vector<Vec3>& pos, const std::vector<IFace>& faces, double h, double reach);
    // Triangles named by `ids`, read from `source` (which must outlive
    // this); `origin` is the grid's corner. Boxes are computed in parallel
    // (source must then be safe to call concurrently), deterministically.
    void build(std::vector<int64_t> ids, Source source, const Vec3& origin, double h, double reach);

    // Distance from p to the nearest triangle of `label`, or +infinity if
    // none lies within `reach`.
    double distance(const Vec3& p, Label label) const;
    // distance(p, label) <= d, answered at the first triangle that close
    // (the repair's tolerance tests: most points pass, most triangles are
    // farther than d and fail their ball test).
    bool within(const Vec3& p, Label label, double d) const;
    // Closest point on the triangles of `label`; false if none within reach.
    // (p by value: callers pass the same point as p and out.)
    bool project(Vec3 p, Label label, Vec3& out) const;
    std::size_t size() const { return bins_.size(); }
    std::size_t cells_built() const { return cells_.size(); }
    std::size_t triangles_read() const { return tris_.size(); }

private:
    uint64_t cell_key(int64_t i, int64_t j, int64_t k) const;
    void cell_range(const Triangle& t, int32_t r[6]) const;
    const std::vector<int32_t>& cell(int64_t i, int64_t j, int64_t k) const;
    int32_t triangle(int64_t id) const;  // index into tris_, reading it on first use
    struct Ball {
        Vec3 c;
        double r;
    };

    Source source_;
    std::vector<std::pair<uint64_t, int64_t>> bins_;  // sorted (cell of the grown box's low corner, id)
    int span_ = 0;                                    // largest extent of a grown box, in cells
    mutable std::vector<Triangle> tris_;              // triangles read so far
    mutable std::vector<Ball> balls_;                 // ... and a ball around each (skips far ones cheaply)
    mutable uint64_t last_key_ = ~uint64_t(0);        // the last cell looked up (queries come in runs)
    mutable const std::vector<int32_t>* last_cell_ = nullptr;
    mutable std::unordered_map<int64_t, int32_t> read_;  // id -> index in tris_
    mutable std::unordered_map<uint64_t, std::vector<int32_t>> cells_;
    Vec3 origin_;
    double h_ = 1, reach_ = 0;
};

}  // namespace strata::improve
