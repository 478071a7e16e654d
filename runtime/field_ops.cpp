#include "runtime/field_ops.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "runtime/errors.h"

namespace strata {
namespace {

void require_fields(const char* op, const std::vector<FieldPtr>& fields) {
    if (fields.empty()) throw RuntimeError(ErrorKind::BadInput, std::string(op) + " needs at least one distance field");
    for (const auto& f : fields)
        if (!f) throw RuntimeError(ErrorKind::Internal, std::string(op) + ": a null field");
}

// min or max of N fields. sample() combines the children's samples so each
// child can use its own fast path (mesh narrow band, fast marching, ...).
template <bool kMin>
class Extremum : public Field {
public:
    explicit Extremum(std::vector<FieldPtr> fields) : fields_(std::move(fields)) {}
    double eval(const Vec3& p) const override {
        double v = fields_[0]->eval(p);
        for (std::size_t i = 1; i < fields_.size(); ++i) {
            double w = fields_[i]->eval(p);
            v = kMin ? std::min(v, w) : std::max(v, w);
        }
        return v;
    }
    Box bounds() const override {
        Box b = fields_[0]->bounds();
        for (std::size_t i = 1; i < fields_.size(); ++i) {
            Box c = fields_[i]->bounds();
            if (kMin) {
                b.extend(c);
            } else {
                b = Box::intersect(b, c);
            }
        }
        return b;
    }
    void sample(const Grid& grid, double band, std::vector<float>& out) const override {
        fields_[0]->sample(grid, band, out);
        std::vector<float> other;
        for (std::size_t i = 1; i < fields_.size(); ++i) {
            fields_[i]->sample(grid, band, other);
            for (std::size_t k = 0; k < out.size(); ++k) out[k] = kMin ? std::min(out[k], other[k]) : std::max(out[k], other[k]);
        }
    }

private:
    std::vector<FieldPtr> fields_;
};

class Difference : public Field {
public:
    Difference(FieldPtr a, FieldPtr b) : a_(std::move(a)), b_(std::move(b)) {}
    double eval(const Vec3& p) const override { return std::max(a_->eval(p), -b_->eval(p)); }
    Box bounds() const override { return a_->bounds(); }
    void sample(const Grid& grid, double band, std::vector<float>& out) const override {
        std::vector<float> other;
        a_->sample(grid, band, out);
        b_->sample(grid, band, other);
        for (std::size_t k = 0; k < out.size(); ++k) out[k] = std::max(out[k], -other[k]);
    }

private:
    FieldPtr a_, b_;
};

class Scale : public Field {
public:
    Scale(FieldPtr f, double s) : f_(std::move(f)), s_(s) {}
    double eval(const Vec3& p) const override { return s_ * f_->eval(p / s_); }
    Box bounds() const override {
        Box b = f_->bounds();
        if (b.empty()) return b;
        return {b.lo * s_, b.hi * s_};
    }
    // The child sampled on the lattice scaled by 1/s is the same set of points.
    void sample(const Grid& grid, double band, std::vector<float>& out) const override {
        Grid g = grid;
        g.origin = grid.origin / s_;
        g.h = grid.h / s_;
        f_->sample(g, band / s_, out);
        for (float& v : out) v = static_cast<float>(v * s_);
    }

private:
    FieldPtr f_;
    double s_;
};

class Translate : public Field {
public:
    Translate(FieldPtr f, Vec3 t) : f_(std::move(f)), t_(t) {}
    double eval(const Vec3& p) const override { return f_->eval(p - t_); }
    Box bounds() const override {
        Box b = f_->bounds();
        if (b.empty()) return b;
        return {b.lo + t_, b.hi + t_};  // infinities stay infinite
    }
    void sample(const Grid& grid, double band, std::vector<float>& out) const override {
        Grid g = grid;
        g.origin = grid.origin - t_;
        f_->sample(g, band, out);
    }

private:
    FieldPtr f_;
    Vec3 t_;
};

class Rotate : public Field {
public:
    Rotate(FieldPtr f, Vec3 axis, double radians) : f_(std::move(f)), axis_(axis), radians_(radians) {}
    // The rotated field at p is the original at p rotated back.
    double eval(const Vec3& p) const override { return f_->eval(rotate_vector(p, axis_, -radians_)); }
    Box bounds() const override {
        Box b = f_->bounds();
        if (b.empty()) return b;
        if (!b.finite()) return Box::infinite();
        Box r;
        for (int c = 0; c < 8; ++c) {
            Vec3 corner{(c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z};
            r.extend(rotate_vector(corner, axis_, radians_));
        }
        return r;
    }

private:
    FieldPtr f_;
    Vec3 axis_;
    double radians_;
};

class Offset : public Field {
public:
    Offset(FieldPtr f, double d) : f_(std::move(f)), d_(d) {}
    double eval(const Vec3& p) const override { return f_->eval(p) - d_; }
    Box bounds() const override {
        Box b = f_->bounds();
        if (b.empty() || d_ <= 0) return b;
        return b.grown(d_);
    }
    void sample(const Grid& grid, double band, std::vector<float>& out) const override {
        f_->sample(grid, band + std::fabs(d_), out);
        for (float& v : out) v = static_cast<float>(v - d_);
    }

private:
    FieldPtr f_;
    double d_;
};

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace

Vec3 rotate_vector(const Vec3& v, const Vec3& k, double radians) {
    double c = std::cos(radians), s = std::sin(radians);
    return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

FieldPtr make_union(std::vector<FieldPtr> fields) {
    require_fields("union", fields);
    if (fields.size() == 1) return fields[0];
    return std::make_shared<Extremum<true>>(std::move(fields));
}

FieldPtr make_intersection(std::vector<FieldPtr> fields) {
    require_fields("intersection", fields);
    if (fields.size() == 1) return fields[0];
    return std::make_shared<Extremum<false>>(std::move(fields));
}

FieldPtr make_difference(FieldPtr f1, FieldPtr f2) {
    require_fields("difference", {f1, f2});
    return std::make_shared<Difference>(std::move(f1), std::move(f2));
}

FieldPtr make_scale(FieldPtr f, double factor) {
    require_fields("scale", {f});
    if (!(factor > 0) || !std::isfinite(factor))
        throw RuntimeError(ErrorKind::BadInput, "scale: factor must be a positive number, got " + num(factor));
    if (factor == 1.0) return f;
    return std::make_shared<Scale>(std::move(f), factor);
}

FieldPtr make_translate(FieldPtr f, Vec3 offset) {
    require_fields("translate", {f});
    if (!std::isfinite(offset.x) || !std::isfinite(offset.y) || !std::isfinite(offset.z))
        throw RuntimeError(ErrorKind::BadInput, "translate: offset must be finite");
    if (offset == Vec3{0, 0, 0}) return f;
    return std::make_shared<Translate>(std::move(f), offset);
}

FieldPtr make_rotate(FieldPtr f, Vec3 axis, double angle_degrees) {
    require_fields("rotate", {f});
    if (!std::isfinite(angle_degrees))
        throw RuntimeError(ErrorKind::BadInput, "rotate: angle must be a finite number of degrees");
    double l = length(axis);
    if (!(l > 0) || !std::isfinite(l))
        throw RuntimeError(ErrorKind::BadInput, "rotate: axis must be a non-zero vector");
    if (angle_degrees == 0.0) return f;
    return std::make_shared<Rotate>(std::move(f), axis / l, angle_degrees * std::numbers::pi / 180.0);
}

FieldPtr make_offset(FieldPtr f, double distance) {
    require_fields("offset", {f});
    if (!std::isfinite(distance))
        throw RuntimeError(ErrorKind::BadInput, "offset: distance must be a finite number, got " + num(distance));
    if (distance == 0.0) return f;
    return std::make_shared<Offset>(std::move(f), distance);
}

}  // namespace strata
