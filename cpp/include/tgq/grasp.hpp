// The grasp data model of the `tgq-grasp/1` format (see the spec): fingers
// (kinematics, posture, tendons), contacts and the torque scaling. All
// vectors are in the object frame, SI units.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace tgq {

/// One finger: a serial chain of revolute joints with standard DH rows
/// [a, alpha, d, theta_offset] and its tendon routing.
struct Finger {
    std::string name;
    Eigen::Matrix4d base = Eigen::Matrix4d::Identity();  ///< pose of DH frame {0} in the object frame
    Eigen::MatrixXd dh;            ///< n x 4 rows [a, alpha, d, theta_offset]
    Eigen::VectorXd posture;       ///< n joint angles (rad)
    Eigen::MatrixXd moment_arms;   ///< n x l, R(i, j): moment arm of tendon j at joint i (m)
    Eigen::VectorXd max_tensions;  ///< l maximal tensions (N)
    Eigen::VectorXd min_tensions;  ///< l minimal tensions (N); empty means all zero
    Eigen::MatrixXd coupling;      ///< n x k, q = C q_independent; empty means identity

    int joints() const { return static_cast<int>(dh.rows()); }
    int tendons() const { return static_cast<int>(moment_arms.cols()); }
};

/// One fingertip contact with Coulomb friction, optionally soft (torsion).
struct Contact {
    std::string finger;                 ///< name of the finger touching here
    Eigen::Vector3d normal;             ///< inward normal (normalised on use)
    double friction = 0.5;              ///< mu > 0
    int cone_edges = 8;                 ///< k >= 3 edges of the inscribed pyramid
    bool has_cone_reference = false;
    Eigen::Vector3d cone_reference = Eigen::Vector3d::UnitX();
    double torsional_friction = 0.0;    ///< gamma (m); 0 means a hard contact
};

/// A complete grasp.
struct Grasp {
    std::vector<Finger> fingers;
    std::vector<Contact> contacts;
    Eigen::Vector3d torque_origin = Eigen::Vector3d::Zero();
    double torque_scale = 1.0;  ///< lambda: w = [f; lambda (d x f)]

    /// Index of the finger called `name`, or -1.
    int finger_index(const std::string& name) const;
};

/// Checks every field against the grasp-format contract and throws
/// tgq::InvalidInput naming the first offending field. Geometry that is
/// merely degenerate (a finger that cannot push into its cone) is valid.
void validate(const Grasp& grasp);

}  // namespace tgq
