// Forward kinematics and fingertip Jacobians: the paper's finger against the
// values of its reconstructed setup, the Jacobian against finite differences,
// coupling, and the singular posture.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "tgq/errors.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/kinematics.hpp"

namespace {

const double kPi = std::acos(-1.0);

// The paper's finger in its own frame (../shared/paper/SETUP.md): DH frame
// {0} has x0 = x_f, y0 = -z_f, z0 = y_f, posture [0, +45, -45, -45] degrees.
tgq::Finger paper_finger() {
    tgq::Finger f;
    f.name = "paper";
    f.base.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    f.dh.resize(4, 4);
    f.dh << 0, kPi / 2, 0, 0, 0.02, 0, 0, 0, 0.02, 0, 0, 0, 0.02, 0, 0, 0;
    f.posture = Eigen::Vector4d(0, kPi / 4, -kPi / 4, -kPi / 4);
    f.moment_arms = Eigen::MatrixXd::Constant(4, 5, 0.005);
    f.max_tensions = Eigen::VectorXd::Constant(5, 200);
    return f;
}

Eigen::Vector3d tip(tgq::Finger f, const Eigen::VectorXd& q) {
    f.posture = q;
    return tgq::finger_kinematics(f).fingertip;
}

// Central differences of the fingertip along q = posture + h * direction.
Eigen::Vector3d numeric_derivative(const tgq::Finger& f, const Eigen::VectorXd& direction) {
    const double h = 1e-6;
    return (tip(f, f.posture + h * direction) - tip(f, f.posture - h * direction)) / (2 * h);
}

}  // namespace

TEST_CASE("the paper finger's fingertip and Jacobian match the setup", "[kinematics]") {
    const auto k = tgq::finger_kinematics(paper_finger());
    // SETUP.md: tip (48.284 mm, 0, 0), J = [[0, 0, 0.014142, 0.014142],
    // [0, 0.048284, 0.034142, 0.014142], [-0.048284, 0, 0, 0]]; the closed
    // forms are 0.02 (1 + sqrt 2), 0.01 sqrt 2 and 0.02 + 0.01 sqrt 2.
    const double reach = 0.02 * (1 + std::sqrt(2.0)), s = 0.01 * std::sqrt(2.0);
    CHECK((k.fingertip - Eigen::Vector3d(reach, 0, 0)).norm() < 1e-15);
    Eigen::Matrix<double, 3, 4> expected;
    expected << 0, 0, s, s, 0, reach, 0.02 + s, s, -reach, 0, 0, 0;
    REQUIRE(k.joint_jacobian.rows() == 3);
    REQUIRE(k.joint_jacobian.cols() == 4);
    CHECK((k.joint_jacobian - expected).cwiseAbs().maxCoeff() < 1e-15);
    CHECK((k.jacobian - expected).cwiseAbs().maxCoeff() < 1e-15);
    CHECK(k.moment_arms == paper_finger().moment_arms);
    // The printed values themselves, to their 5 significant digits.
    CHECK(k.fingertip(0) == Approx(0.048284).margin(5e-7));
    CHECK(k.joint_jacobian(1, 2) == Approx(0.034142).margin(5e-7));
}

TEST_CASE("the base pose places the paper fingers at their contacts", "[kinematics]") {
    const tgq::Grasp g = tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/N+1_2finger.json");
    REQUIRE(g.fingers.size() == 2);
    CHECK((tgq::finger_kinematics(g.fingers[0]).fingertip - Eigen::Vector3d(0, 0.06, 0)).norm() < 1e-15);
    CHECK((tgq::finger_kinematics(g.fingers[1]).fingertip - Eigen::Vector3d(0, -0.06, 0)).norm() < 1e-15);
}

TEST_CASE("the Jacobian is the derivative of the fingertip", "[kinematics]") {
    tgq::Finger f = paper_finger();
    f.base(0, 3) = 0.3;  // a translated, tilted base must not change the derivative's form
    f.posture = Eigen::Vector4d(0.2, -0.4, 0.9, 0.35);
    f.dh(1, 2) = 0.004;
    f.dh(2, 3) = 0.1;
    const auto k = tgq::finger_kinematics(f);
    for (int j = 0; j < 4; ++j) {
        const Eigen::Vector3d fd = numeric_derivative(f, Eigen::Vector4d::Unit(j));
        CHECK((k.joint_jacobian.col(j) - fd).norm() < 1e-9);
    }
}

