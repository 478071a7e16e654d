// What the runtime builds a model from: an ordered precedence list of
// layered volumes (paper §2.1, §2.3) plus the material table.
//
// A layered volume is a field plus ranges of field values, each range holding
// one substance. Interior layers stack inward from the zero set in listed
// order (range [-t1, 0], [-t1-t2, -t1], ...), exterior layers outward
// ([0, t1], [t1, t1+t2], ...); `fill` extends an interior layer to -inf.
// A point gets the substance of the range holding it; outside every range,
// or in a `nothing` range, the volume gives no material and precedence falls
// through to the next volume.
#pragma once
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/field.h"
#include "runtime/material.h"

namespace strata {

// A material, air, or a procedural function from position to material.
struct Substance {
    MaterialId material = kNoMaterial;
    std::function<MaterialId(const Vec3&)> procedural;  // set for procedural substances
    std::string procedural_name;                        // for messages
    bool is_procedural() const { return static_cast<bool>(procedural); }
    MaterialId at(const Vec3& p) const { return procedural ? procedural(p) : material; }
};

struct LayerSpec {
    Substance substance;
    double thickness = 1.0;
    bool fill = false;  // interior only: takes the rest of the inside
    // How far (distance units) the adaptive mesher may let this layer's
    // boundaries stray from the sampled level sets where it keeps coarse
    // tets across them; 0 = always at the lattice spacing; < 0 = the
    // mesher's default.
    double accuracy = -1;
    // The caller's tag for messages about this layer (the CLI: which layer
    // of the script); -1 = none.
    int origin = -1;
};

struct LayerRange {
    double lo, hi;  // field values, lo < hi; may be +-inf
    Substance substance;
    double accuracy = -1;  // from LayerSpec
    int origin = -1;       // from LayerSpec: the caller's tag for messages about the layer
};

struct LayeredVolume {
    std::string name;  // for messages and --dump-field
    FieldPtr field;
    std::vector<LayerSpec> interior;  // from the surface inward
    std::vector<LayerSpec> exterior;  // from the surface outward
    std::optional<int> resolution;    // cells along the longest axis, if set
    // from_volume_surface (paper §2.3): the field is the distance to the
    // outer surface of volumes earlier in the precedence list, which keep
    // their materials inside it. Its level 0 and their surfaces, cut from
    // different samples, part by a hair here and there: as two interfaces
    // they would leave needle tets and slivers of air between the two. So
    // the first exterior layer also takes the values just below 0 (see
    // lattice_ranges): the earlier volumes win inside their own surfaces,
    // the layer fills whatever gap is left, and level 0 is never cut.
    bool wraps_inner = false;
    // How many volumes just before this one in the precedence list it wraps
    // (its inner scene). Where one of them has a value below its outermost
    // material level but gives no material there (its cavity, e.g. the
    // hollow inside a shell), that is inside the surface this volume wraps:
    // the mesher gives this volume no material there, gap or not.
    int wrapped = 0;

    // The ranges of field values the layers cover, sorted by lo.
    std::vector<LayerRange> ranges() const;
    // The ranges meshed on a lattice of spacing h: ranges(), but a wrapping
    // volume without interior layers has its first exterior layer reach
    // kWrapGapCells * h below 0 (outside the cavities of the volumes it
    // wraps: see `wrapped`).
    std::vector<LayerRange> lattice_ranges(double h) const;
    static constexpr double kWrapGapCells = 2.0;
    // Total thickness of the exterior stack (how far outside the field is needed).
    double exterior_thickness() const;
    // How far from the zero set the field must be right: the largest |bound|
    // of the finite ranges (the band to sample it with, before a margin).
    double depth_needed() const;
    // Substance at p, or nullptr when this volume gives no material there.
    const Substance* substance_for_value(double value) const;
};

struct Scene {
    std::vector<LayeredVolume> precedence;  // first volume that gives a material wins
    MaterialTable materials;

    // Material at a point, straight from the fields (no grid): the reference
    // labelling that tests compare meshes against.
    MaterialId label(const Vec3& p) const;
};

}  // namespace strata
