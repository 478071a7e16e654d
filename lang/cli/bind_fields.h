// Binding of field, substance and material descriptions to runtime objects.
#pragma once
#include <map>
#include <optional>
#include <string>

#include "lang/cli/realize.h"
#include "lang/description.h"
#include "runtime/field.h"
#include "runtime/scene.h"

namespace strata::cli {

class NativeBinder;

class FieldBinder {
public:
    explicit FieldBinder(MaterialTable& materials) : materials_(materials) {}
    // Script C++ functions (distance fields, velocities, substances) go here.
    void set_native(NativeBinder* native) { native_ = native; }

    // A distance_field value (a field built-in, or a script C++ function).
    FieldPtr field(const lang::DValue& value, const lang::Node& owner);
    // `base` under the velocity argument of `node` (unchanged for 1.0).
    FieldPtr with_velocity(FieldPtr base, const lang::Node& node, const lang::SourceRange& range);
    // A substance value: a material, a procedure, or nothing.
    Substance substance(const lang::DValue& value, const lang::Node& owner);
    MaterialId material(const lang::Node& node);
    // The resolution a distance field asks for (surface_mesh { resolution }).
    std::optional<int> resolution_hint(const lang::DValue& value) const;

private:
    FieldPtr build(const lang::Node& node);
    FieldPtr speed(const lang::DValue& value, const lang::Node& owner, const FieldPtr& base);

    MaterialTable& materials_;
    NativeBinder* native_ = nullptr;
    std::map<const lang::Node*, FieldPtr> cache_;
    std::map<const lang::Node*, MaterialId> ids_;
};

// --dump-field NAME -o FILE.vdb: samples the named field and writes it.
void dump_field(FieldBinder& binder, const lang::DValue& value, const std::string& name, const std::string& path,
                const RunOptions& options);

}  // namespace strata::cli