TEST_CASE("coupling maps the Jacobian and the moment arms to independent joints", "[kinematics][coupling]") {
    tgq::Finger f = paper_finger();
    f.posture = Eigen::Vector4d(0.1, 0.5, -0.6, -0.3);
    f.moment_arms.resize(4, 5);
    f.moment_arms << -5, 5, 5, 5, 5, 0, 5, -5, -5, -5, 0, 0, 5, -5, -5, 0, 0, 0, 5, -5;
    f.moment_arms *= 1e-3;
    // Joint 4 follows joint 3 at 0.7: q = C [q1, q2, q3].
    f.coupling.resize(4, 3);
    f.coupling << 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0.7;
    const auto k = tgq::finger_kinematics(f);
    REQUIRE(k.jacobian.rows() == 3);
    REQUIRE(k.jacobian.cols() == 3);
    REQUIRE(k.moment_arms.rows() == 3);
    REQUIRE(k.moment_arms.cols() == 5);
    for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d fd = numeric_derivative(f, f.coupling.col(j));
        CHECK((k.jacobian.col(j) - fd).norm() < 1e-9);
    }
    // Tendon torques on the coupled joint pair add with the coupling ratio.
    CHECK((k.moment_arms.row(2) - (f.moment_arms.row(2) + 0.7 * f.moment_arms.row(3))).norm() < 1e-15);
    CHECK((k.moment_arms.topRows(2) - f.moment_arms.topRows(2)).norm() == 0.0);
    // joint_jacobian stays the uncoupled 3 x n one.
    CHECK(k.joint_jacobian.cols() == 4);
}

TEST_CASE("a singular posture is a DegenerateInput naming the posture", "[kinematics][degenerate]") {
    tgq::Finger f = paper_finger();
    f.posture.setZero();  // straight finger: every flexion moves the tip along the same line
    try {
        tgq::finger_kinematics(f, "fingers[1]");
        FAIL("finger_kinematics accepted a rank-2 Jacobian");
    } catch (const tgq::DegenerateInput& e) {
        CHECK(e.field() == "fingers[1].posture");
        CHECK_THAT(e.what(), Catch::Contains("fingers[1].posture: ") && Catch::Contains("rank 2"));
    }
    // Coupling can make a regular posture singular: all three flexions locked together
    // leave two independent joints, so the coupled Jacobian has rank 2.
    tgq::Finger c = paper_finger();
    c.coupling.resize(4, 2);
    c.coupling << 1, 0, 0, 1, 0, 1, 0, 1;
    CHECK_THROWS_AS(tgq::finger_kinematics(c), tgq::DegenerateInput);
}

// Pins the rank cut (singular values above 1e-9 of the largest count,
// kinematics.cpp): a coupling that makes the Jacobian diag(1, 1, d) exactly
// (to rounding) is rank 3 at d = 3e-9 and singular at d = 3e-10, so moving
// the cut 10x either way breaks one of the two.
TEST_CASE("the Jacobian's rank counts singular values above 1e-9 of the largest", "[kinematics][tolerance]") {
    tgq::Finger f = paper_finger();
    const Eigen::MatrixXd j0 = tgq::finger_kinematics(f).joint_jacobian;  // 3 x 4, rank 3
    const Eigen::MatrixXd right_inverse = j0.transpose() * (j0 * j0.transpose()).inverse();
    for (const auto& [d, ok] : {std::pair{3e-9, true}, std::pair{3e-10, false}}) {
        f.coupling = right_inverse * Eigen::Vector3d(1, 1, d).asDiagonal();
        if (ok) {
            const auto k = tgq::finger_kinematics(f);
            CHECK((k.jacobian - Eigen::Matrix3d(Eigen::Vector3d(1, 1, d).asDiagonal())).norm() < 1e-14);
        } else {
            CHECK_THROWS_AS(tgq::finger_kinematics(f), tgq::DegenerateInput);
        }
    }
}

