// Names of the language's types, as printed in diagnostics and documentation.
#include "lang/description.h"

namespace strata::lang {

const char* type_name(Type t) {
    switch (t) {
    case Type::Integer: return "integer";
    case Type::Float: return "float";
    case Type::String: return "string";
    case Type::Vec3: return "vec3";
    case Type::List: return "list";
    case Type::Material: return "material";
    case Type::Substance: return "substance";
    case Type::Thickness: return "thickness";
    case Type::Velocity: return "velocity";
    case Type::Layer: return "layer";
    case Type::Layers: return "layers";
    case Type::DistanceField: return "distance_field";
    case Type::Volume: return "volume";
    case Type::Function: return "function";
    case Type::Model: return "model";
    case Type::Nothing: return "nothing";
    case Type::Fill: return "fill";
    case Type::Any: return "any";
    }
    return "?";
}

}  // namespace strata::lang
