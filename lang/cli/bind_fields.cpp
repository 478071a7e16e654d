// Field, substance and material built-ins -> runtime objects, by name.
// Each case reads the parameters the built-in table declares (lang/builtins.cpp);
// the evaluator has already checked types, bounds and defaults.
#include "lang/cli/bind_fields.h"

#include <algorithm>
#include <cmath>

#include "lang/builtins.h"
#include "lang/cli/bind_native.h"
#include "lang/cli/bind_support.h"
#include "runtime/convex_hull.h"
#include "runtime/extrude2d.h"
#include "runtime/field_export.h"
#include "runtime/field_ops.h"
#include "runtime/implicit_fields.h"
#include "runtime/mesh_io.h"
#include "runtime/mesh_sdf.h"
#include "runtime/noise.h"
#include "runtime/painted_speed.h"
#include "runtime/procedural_substances.h"
#include "runtime/velocity_field.h"

namespace strata::cli {
namespace {

using lang::DValue;
using lang::Node;

double num(const Node& n, const char* key) { return n.arg(key)->as_number(); }
Vec3 vec(const Node& n, const char* key) {
    const auto& a = std::get<std::array<double, 3>>(n.arg(key)->data);
    return {a[0], a[1], a[2]};
}
const std::string& str(const Node& n, const char* key) { return std::get<std::string>(n.arg(key)->data); }

// distance_field_1 .. distance_field_N of a variadic call, in order.
std::vector<const DValue*> numbered(const Node& n, const std::string& stem) {
    std::vector<const DValue*> out;
    for (int i = 1;; ++i) {
        const DValue* v = n.arg(stem + "_" + std::to_string(i));
        if (!v) break;
        out.push_back(v);
    }
    return out;
}

bool lang_is_builtin(const Node& node) { return lang::find_builtin(node.builtin) != nullptr; }

[[noreturn]] void not_native(const DValue& value, const std::string& name) {
    throw BindError(value.range, "'" + name + "' is not a built-in nor a script C++ function", 70);
}

}  // namespace

FieldPtr FieldBinder::field(const DValue& value, const Node& owner) {
    (void)owner;
    if (native_ && native_->is_native(value)) return native_->scalar_field(value);
    const Node& node = require_node(value, "distance field");
    if (!lang_is_builtin(node)) not_native(value, node.builtin);
    auto it = cache_.find(&node);
    if (it != cache_.end()) return it->second;
    FieldPtr f = guarded(node.range, [&] { return build(node); });
    f = with_velocity(std::move(f), node, node.range);
    cache_.emplace(&node, f);
    return f;
}

FieldPtr FieldBinder::build(const Node& n) {
    const std::string& b = n.builtin;
    if (b == "sphere") return make_sphere(vec(n, "center"), num(n, "radius"));
    if (b == "box") return make_box(vec(n, "center"), vec(n, "size"));
    if (b == "cylinder") return make_cylinder(vec(n, "center"), vec(n, "axis"), num(n, "radius"), num(n, "height"));
    if (b == "torus")
        return make_torus(vec(n, "center"), vec(n, "axis"), num(n, "major_radius"), num(n, "minor_radius"));
    if (b == "plane") return make_plane(vec(n, "point"), vec(n, "normal"));
    if (b == "capsule") return make_capsule(vec(n, "a"), vec(n, "b"), num(n, "radius"));
    if (b == "superellipsoid") return make_superellipsoid(vec(n, "center"), vec(n, "radii"), vec(n, "exponents"));
    if (b == "surface_mesh") return make_mesh_field(str(n, "file"));
    if (b == "convex_hull") {
        const std::string& file = str(n, "file");
        return make_mesh_field(convex_hull(read_mesh(file), file + " (convex hull)"), file + " (convex hull)");
    }
    if (b == "2D_EXTRUDE") {
        Extrude2DOptions o;
        Vec3 axis = vec(n, "axis");
        o.axis = std::abs(axis.x) >= std::abs(axis.y) && std::abs(axis.x) >= std::abs(axis.z) ? 0
                 : std::abs(axis.y) >= std::abs(axis.z)                                        ? 1
                                                                                               : 2;
        double sign = axis[o.axis] < 0 ? -1.0 : 1.0;
        o.lo = sign > 0 ? 0.0 : -num(n, "height");
        o.hi = sign > 0 ? num(n, "height") : 0.0;
        o.threshold = num(n, "threshold");
        o.size = num(n, "size");
        return make_extrude2d(str(n, "file"), o);
    }
    if (b == "union" || b == "intersection") {
        std::vector<FieldPtr> parts;
        for (const DValue* v : numbered(n, "distance_field")) parts.push_back(field(*v, n));
        return b == "union" ? make_union(std::move(parts)) : make_intersection(std::move(parts));
    }
    if (b == "difference") return make_difference(field(*n.arg("distance_field_1"), n), field(*n.arg("distance_field_2"), n));
    if (b == "scale") return make_scale(field(*n.arg("distance_field"), n), num(n, "factor"));
    if (b == "translate") return make_translate(field(*n.arg("distance_field"), n), vec(n, "offset"));
    if (b == "rotate") return make_rotate(field(*n.arg("distance_field"), n), vec(n, "axis"), num(n, "angle"));
    if (b == "offset") return make_offset(field(*n.arg("distance_field"), n), num(n, "distance"));
    if (b == "noise")
        return make_noise_field(num(n, "scale"), num(n, "amplitude"), num(n, "offset"),
                                static_cast<std::uint64_t>(num(n, "seed")));
    if (b == "turbulence")
        return make_turbulence_field(num(n, "scale"), num(n, "amplitude"), static_cast<int>(num(n, "octaves")),
                                     num(n, "offset"), static_cast<std::uint64_t>(num(n, "seed")));
    if (b == "from_volume_surface")
        throw BindError(n.range, "from_volume_surface can only be the distance_field of a volume", 65,
                        "write volume { distance_field = from_volume_surface { volume = ... } layers = { ... } }");
    throw BindError(n.range, "'" + b + "' cannot be used as a distance field", 65);
}

FieldPtr FieldBinder::speed(const DValue& value, const Node& owner, const FieldPtr& base) {
    if (native_ && native_->is_native(value)) return native_->scalar_field(value);
    const Node& n = require_node(value, "velocity");
    if (n.builtin != "painted") return field(value, owner);
    // Painted on the surface mesh this velocity belongs to (Figure 3a).
    auto* mesh = dynamic_cast<const MeshField*>(base.get());
    if (!mesh)
        throw BindError(where(value, owner), "a painted velocity needs a surface_mesh to read its colours from", 65,
                        "write it as surface_mesh { file = ... velocity = painted { ... } }");
    const std::string& a = str(n, "attribute");
    PaintedAttribute attribute = a == "quality" ? PaintedAttribute::Quality
                                 : a == "red"   ? PaintedAttribute::Red
                                 : a == "green" ? PaintedAttribute::Green
                                 : a == "blue"  ? PaintedAttribute::Blue
                                                : PaintedAttribute::Gray;
    return guarded(where(value, owner), [&] {
        return make_painted_speed(mesh->mesh(), str(owner, "file"), attribute, num(n, "min"), num(n, "max"));
    });
}

FieldPtr FieldBinder::with_velocity(FieldPtr base, const Node& node, const lang::SourceRange& range) {
    const DValue* v = node.arg("velocity");
    if (!v) return base;
    if (v->is_number()) {
        double s = v->as_number();
        if (!(s > 0)) throw BindError(where(*v, node), "velocity must be positive, got " + std::to_string(s), 65);
        if (s == 1.0) return base;
        return guarded(range, [&] { return make_velocity_field(std::move(base), s); });
    }
    FieldPtr s = speed(*v, node, base);
    return guarded(range, [&] { return make_velocity_field(std::move(base), s); });
}

MaterialId FieldBinder::material(const Node& node) {
    auto it = ids_.find(&node);
    if (it != ids_.end()) return it->second;
    Material m;
    m.name = node.arg("name") ? str(node, "name") : node.assigned_name;
    if (m.name.empty()) m.name = "material_" + std::to_string(materials_.size() + 1);
    m.color = vec(node, "color");
    m.density = num(node, "density");
    m.youngs_modulus = num(node, "youngs_modulus");
    m.poisson_ratio = num(node, "poisson_ratio");
    m.toughness = num(node, "toughness");
    m.shininess = num(node, "shininess");
    if (node.arg("accuracy")) m.accuracy = num(node, "accuracy");
    if (materials_.find(m.name) != kNoMaterial)
        throw BindError(node.range, "two different materials are named '" + m.name + "'", 65,
                        "give one of them another name = \"...\"");
    MaterialId id = materials_.add(m);
    ids_.emplace(&node, id);
    return id;
}

Substance FieldBinder::substance(const DValue& value, const Node& owner) {
    Substance s;
    if (std::holds_alternative<std::monostate>(value.data)) return s;  // nothing: air
    if (native_ && native_->is_native(value)) return native_->substance(value);
    const Node& n = require_node(value, "substance");
    if (n.builtin == "material") {
        s.material = material(n);
        return s;
    }
    auto materials_of = [&](const Node& node) {
        std::vector<MaterialId> ids;
        for (const DValue& item : std::get<lang::DList>(node.arg("materials")->data)) {
            Substance inner = substance(item, node);
            if (inner.is_procedural())
                throw BindError(where(item, node), "a procedural substance cannot contain another one yet", 65);
            ids.push_back(inner.material);
        }
        return ids;
    };
    if (n.builtin == "stripes") {
        s = guarded(n.range, [&] { return make_stripes(vec(n, "axis"), num(n, "period"), num(n, "offset"), materials_of(n)); });
        s.procedural_name = n.assigned_name.empty() ? "stripes" : n.assigned_name;
        return s;
    }
    if (n.builtin == "noise_threshold") {
        s = guarded(n.range, [&] {
            return make_noise_threshold(materials_of(n), num(n, "threshold"), num(n, "scale"),
                                        static_cast<std::uint64_t>(num(n, "seed")));
        });
        s.procedural_name = n.assigned_name.empty() ? "noise_threshold" : n.assigned_name;
        return s;
    }
    if (!lang_is_builtin(n)) not_native(value, n.builtin);
    throw BindError(where(value, owner), "'" + n.builtin + "' is not a substance", 65);
}

std::optional<int> FieldBinder::resolution_hint(const DValue& value) const {
    const Node* n = as_node(value);
    if (!n) return std::nullopt;
    if (const DValue* r = n->arg("resolution")) return static_cast<int>(r->as_number());
    return std::nullopt;
}

void dump_field(FieldBinder& binder, const DValue& value, const std::string& name, const std::string& path,
                const RunOptions& options) {
    if (value.type != lang::Type::DistanceField && value.type != lang::Type::Function)
        throw BindError(value.range, "--dump-field " + name + ": '" + name + "' is a " + lang::type_name(value.type) +
                                         ", not a distance field",
                        64);
    const Node* n = as_node(value);
    if (!n) throw BindError(value.range, "--dump-field " + name + ": cannot sample this value", 64);
    FieldPtr f = binder.field(value, *n);
    Box box = f->bounds();
    if (!box.finite())
        throw BindError(value.range, "--dump-field " + name + ": the field has no finite bounds to sample", 65);
    double margin = 0.1 * std::max({box.size().x, box.size().y, box.size().z});
    Grid grid = Grid::covering(box.grown(margin), options.resolution > 0 ? options.resolution : 64);
    std::vector<float> values;
    guarded(value.range, [&] {
        f->sample(grid, 1e30, values);
        write_field_vdb(path, grid, values, 3.0, name);
        return 0;
    });
}

}  // namespace strata::cli
