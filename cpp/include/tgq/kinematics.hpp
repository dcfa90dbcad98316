// Finger kinematics: standard DH forward kinematics and the translational
// Jacobian of the fingertip, both in the object frame; and over a whole
// hand's tree of fingers, the point and Jacobian of every contact.
#pragma once

#include <Eigen/Dense>
#include <vector>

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

/// Every contact of a hand (tgq-grasp/2): its point and how it moves with
/// every joint of the hand. The hand's joints are the fingers' joints in
/// finger order (finger f's joint i is column joint_offset[f] + i).
struct HandKinematics {
    int joints = 0;                          ///< all joints of the hand
    std::vector<int> joint_offset;           ///< per finger: its first joint's column
    std::vector<Eigen::Vector3d> points;     ///< per contact: the contact point, object frame (m)
    /// Per contact: 3 x joints, d point / d q. Nonzero only in the columns of
    /// its own finger's joints 1 ... link and of every joint of each parent
    /// above it (the joints that carry the link it is on).
    std::vector<Eigen::MatrixXd> jacobians;
};

/// Forward kinematics of every finger over the parent tree (a child's base
/// is in its parent's last DH frame) and every contact's point and
/// Jacobian. The grasp must be valid; no rank is required (a palm contact
/// has a zero Jacobian).
HandKinematics hand_kinematics(const Grasp& grasp);

}  // namespace tgq
