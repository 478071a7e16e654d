// Helpers over the typed description: structural equality (ignoring source
// ranges and assigned names) and a compact text form for tests and debugging.
#pragma once
#include <string>

#include "lang/description.h"

namespace strata::lang {

// Same builtin, type and arguments, recursively; ranges and Node::assigned_name
// are ignored (material names are compared through their `name` argument).
bool structurally_equal(const Node& a, const Node& b);
bool structurally_equal(const DValue& a, const DValue& b);

// e.g. volume{distance_field=surface_mesh{file="/x/candy.obj" velocity=1} layers=[...]}
std::string to_text(const Node& n);
std::string to_text(const DValue& v);

}  // namespace strata::lang
