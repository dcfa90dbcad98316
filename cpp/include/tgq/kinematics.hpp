// Finger kinematics: standard DH forward kinematics and the translational
// Jacobian of the fingertip, both in the object frame.
#pragma once

#include <Eigen/Dense>

#include "tgq/grasp.hpp"

namespace tgq {

/// Fingertip position and Jacobians of one finger at its posture.
struct FingerKinematics {
    Eigen::Vector3d fingertip;          ///< origin of the last DH frame, object frame (m)
    Eigen::MatrixXd joint_jacobian;     ///< 3 x n: d fingertip / d q
    Eigen::MatrixXd jacobian;           ///< 3 x k: joint_jacobian * coupling (k = n without coupling)
    Eigen::MatrixXd moment_arms;        ///< k x l: coupling^T * R, torques on the independent joints
};

/// Forward kinematics of `finger` (validated input). `field` names the finger
/// in error messages, e.g. "fingers[1]".
///
/// Throws tgq::DegenerateInput when the coupled Jacobian has rank < 3 at the
/// posture: the strong-sense force set is then not a 3-D set of forces.
FingerKinematics finger_kinematics(const Finger& finger, const std::string& field = "finger");

}  // namespace tgq
