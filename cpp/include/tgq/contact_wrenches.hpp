// Stage 4: object wrenches of a contact, w = [f; lambda (d x f)] for every
// vertex f of its object force set, d the contact point relative to the
// torque origin; a soft contact (torsional friction gamma) gives two wrenches
// per vertex, [f; lambda (d x f) +/- lambda gamma (f . n) n].
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "tgq/grasp.hpp"
#include "tgq/polytope.hpp"

namespace tgq {

/// The wrench points of one contact.
struct ContactWrenches {
    Eigen::Vector3d point;                          ///< contact point = fingertip (object frame, m)
    /// The unit contact normal n as the pyramid and the torsion use it (the
    /// file's normal normalised once, in doubles): the exact wrenches are exact
    /// functions of these doubles, so an exact computation that rebuilds them
    /// (tgq.sensitivity) needs this n, not its own normalisation.
    Eigen::Vector3d normal;
    Eigen::Matrix<double, Eigen::Dynamic, 6> wrenches;  ///< m x 6 (N, scaled torques)
    std::vector<std::array<std::string, 6>> exact_wrenches;  ///< "p/q" (Exact only)
};

/// The wrenches of grasp.contacts[contact] (a valid grasp), from its object
/// force set in the given arithmetic; `exact_wrenches` is filled in Exact only.
ContactWrenches contact_wrenches(const Grasp& grasp, int contact, Arithmetic arithmetic = Arithmetic::Float);

}  // namespace tgq
