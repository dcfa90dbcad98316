// The grasp data model of the `tgq-grasp/1` and `/2` formats (see the spec):
// fingers (kinematics, posture, tendons, parent chains), shared tendons,
// contacts and the torque scaling. All vectors are in the object frame, SI
// units, except a contact's `point` (in its link's frame) and a child
// finger's `base` (in its parent's last DH frame).
#pragma once

#include <Eigen/Dense>
#include <map>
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
    /// `/2`: name of the finger this one hangs from (its base is then in that
    /// finger's last DH frame); empty for a root.
    std::string parent;
    /// `/2`: moment arms (n numbers, one per joint) of each shared tendon
    /// (Grasp::tendons) this finger's joints are crossed by.
    std::map<std::string, Eigen::VectorXd> shared_moment_arms;

    int joints() const { return static_cast<int>(dh.rows()); }
    int tendons() const { return static_cast<int>(moment_arms.cols()); }
};

/// `/2`: a tendon shared by several fingers: one tension variable.
struct Tendon {
    std::string name;
    double max_tension = 0;  ///< N, >= 0
    double min_tension = 0;  ///< N, in [0, max_tension]
};

/// One contact with Coulomb friction, optionally soft (torsion).
struct Contact {
    std::string finger;                 ///< name of the finger touching here
    /// `/2`: the frame of the finger the contact is on, 0 (its base) ... n;
    /// -1 means n, the fingertip.
    int link = -1;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< `/2`: the contact point in that frame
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
    std::vector<Tendon> tendons;  ///< `/2`: shared tendons
    int format_version = 1;       ///< 1 or 2: `tgq-grasp/N`; `/1` refuses every `/2` field
    Eigen::Vector3d torque_origin = Eigen::Vector3d::Zero();
    double torque_scale = 1.0;  ///< lambda: w = [f; lambda (d x f)]

    /// Index of the finger called `name`, or -1.
    int finger_index(const std::string& name) const;
    /// Index of the shared tendon called `name`, or -1.
    int tendon_index(const std::string& name) const;
    /// True for the paper's grasps (the spec's "Minkowski-shaped" ones): one
    /// contact per finger at its fingertip's origin, no parents, no shared
    /// tendons, every finger with joints and tendons of its own. Their wrench
    /// set is the Minkowski sum of per-contact sets.
    bool is_minkowski() const;
    /// The link a contact is on, resolved: 0 ... n.
    int link_of(const Contact& c) const;
};

/// Checks every field against the grasp-format contract and throws
/// tgq::InvalidInput naming the first offending field. Geometry that is
/// merely degenerate (a finger that cannot push into its cone) is valid.
void validate(const Grasp& grasp);

}  // namespace tgq
