// Stage 3a: the inscribed friction pyramid of a contact.
#pragma once

#include <Eigen/Dense>

#include "tgq/grasp.hpp"

namespace tgq {

/// The k edge directions (rows) of the pyramid of grasp.contacts[contact]:
/// edge j = n + mu (cos(2 pi j/k) t + sin(2 pi j/k) n x t), with n the unit
/// inward normal and t the unit projection of the cone reference onto the
/// tangent plane (default: object x axis, or y when x is parallel to n).
Eigen::MatrixX3d friction_cone(const Grasp& grasp, int contact);

}  // namespace tgq
