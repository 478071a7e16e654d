// A scalar field over space: negative inside, positive outside, |value| a
// distance (or, under a velocity, an arrival time) from the zero set.
// Implicit primitives, meshes, compositions and velocity-warped fields all
// implement this one interface.
#pragma once
#include <memory>
#include <vector>

#include "runtime/grid.h"
#include "runtime/vec3.h"

namespace strata {

class Field {
public:
    virtual ~Field() = default;
    // Value at one point. Grid-based fields interpolate their samples.
    virtual double eval(const Vec3& p) const = 0;
    // A box that contains the zero set and the inside (may be infinite, e.g. a plane).
    virtual Box bounds() const = 0;
    // Values at every vertex of `grid`, at least correct for |value| <= band
    // (beyond it a value of the right sign and magnitude >= band is enough).
    // The default evaluates eval() at every vertex in parallel; mesh and
    // velocity fields override it with narrow band + fast marching.
    virtual void sample(const Grid& grid, double band, std::vector<float>& out) const;
};

using FieldPtr = std::shared_ptr<const Field>;

}  // namespace strata