namespace {

// A hand over a tree: a 2-joint wrist (root), an index finger hanging from
// it (base offset and turned in the wrist's last frame), a palm with no
// joints, and contacts on several links with points off the frame origins.
tgq::Grasp tree_hand() {
    tgq::Grasp g;
    g.format_version = 2;
    tgq::Finger wrist;
    wrist.name = "wrist";
    wrist.base.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    wrist.base.block<3, 1>(0, 3) = Eigen::Vector3d(0.01, -0.05, 0.02);
    wrist.dh.resize(2, 4);
    wrist.dh << 0.01, kPi / 2, 0, 0, 0.04, 0, 0.003, 0.1;
    wrist.posture = Eigen::Vector2d(0.2, -0.4);
    tgq::Finger index = paper_finger();
    index.name = "index";
    index.parent = "wrist";
    index.base = Eigen::Matrix4d::Identity();
    index.base.topLeftCorner<3, 3>() = Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
    index.base.block<3, 1>(0, 3) = Eigen::Vector3d(0.02, 0.005, -0.01);
    index.posture = Eigen::Vector4d(0.1, 0.6, -0.5, -0.3);
    tgq::Finger palm;
    palm.name = "palm";
    palm.dh.resize(0, 4);
    g.fingers = {wrist, index, palm};
    auto contact = [](const char* finger, int link, Eigen::Vector3d point) {
        tgq::Contact c;
        c.finger = finger;
        c.normal = Eigen::Vector3d(0, 0, 1);
        c.link = link;
        c.point = point;
        return c;
    };
    g.contacts = {contact("index", -1, Eigen::Vector3d::Zero()), contact("index", 2, Eigen::Vector3d(-0.01, 0.004, 0.002)),
                  contact("index", 0, Eigen::Vector3d(0.003, 0, 0)), contact("wrist", 1, Eigen::Vector3d(0, 0.01, 0)),
                  contact("palm", 0, Eigen::Vector3d(0.02, 0.01, 0))};
    return g;
}

}  // namespace

TEST_CASE("hand kinematics: every contact's Jacobian is the derivative of its point", "[kinematics]") {
    // Oracle: central finite differences of the contact points over every
    // joint of the hand (truncation O(h^2) ~ 1e-10 at h = 1e-5 and these
    // centimetre links), against the analytic columns.
    tgq::Grasp g = tree_hand();
    tgq::validate(g);
    const tgq::HandKinematics k = tgq::hand_kinematics(g);
    REQUIRE(k.joints == 6);
    REQUIRE(k.joint_offset == std::vector<int>{0, 2, 6});
    const double h = 1e-5;
    for (std::size_t f = 0; f < g.fingers.size(); ++f)
        for (int i = 0; i < g.fingers[f].joints(); ++i) {
            tgq::Grasp plus = g, minus = g;
            plus.fingers[f].posture(i) += h;
            minus.fingers[f].posture(i) -= h;
            const auto kp = tgq::hand_kinematics(plus), km = tgq::hand_kinematics(minus);
            for (std::size_t c = 0; c < g.contacts.size(); ++c) {
                const Eigen::Vector3d fd = (kp.points[c] - km.points[c]) / (2 * h);
                const Eigen::Vector3d col = k.jacobians[c].col(k.joint_offset[f] + i);
                INFO("finger " << f << " joint " << i << " contact " << c);
                CHECK((fd - col).norm() < 1e-9);
            }
        }
    // The palm contact moves with nothing; the index base contact only with the wrist.
    CHECK(k.jacobians[4].norm() == 0);
    CHECK(k.jacobians[2].block(0, 2, 3, 4).norm() == 0);
    CHECK(k.jacobians[2].block(0, 0, 3, 2).norm() > 0);
}

TEST_CASE("hand kinematics of a root fingertip is the finger's own", "[kinematics]") {
    // Regression guard against finger_kinematics (the /1 stage).
    tgq::Grasp g = tree_hand();
    g.fingers[1].parent.clear();
    const tgq::HandKinematics k = tgq::hand_kinematics(g);
    const tgq::FingerKinematics fk = tgq::finger_kinematics(g.fingers[1]);
    CHECK((k.points[0] - fk.fingertip).norm() < 1e-15);
    CHECK((k.jacobians[0].block(0, 2, 3, 4) - fk.joint_jacobian).norm() < 1e-15);
    CHECK(k.jacobians[0].block(0, 0, 3, 2).norm() == 0);
}
