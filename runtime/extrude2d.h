// 2D_EXTRUDE (paper §5.2, the tree roots): a greyscale sketch whose dark
// pixels (luminance < threshold) are inside, turned into a 2D signed
// distance (exact EDT, runtime/distance_transform_2d.h) scaled to world
// units and extruded along an axis over a height range.
//
// Frame: the image is `size` world units wide, centred on `center` in the
// plane perpendicular to `axis`. Image x runs along +u and image up along +v:
//   axis z: (u, v) = (x, y);  axis y: (u, v) = (x, -z) (a plan view, looking
//   down);  axis x: (u, v) = (y, z).
// Along the axis the solid spans [center[axis] + lo, center[axis] + hi].
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "runtime/field.h"
#include "runtime/image_io.h"

namespace strata {

struct Extrude2DOptions {
    double size = 1.0;       // world width of the whole image
    double threshold = 0.5;  // luminance in [0, 1] below which a pixel is inside
    int axis = 1;            // 0 = x, 1 = y, 2 = z
    double lo = -0.5, hi = 0.5;  // extent along the axis, relative to center
    Vec3 center{0, 0, 0};
};

class Extrude2DField final : public Field {
public:
    // Throws RuntimeError(BadInput) naming `name` for bad options or an image
    // without a single inside pixel.
    Extrude2DField(const GrayImage& image, const std::string& name, const Extrude2DOptions& options);
    double eval(const Vec3& p) const override;
    Box bounds() const override { return bounds_; }
    // The 2D signed distance at in-plane coordinates (u, v), world units.
    double distance_2d(double u, double v) const;
    double pixel_size() const { return pixel_; }

private:
    Extrude2DOptions opt_;
    int w_ = 0, h_ = 0;        // padded lattice (image + 1 outside pixel all round)
    double pixel_ = 1;
    double u0_ = 0, v0_ = 0;   // world (u, v) of padded pixel (0, 0)'s centre; v decreases with the row
    std::vector<float> sd_;    // padded, in world units
    Box bounds_;
};

std::shared_ptr<const Extrude2DField> make_extrude2d(const std::string& path, const Extrude2DOptions& options = {});

}  // namespace strata
