#include "runtime/painted_speed.h"

#include <algorithm>
#include <limits>

#include "runtime/errors.h"
#include "runtime/mesh_distance.h"

namespace strata {
namespace {

class PaintedSpeed final : public Field {
public:
    PaintedSpeed(const TriangleMesh& mesh, std::vector<double> attribute, double lo, double hi)
        : mesh_(mesh), attribute_(std::move(attribute)), lo_(lo), hi_(hi), distance_(mesh_) {}

    double eval(const Vec3& p) const override {
        MeshDistance::Closest c = distance_.closest(p);
        if (c.triangle < 0) return lo_;
        const auto& t = mesh_.triangles[c.triangle];
        Vec3 a = mesh_.vertices[t[0]], b = mesh_.vertices[t[1]], d = mesh_.vertices[t[2]];
        // Barycentric coordinates of the closest point (it lies on the triangle).
        Vec3 n = cross(b - a, d - a);
        double area2 = dot(n, n);
        double w0 = 1.0 / 3, w1 = 1.0 / 3, w2 = 1.0 / 3;
        if (area2 > 0) {
            w1 = dot(cross(c.point - a, d - a), n) / area2;
            w2 = dot(cross(b - a, c.point - a), n) / area2;
            w0 = 1.0 - w1 - w2;
        }
        double v = w0 * attribute_[t[0]] + w1 * attribute_[t[1]] + w2 * attribute_[t[2]];
        v = std::clamp(v, 0.0, 1.0);
        return lo_ + (hi_ - lo_) * v;
    }
    Box bounds() const override { return Box::infinite(); }

private:
    TriangleMesh mesh_;
    std::vector<double> attribute_;  // per vertex, in [0, 1]
    double lo_, hi_;
    MeshDistance distance_;
};

}  // namespace

FieldPtr make_painted_speed(const TriangleMesh& mesh, const std::string& name, PaintedAttribute attribute,
                            double min_speed, double max_speed) {
    std::vector<double> values(mesh.num_vertices());
    if (attribute == PaintedAttribute::Quality) {
        if (!mesh.has_quality())
            throw RuntimeError(ErrorKind::BadInput,
                               name + ": no per-vertex quality to read the painted velocity from (PLY 'quality' "
                                      "property); use attribute = red, green, blue or gray for vertex colours");
        // Quality has no fixed range: normalise to [0, 1] over the mesh.
        auto [lo, hi] = std::minmax_element(mesh.quality.begin(), mesh.quality.end());
        double span = *hi - *lo;
        for (std::size_t i = 0; i < values.size(); ++i) values[i] = span > 0 ? (mesh.quality[i] - *lo) / span : 0.0;
    } else {
        if (!mesh.has_colors())
            throw RuntimeError(ErrorKind::BadInput,
                               name + ": no vertex colours to read the painted velocity from; paint the mesh "
                                      "(OBJ 'v x y z r g b', PLY red/green/blue) or use attribute = quality");
        for (std::size_t i = 0; i < values.size(); ++i) {
            const Vec3& c = mesh.colors[i];
            switch (attribute) {
            case PaintedAttribute::Red: values[i] = c.x; break;
            case PaintedAttribute::Green: values[i] = c.y; break;
            case PaintedAttribute::Blue: values[i] = c.z; break;
            default: values[i] = 0.299 * c.x + 0.587 * c.y + 0.114 * c.z; break;
            }
        }
    }
    if (!(min_speed > 0) || !(max_speed > 0))
        throw RuntimeError(ErrorKind::BadInput, name + ": painted velocity bounds must be positive");
    return std::make_shared<PaintedSpeed>(mesh, std::move(values), min_speed, max_speed);
}

}  // namespace strata
