// Interface velocity (paper §2.4, Figure 3): a field whose zero set is the
// base field's, and whose value is the arrival time T of a front leaving that
// zero set with speed F(p), |grad T| = 1/F, negative inside. Layers are ranges
// of T, so where F = 2 a layer is twice as thick.
//
// sample() solves for T on the requested lattice by fast marching from a band
// initialised at the base field's zero crossings. eval() interpolates a
// lattice computed once on first use over the base bounds grown (resolution
// from VelocityOptions). A constant speed F is exactly T = base / F.
#pragma once
#include <mutex>
#include <vector>

#include "runtime/field.h"

namespace strata {

struct VelocityOptions {
    int resolution = 64;  // cells along the longest axis of eval()'s internal lattice
    double grow = 0.25;   // that lattice covers the base bounds grown by this fraction of their longest side
    double min_speed = 1e-3;  // speeds below (including <= 0) are raised to this, with a warning
};

class VelocityField : public Field {
public:
    // Exactly one of `speed_field` (evaluated pointwise as F) or a constant.
    VelocityField(FieldPtr base, FieldPtr speed_field, double constant_speed, VelocityOptions options);

    double eval(const Vec3& p) const override;
    Box bounds() const override { return base_->bounds(); }
    void sample(const Grid& grid, double band, std::vector<float>& out) const override;

    const FieldPtr& base() const { return base_; }
    // Largest speed over the base bounds (grown): how far in space one unit of
    // T can reach, for growing lattices around exterior layers.
    double max_speed() const;

private:
    double speed_at(const Vec3& p) const;
    void build_internal() const;

    FieldPtr base_, speed_;
    double constant_;
    VelocityOptions options_;
    mutable std::once_flag internal_once_, max_once_;
    mutable FieldPtr internal_;  // GridField, or null when the bounds are infinite
    mutable double max_speed_ = 1.0;
};

// Returns `base` itself for speed 1. Throws RuntimeError(BadInput) for a
// speed that is not a positive finite number.
FieldPtr make_velocity_field(FieldPtr base, double speed, VelocityOptions options = {});
FieldPtr make_velocity_field(FieldPtr base, FieldPtr speed, VelocityOptions options = {});

// How far in space one unit of a field's value can reach: max_speed() for a
// velocity field, 1 for anything else (distances).
double spatial_reach(const Field& f);
// Whether f's values are arrival times of a velocity (layer thicknesses in
// time, not distance).
bool is_velocity_field(const Field& f);

// The arrival time T on `grid` from the zero set of sampled values `phi`, with
// per-vertex speeds (null: F = 1, plain re-distancing), correct for |T| <= limit.
void arrival_time(const Grid& grid, const std::vector<float>& phi, const std::vector<float>* speed, double limit,
                  std::vector<float>& out);

}  // namespace strata
