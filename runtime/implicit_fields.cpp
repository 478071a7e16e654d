// Closed-form signed distances to the implicit primitives (the capped
// cylinder, box and torus follow the standard constructions: distance to the
// boundary of a product/revolved shape from per-axis distances).
#include "runtime/implicit_fields.h"

#include <cmath>
#include <sstream>
#include <string>

#include "runtime/errors.h"

namespace strata {
namespace {

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

void require_positive(const char* shape, const char* what, double v) {
    if (!(v > 0) || !std::isfinite(v))
        throw RuntimeError(ErrorKind::BadInput,
                           std::string(shape) + ": " + what + " must be a positive number, got " + num(v));
}

void require_finite(const char* shape, const char* what, const Vec3& v) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
        throw RuntimeError(ErrorKind::BadInput, std::string(shape) + ": " + what + " must be finite");
}

Vec3 require_direction(const char* shape, const char* what, const Vec3& v) {
    require_finite(shape, what, v);
    double l = length(v);
    if (!(l > 0))
        throw RuntimeError(ErrorKind::BadInput, std::string(shape) + ": " + what +
                                                    " must be a non-zero vector, got { 0 0 0 }");
    return v / l;
}

// Half extents of a disc of radius r whose normal is the unit vector a.
Vec3 disc_extent(const Vec3& a, double r) {
    auto e = [&](double ai) { return r * std::sqrt(std::max(0.0, 1.0 - ai * ai)); };
    return {e(a.x), e(a.y), e(a.z)};
}

class Sphere : public Field {
public:
    Sphere(Vec3 c, double r) : c_(c), r_(r) {}
    double eval(const Vec3& p) const override { return length(p - c_) - r_; }
    Box bounds() const override { return Box{c_, c_}.grown(r_); }

private:
    Vec3 c_;
    double r_;
};

class BoxField : public Field {
public:
    BoxField(Vec3 c, Vec3 half) : c_(c), half_(half) {}
    double eval(const Vec3& p) const override {
        Vec3 q{std::fabs(p.x - c_.x) - half_.x, std::fabs(p.y - c_.y) - half_.y, std::fabs(p.z - c_.z) - half_.z};
        double outside = length(cwise_max(q, Vec3{0, 0, 0}));
        double inside = std::min(std::max({q.x, q.y, q.z}), 0.0);
        return outside + inside;
    }
    Box bounds() const override { return {c_ - half_, c_ + half_}; }

private:
    Vec3 c_, half_;
};

class Cylinder : public Field {
public:
    Cylinder(Vec3 c, Vec3 axis, double r, double height) : c_(c), a_(axis), r_(r), hh_(height / 2) {}
    double eval(const Vec3& p) const override {
        Vec3 d = p - c_;
        double along = dot(d, a_);
        double radial = length(d - a_ * along);
        double qx = radial - r_, qy = std::fabs(along) - hh_;
        double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
        return outside + std::min(std::max(qx, qy), 0.0);
    }
    Box bounds() const override {
        Vec3 e = disc_extent(a_, r_) + Vec3{std::fabs(a_.x), std::fabs(a_.y), std::fabs(a_.z)} * hh_;
        return {c_ - e, c_ + e};
    }

private:
    Vec3 c_, a_;
    double r_, hh_;
};

class Torus : public Field {
public:
    Torus(Vec3 c, Vec3 axis, double big, double small) : c_(c), a_(axis), R_(big), r_(small) {}
    double eval(const Vec3& p) const override {
        Vec3 d = p - c_;
        double along = dot(d, a_);
        double radial = length(d - a_ * along);
        return std::hypot(radial - R_, along) - r_;
    }
    Box bounds() const override {
        // The core circle's extent plus the tube radius in every direction.
        Vec3 e = disc_extent(a_, R_) + Vec3{r_, r_, r_};
        return {c_ - e, c_ + e};
    }

private:
    Vec3 c_, a_;
    double R_, r_;
};

class Plane : public Field {
public:
    Plane(Vec3 p, Vec3 n) : p_(p), n_(n) {}
    double eval(const Vec3& p) const override { return dot(p - p_, n_); }
    Box bounds() const override { return Box::infinite(); }

private:
    Vec3 p_, n_;
};

class Capsule : public Field {
public:
    Capsule(Vec3 a, Vec3 b, double r) : a_(a), b_(b), r_(r) {}
    double eval(const Vec3& p) const override {
        Vec3 ab = b_ - a_;
        double len2 = dot(ab, ab);
        double t = len2 > 0 ? std::clamp(dot(p - a_, ab) / len2, 0.0, 1.0) : 0.0;
        return length(p - (a_ + ab * t)) - r_;
    }
    Box bounds() const override {
        Box b{cwise_min(a_, b_), cwise_max(a_, b_)};
        return b.grown(r_);
    }

private:
    Vec3 a_, b_;
    double r_;
};

// Superellipsoid g(d) = sum_i |d_i / r_i|^e_i (d = p - c); the surface is
// g = 1. Along the ray from the centre through p, g(s d) increases with s, so
// the ray meets the surface once, at q = c + s* d with g(s* d) = 1 (closed
// form when the exponents are equal, bisection otherwise). The value is the
// signed offset of p from the tangent plane at q: (p - q) . n(q), i.e. the
// distance along the ray times the cosine between the ray and the normal.
// That is zero on the surface with gradient n there (|grad| = 1), exact for
// spheres, and a close under/over-estimate of the true distance nearby. For
// grazing rays on very flat or pointed shapes the cosine is floored at 0.25
// so the value never shrinks below a quarter of the ray distance.
class Superellipsoid : public Field {
public:
    Superellipsoid(Vec3 c, Vec3 r, Vec3 e) : c_(c), r_(r), e_(e) {}

