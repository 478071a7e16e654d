#include "lang/desugar.h"

#include <optional>

namespace strata::lang {
namespace {

const NodePtr* node_of(const DValue* v) { return v ? std::get_if<NodePtr>(&v->data) : nullptr; }

// A copy of `layer` without its velocity.
DValue strip_velocity(const DValue& layer) {
    auto copy = std::make_shared<Node>(*std::get<NodePtr>(layer.data));
    copy->args.erase("velocity");
    DValue out = layer;
    out.data = NodePtr(copy);
    return out;
}

// The base field with its velocity replaced by `velocity`. A field without a
// velocity parameter of its own (a script C++ function) is wrapped in a
// zero offset, which carries the velocity without moving the surface.
std::optional<DValue> with_velocity(const DValue& field, const DValue& velocity, DiagnosticEngine& diags) {
    const NodePtr* n = node_of(&field);
    if (n && *n && (*n)->arg("velocity")) {
        const DValue& old = *(*n)->arg("velocity");
        if (old.range.valid()) {
            auto& d = diags.error(velocity.range, "velocity given both on this layer and on its distance field");
            d.notes.push_back({old.range, "the distance field's velocity is given here"});
            return std::nullopt;
        }
        auto copy = std::make_shared<Node>(**n);
        copy->args["velocity"] = velocity;
        copy->assigned_name.clear();  // a different value than the named one
        DValue out = field;
        out.data = NodePtr(copy);
        return out;
    }
    auto wrap = std::make_shared<Node>();
    wrap->builtin = "offset";
    wrap->type = Type::DistanceField;
    wrap->range = field.range;
    wrap->args["distance_field"] = field;
    DValue zero;
    zero.type = Type::Float;
    zero.data = 0.0;
    wrap->args["distance"] = zero;
    wrap->args["velocity"] = velocity;
    DValue out;
    out.type = Type::DistanceField;
    out.data = NodePtr(wrap);
    out.range = field.range;
    return out;
}

}  // namespace

NodePtr desugar_layer_velocities(const NodePtr& volume, DiagnosticEngine& diags) {
    const DValue* layers_v = volume->arg("layers");
    const DValue* field_v = volume->arg("distance_field");
    if (!layers_v || !field_v) return volume;
    const DList* layers = std::get_if<DList>(&layers_v->data);
    if (!layers || layers->empty()) return volume;

    auto velocity_of = [](const DValue& layer) -> const DValue* {
        const NodePtr* n = node_of(&layer);
        return n && *n ? (*n)->arg("velocity") : nullptr;
    };
    bool any = false;
    for (auto& l : *layers) any = any || velocity_of(l);
    if (!any) return volume;

    // Split into groups: a new group starts at every layer (but the first) that sets a velocity.
    struct Group {
        std::vector<DValue> layers;
        const DValue* velocity = nullptr;
    };
    std::vector<Group> groups(1);
    groups[0].velocity = velocity_of((*layers)[0]);
    bool ok = true;
    for (std::size_t i = 0; i < layers->size(); ++i) {
        const DValue& l = (*layers)[i];
        const DValue* v = velocity_of(l);
        if (i > 0 && v) groups.push_back({{}, v});
        bool interior = std::get<NodePtr>(l.data)->builtin == "interior_layer";
        if (groups.size() > 1 && interior) {
            const DValue* start = groups.back().velocity;
            if (v) {
                auto& d = diags.error(v->range, "cannot desugar a velocity on an interior layer that is not the first layer");
                d.notes.push_back({SourceRange{}, "a per-layer velocity starts a volume grown outward from the outer surface "
                                                  "of the layers before it, so only exterior layers can follow it; "
                                                  "give the velocity to the distance field instead"});
            } else {
                auto& d = diags.error(l.range, "cannot desugar an interior layer that follows a layer with its own velocity");
                d.notes.push_back({start->range, "the velocity that starts a nested volume is given here"});
            }
            ok = false;
        }
        groups.back().layers.push_back(strip_velocity(l));
    }
    if (!ok) return nullptr;

    auto make_volume = [&](DValue field, std::vector<DValue> group_layers) {
        auto v = std::make_shared<Node>(*volume);  // keeps resolution / tets / mesher
        v->assigned_name.clear();
        v->args["distance_field"] = std::move(field);
        DValue ls = *layers_v;
        ls.data = DList(std::move(group_layers));
        v->args["layers"] = std::move(ls);
        return v;
    };

    DValue field = *field_v;
    if (groups[0].velocity) {
        auto f = with_velocity(field, *groups[0].velocity, diags);
        if (!f) return nullptr;
        field = *f;
    }
    std::shared_ptr<Node> inner = make_volume(field, groups[0].layers);
    for (std::size_t g = 1; g < groups.size(); ++g) {
        auto surface = std::make_shared<Node>();
        surface->builtin = "from_volume_surface";
        surface->type = Type::DistanceField;
        surface->range = volume->range;
        DValue vol;
        vol.type = Type::Volume;
        vol.data = NodePtr(inner);
        vol.range = volume->range;
        surface->args["volume"] = vol;
        surface->args["velocity"] = *groups[g].velocity;
        DValue sf;
        sf.type = Type::DistanceField;
        sf.data = NodePtr(surface);
        sf.range = volume->range;
        inner = make_volume(sf, groups[g].layers);
    }
    inner->assigned_name = volume->assigned_name;
    return inner;
}

}  // namespace strata::lang
