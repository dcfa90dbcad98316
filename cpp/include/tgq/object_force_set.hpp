// Stage 3b: the feasible object force set, the fingertip force set cut by
// the contact's friction pyramid (forces the finger can press on the object).
#pragma once

#include "tgq/grasp.hpp"
#include "tgq/polytope.hpp"

namespace tgq {

/// The object force set of grasp.contacts[contact] (N, object frame). When
/// the finger cannot push inside its cone this is the single zero force (or
/// empty when the finger cannot even hold its posture).
Polytope3 object_force_set(const Grasp& grasp, int contact, Arithmetic arithmetic = Arithmetic::Float);

}  // namespace tgq