    double eval(const Vec3& p) const override {
        Vec3 d = p - c_;
        double len = length(d);
        if (len == 0) return -std::min({r_.x, r_.y, r_.z});
        double s = surface_scale(d);  // q = c + s d lies on the surface
        Vec3 q = d * s;               // relative to the centre
        Vec3 n = normal_at(q);
        double ray = len * (1.0 - s);  // p - q along the ray, signed (+ outside)
        double cosine = std::fabs(dot(n, d / len));
        // Guard grazing rays (very flat or pointy shapes): never inflate by more than 4x.
        cosine = std::max(cosine, 0.25);
        return ray * cosine;
    }
    Box bounds() const override { return {c_ - r_, c_ + r_}; }

private:
    double g(const Vec3& d) const {
        return std::pow(std::fabs(d.x / r_.x), e_.x) + std::pow(std::fabs(d.y / r_.y), e_.y) +
               std::pow(std::fabs(d.z / r_.z), e_.z);
    }
    // s with g(s d) = 1; g(s d) is increasing in s.
    double surface_scale(const Vec3& d) const {
        if (e_.x == e_.y && e_.y == e_.z) return std::pow(g(d), -1.0 / e_.x);  // homogeneous of degree e
        double lo = 0, hi = 1;
        while (g(d * hi) < 1) hi *= 2;
        for (int it = 0; it < 60; ++it) {
            double mid = 0.5 * (lo + hi);
            (g(d * mid) < 1 ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi);
    }
    Vec3 normal_at(const Vec3& q) const {
        auto comp = [](double x, double r, double e) {
            double u = std::fabs(x / r);
            return (x < 0 ? -1.0 : 1.0) * e * std::pow(u, e - 1) / r;
        };
        Vec3 grad{comp(q.x, r_.x, e_.x), comp(q.y, r_.y, e_.y), comp(q.z, r_.z, e_.z)};
        Vec3 n = normalize(grad);
        if (length(n) == 0) return normalize(q);
        return n;
    }

    Vec3 c_, r_, e_;
};

}  // namespace

FieldPtr make_sphere(Vec3 center, double radius) {
    require_finite("sphere", "center", center);
    require_positive("sphere", "radius", radius);
    return std::make_shared<Sphere>(center, radius);
}

FieldPtr make_box(Vec3 center, Vec3 size) {
    require_finite("box", "center", center);
    require_positive("box", "size x", size.x);
    require_positive("box", "size y", size.y);
    require_positive("box", "size z", size.z);
    return std::make_shared<BoxField>(center, size * 0.5);
}

FieldPtr make_cylinder(Vec3 center, Vec3 axis, double radius, double height) {
    require_finite("cylinder", "center", center);
    Vec3 a = require_direction("cylinder", "axis", axis);
    require_positive("cylinder", "radius", radius);
    require_positive("cylinder", "height", height);
    return std::make_shared<Cylinder>(center, a, radius, height);
}

FieldPtr make_torus(Vec3 center, Vec3 axis, double major_radius, double minor_radius) {
    require_finite("torus", "center", center);
    Vec3 a = require_direction("torus", "axis", axis);
    require_positive("torus", "major_radius", major_radius);
    require_positive("torus", "minor_radius", minor_radius);
    return std::make_shared<Torus>(center, a, major_radius, minor_radius);
}

FieldPtr make_plane(Vec3 point, Vec3 normal) {
    require_finite("plane", "point", point);
    return std::make_shared<Plane>(point, require_direction("plane", "normal", normal));
}

FieldPtr make_capsule(Vec3 a, Vec3 b, double radius) {
    require_finite("capsule", "a", a);
    require_finite("capsule", "b", b);
    require_positive("capsule", "radius", radius);
    return std::make_shared<Capsule>(a, b, radius);
}

FieldPtr make_superellipsoid(Vec3 center, Vec3 radii, Vec3 exponents) {
    require_finite("superellipsoid", "center", center);
    require_positive("superellipsoid", "radii x", radii.x);
    require_positive("superellipsoid", "radii y", radii.y);
    require_positive("superellipsoid", "radii z", radii.z);
    require_positive("superellipsoid", "exponents x", exponents.x);
    require_positive("superellipsoid", "exponents y", exponents.y);
    require_positive("superellipsoid", "exponents z", exponents.z);
    return std::make_shared<Superellipsoid>(center, radii, exponents);
}

}  // namespace strata
