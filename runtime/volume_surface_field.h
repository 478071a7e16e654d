// from_volume_surface (paper §2.3, Figure 2c): a signed distance field whose
// zero set is the outermost interface between material and no material of
// an inner scene. Cavities (no material, not reachable from outside) count
// as inside. The inner volumes keep their own materials: the binding layer
// composes precedence { inner volumes..., a volume with this field }.
//
// On a lattice: label each vertex material / none from the inner volumes'
// sampled values, flood-fill "none" from the lattice border (what it reaches
// is outside), place the interface on each inside-outside edge where the
// inner fields' linear interpolation leaves their material ranges, and
// re-distance by fast marching from the band around those crossings.
#pragma once
#include <mutex>
#include <vector>

#include "runtime/field.h"
#include "runtime/scene.h"

namespace strata {

struct VolumeSurfaceOptions {
    // Cells along the longest axis of the lattice eval() uses (sample() works
    // on the lattice it is given). 0: the largest resolution an inner volume
    // sets, else 64.
    int resolution = 0;
};

class VolumeSurfaceField : public Field {
public:
    VolumeSurfaceField(Scene inner, VolumeSurfaceOptions options);
    double eval(const Vec3& p) const override;
    // The inner volumes' bounds grown by their exterior layers.
    Box bounds() const override { return bounds_; }
    void sample(const Grid& grid, double band, std::vector<float>& out) const override;

private:
    Scene inner_;
    VolumeSurfaceOptions options_;
    Box bounds_;
    mutable std::once_flag once_;
    mutable FieldPtr internal_;
};

// Throws RuntimeError(BadInput) if the inner scene has no volume or no finite bounds.
FieldPtr make_volume_surface_field(const Scene& inner, const VolumeSurfaceOptions& options = {});

}  // namespace strata
