#include "runtime/extrude2d.h"

#include <algorithm>
#include <cmath>

#include "runtime/distance_transform_2d.h"
#include "runtime/errors.h"

namespace strata {
namespace {

// In-plane (u, v) and axial coordinate of p for the chosen axis (see header).
void plane_coords(const Vec3& p, int axis, double& u, double& v, double& w) {
    switch (axis) {
        case 0: u = p.y; v = p.z; w = p.x; break;
        case 1: u = p.x; v = -p.z; w = p.y; break;
        default: u = p.x; v = p.y; w = p.z; break;
    }
}

Vec3 from_plane(double u, double v, double w, int axis) {
    switch (axis) {
        case 0: return {w, u, v};
        case 1: return {u, w, -v};
        default: return {u, v, w};
    }
}

}  // namespace

Extrude2DField::Extrude2DField(const GrayImage& image, const std::string& name, const Extrude2DOptions& options)
    : opt_(options) {
    if (!(opt_.size > 0) || !std::isfinite(opt_.size))
        throw RuntimeError(ErrorKind::BadInput, name + ": size must be a positive number of world units");
    if (opt_.axis < 0 || opt_.axis > 2) throw RuntimeError(ErrorKind::BadInput, name + ": axis must be x, y or z");
    if (!(opt_.lo < opt_.hi)) throw RuntimeError(ErrorKind::BadInput, name + ": the height range is empty");
    if (image.width <= 0 || image.height <= 0) throw RuntimeError(ErrorKind::BadInput, name + ": the image has no pixels");
    w_ = image.width + 2;
    h_ = image.height + 2;
    pixel_ = opt_.size / image.width;
    std::vector<std::uint8_t> inside(static_cast<std::size_t>(w_) * h_, 0);
    bool any = false;
    int x0 = image.width, x1 = -1, y0 = image.height, y1 = -1;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            if (image.at(x, y) < opt_.threshold) {
                inside[static_cast<std::size_t>(y + 1) * w_ + x + 1] = 1;
                any = true;
                x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
            }
    if (!any)
        throw RuntimeError(ErrorKind::BadInput, name + ": no pixel is darker than the threshold " +
                                                    std::to_string(opt_.threshold) + ", so the shape is empty");
    std::vector<double> sd = signed_distance_2d(inside, w_, h_);
    sd_.resize(sd.size());
    for (std::size_t i = 0; i < sd.size(); ++i) sd_[i] = static_cast<float>(sd[i] * pixel_);

    double cu, cv, cw;
    plane_coords(opt_.center, opt_.axis, cu, cv, cw);
    // Image pixel (x, y) has its centre at u = left + (x + 1/2) p, v = top - (y + 1/2) p.
    const double left = cu - 0.5 * image.width * pixel_, top = cv + 0.5 * image.height * pixel_;
    u0_ = left - 0.5 * pixel_;  // padded pixel 0 is image pixel -1
    v0_ = top + 0.5 * pixel_;
    // Bounds: the inside pixels' squares, over the height range.
    Box b;
    b.extend(from_plane(left + x0 * pixel_, top - (y1 + 1) * pixel_, cw + opt_.lo, opt_.axis));
    b.extend(from_plane(left + (x1 + 1) * pixel_, top - y0 * pixel_, cw + opt_.hi, opt_.axis));
    bounds_ = b;
}

double Extrude2DField::distance_2d(double u, double v) const {
    // Continuous padded-lattice coordinates of (u, v).
    double fx = (u - u0_) / pixel_, fy = (v0_ - v) / pixel_;
    // Beyond the padded border everything is outside: distance to the clamped
    // point plus the value there (an upper bound that is exact far away).
    double cx = std::clamp(fx, 0.0, double(w_ - 1)), cy = std::clamp(fy, 0.0, double(h_ - 1));
    double extra = std::hypot(fx - cx, fy - cy) * pixel_;
    int ix = std::min(static_cast<int>(cx), w_ - 2), iy = std::min(static_cast<int>(cy), h_ - 2);
    double tx = cx - ix, ty = cy - iy;
    auto at = [&](int x, int y) { return double(sd_[static_cast<std::size_t>(y) * w_ + x]); };
    double value = (1 - ty) * ((1 - tx) * at(ix, iy) + tx * at(ix + 1, iy)) +
                   ty * ((1 - tx) * at(ix, iy + 1) + tx * at(ix + 1, iy + 1));
    return value + extra;
}

double Extrude2DField::eval(const Vec3& p) const {
    double u, v, w;
    plane_coords(p, opt_.axis, u, v, w);
    double cu, cv, cw;
    plane_coords(opt_.center, opt_.axis, cu, cv, cw);
    const double d = distance_2d(u, v);
    const double e = std::max(cw + opt_.lo - w, w - cw - opt_.hi);  // signed distance to the slab
    if (d <= 0 && e <= 0) return std::max(d, e);
    return std::hypot(std::max(d, 0.0), std::max(e, 0.0));
}

std::shared_ptr<const Extrude2DField> make_extrude2d(const std::string& path, const Extrude2DOptions& options) {
    return std::make_shared<const Extrude2DField>(read_gray_image(path), path, options);
}

}  // namespace strata
