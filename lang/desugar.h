// Desugaring of per-layer velocities (§2.4 of the paper).
//
//   volume { distance_field = D  layers = { L1 {velocity = v1} L2 {velocity = v2} L3 } }
// becomes
//   volume { distance_field = from_volume_surface {
//              volume = volume { distance_field = D {velocity = v1}  layers = { L1 } }
//              velocity = v2 }
//            layers = { L2 L3 } }
// Each layer that sets a velocity (after the first) starts a new nested volume
// grown from the outer surface of the previous one; the first group's velocity
// goes to the base field. Only exterior layers can follow such a layer: an
// interior one would lie inside the previous volume, which that cannot express.
#pragma once
#include "lang/description.h"
#include "lang/diagnostics.h"

namespace strata::lang {

// `volume` is a Node of builtin "volume" with every argument bound. Returns it
// unchanged when no layer sets a velocity, the rewritten volume otherwise, or
// null after reporting a located error.
NodePtr desugar_layer_velocities(const NodePtr& volume, DiagnosticEngine& diags);

}  // namespace strata::lang
