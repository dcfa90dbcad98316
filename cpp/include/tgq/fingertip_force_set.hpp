// Stage 2: the fingertip feasible force set of a tendon-driven finger in the
// strong sense {f : J^T f = R T, T_min <= T <= T_max} (zero fingertip torque),
// for any number of joints n >= 3 and tendons l, with J of rank 3.
#pragma once

#include "tgq/grasp.hpp"
#include "tgq/polytope.hpp"

namespace tgq {

/// The fingertip force set of grasp.fingers[finger], in the object frame (N).
/// Empty (dimension -1) when no tension vector within the limits holds the
/// posture. Throws tgq::DegenerateInput for a singular Jacobian.
Polytope3 fingertip_force_set(const Grasp& grasp, int finger, Arithmetic arithmetic = Arithmetic::Float);

}  // namespace tgq
