#include "tgq/kinematics.hpp"

#include <cmath>
#include <sstream>

#include "tgq/errors.hpp"

namespace tgq {

namespace {

// The DH transform from frame i to frame i+1 of a finger at its posture.
Eigen::Matrix4d dh_step(const Finger& finger, int i) {
    const double a = finger.dh(i, 0), alpha = finger.dh(i, 1), d = finger.dh(i, 2);
    const double theta = finger.posture(i) + finger.dh(i, 3);
    const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
    Eigen::Matrix4d step;
    step << ct, -st * ca, st * sa, a * ct,
            st, ct * ca, -ct * sa, a * st,
            0, sa, ca, d,
            0, 0, 0, 1;
    return step;
}

// DH frames {0} ... {n} of a finger whose frame {0} is `base` (object frame).
std::vector<Eigen::Matrix4d> frames_of(const Finger& finger, const Eigen::Matrix4d& base) {
    std::vector<Eigen::Matrix4d> t{base};
    for (int i = 0; i < finger.joints(); ++i) {
        t.push_back(t.back() * dh_step(finger, i));
    }
    return t;
}

// Joint i of a finger turns about z of its frame i-1: the velocity of p per
// unit rate is z_{i-1} x (p - o_{i-1}).
void add_columns(Eigen::MatrixXd& jac, const std::vector<Eigen::Matrix4d>& frames, int offset, int upto,
                 const Eigen::Vector3d& p) {
    for (int i = 0; i < upto; ++i) {
        const Eigen::Vector3d z = frames[i].block<3, 1>(0, 2), o = frames[i].block<3, 1>(0, 3);
        jac.col(offset + i) = z.cross(p - o);
    }
}

}  // namespace

HandKinematics hand_kinematics(const Grasp& grasp) {
    const std::size_t nf = grasp.fingers.size();
    HandKinematics k;
    std::vector<int> parent(nf, -1);
    for (std::size_t f = 0; f < nf; ++f) {
        k.joint_offset.push_back(k.joints);
        k.joints += grasp.fingers[f].joints();
        if (!grasp.fingers[f].parent.empty()) parent[f] = grasp.finger_index(grasp.fingers[f].parent);
    }
    // Frames root first: a finger's frames need its parent's last one. The
    // tree is validated, so every walk up ends at a root.
    std::vector<std::vector<Eigen::Matrix4d>> frames(nf);
    std::vector<int> stack;
    for (std::size_t f = 0; f < nf; ++f) {
        for (int g = static_cast<int>(f); g >= 0 && frames[g].empty(); g = parent[g]) stack.push_back(g);
        while (!stack.empty()) {
            const int g = stack.back();
            stack.pop_back();
            const Eigen::Matrix4d base =
                parent[g] < 0 ? grasp.fingers[g].base : Eigen::Matrix4d(frames[parent[g]].back() * grasp.fingers[g].base);
            frames[g] = frames_of(grasp.fingers[g], base);
        }
    }
    for (const Contact& c : grasp.contacts) {
        const int f = grasp.finger_index(c.finger);
        const int link = grasp.link_of(c);
        const Eigen::Vector3d p = (frames[f][link] * c.point.homogeneous()).head<3>();
        Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(3, k.joints);
        add_columns(jac, frames[f], k.joint_offset[f], link, p);
        for (int g = parent[f]; g >= 0; g = parent[g])
            add_columns(jac, frames[g], k.joint_offset[g], grasp.fingers[g].joints(), p);
        k.points.push_back(p);
        k.jacobians.push_back(std::move(jac));
    }
    return k;
}

FingerKinematics finger_kinematics(const Finger& finger, const std::string& field) {
    const int n = finger.joints();
    Eigen::Matrix4d t = finger.base;
    std::vector<Eigen::Vector3d> axes(n), origins(n);
    for (int i = 0; i < n; ++i) {
        // Joint i turns about z of frame i-1.
        axes[i] = t.block<3, 1>(0, 2);
        origins[i] = t.block<3, 1>(0, 3);
        t = t * dh_step(finger, i);
    }
    FingerKinematics k;
    k.fingertip = t.block<3, 1>(0, 3);
    k.joint_jacobian.resize(3, n);
    for (int i = 0; i < n; ++i) k.joint_jacobian.col(i) = axes[i].cross(k.fingertip - origins[i]);
    if (finger.coupling.size() > 0) {
        k.jacobian = k.joint_jacobian * finger.coupling;
        k.moment_arms = finger.coupling.transpose() * finger.moment_arms;
    } else {
        k.jacobian = k.joint_jacobian;
        k.moment_arms = finger.moment_arms;
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(k.jacobian);
    const auto& s = svd.singularValues();
    // Rank: singular values above 1e-9 of the largest. JacobiSVD finds them
    // to within a few 2^-53 s(0), so a Jacobian singular in exact arithmetic
    // shows s(2) near 1e-16 s(0): the cut is far above that noise, and it
    // refuses only postures of condition above 1e9, whose force sets would
    // be solved to no better than 1e9 * 2^-53 = 1e-7 relative. Pinned by
    // test_kinematics' rank-cut case (3e-9 rank 3, 3e-10 singular).
    const int rank = static_cast<int>((s.array() > 1e-9 * std::max(s(0), 1e-300)).count());
    if (s.size() < 3 || rank < 3 || s(0) == 0.0) {
        std::ostringstream msg;
        msg << "the fingertip Jacobian must have rank 3 at the posture (strong-sense force set), got rank "
            << (s(0) == 0.0 ? 0 : rank) << " (singular values";
        for (int i = 0; i < s.size(); ++i) msg << (i ? ", " : " ") << s(i);
        msg << ")";
        throw DegenerateInput(field + ".posture", msg.str());
    }
    return k;
}

}  // namespace tgq
