// The object force set: the fingertip set cut by the friction pyramid, on the
// paper's baselines (17 vertices for 2N, 11 for N+1 at every contact).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "tgq/fingertip_force_set.hpp"
#include "tgq/friction_cone.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/kinematics.hpp"
#include "tgq/object_force_set.hpp"
#include "tgq/quality.hpp"

namespace {

tgq::Grasp paper(const std::string& file) { return tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + file); }

// Inward normals of the pyramid's faces, one per pair of consecutive edges.
Eigen::MatrixX3d cone_face_normals(const Eigen::MatrixX3d& edges) {
    const Eigen::Index k = edges.rows();
    Eigen::MatrixX3d out(k, 3);
    for (Eigen::Index j = 0; j < k; ++j)
        out.row(j) = edges.row(j).cross(edges.row((j + 1) % k)).normalized();
    return out;
}

// Largest distance from a row of `a` to its nearest row of `b`.
double one_sided_distance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
    double worst = 0;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        worst = std::max(worst, (b.rowwise() - a.row(i)).rowwise().norm().minCoeff());
    return worst;
}

// Flexor-only arm: its set is the parallelepiped spanned by the forces of
// the three tendons, with a corner at the zero force. With n = J [1 1 1]
// every nonzero force f of the set has n . f > 0 (J^T f >= 0 and != 0), so
// a wide enough pyramid about n holds the whole set and one about -n holds
// only that corner.
struct FlexorArm {
    tgq::Grasp grasp;
    Eigen::Vector3d n;
    tgq::Polytope3 tip;

    FlexorArm() {
        tgq::Finger f;
        f.name = "arm";
        f.dh.resize(3, 4);
        f.dh << 0, 1.5707963267948966, 0, 0, 0.05, 0, 0, 0, 0.05, 0, 0, 0;
        f.posture = Eigen::Vector3d(0.3, 0.7, -1.2);
        f.moment_arms = 0.01 * Eigen::Matrix3d::Identity();
        f.max_tensions = Eigen::Vector3d(10, 20, 30);
        grasp.fingers = {f};
        tgq::Contact c;
        c.finger = "arm";
        grasp.contacts = {c};
        n = (tgq::finger_kinematics(f).jacobian * Eigen::Vector3d::Ones()).normalized();
        tip = tgq::fingertip_force_set(grasp, 0);
        REQUIRE(tip.vertices.rows() == 8);
        double widest = 0;  // largest tan of the angle between n and a vertex
        for (Eigen::Index i = 0; i < tip.vertices.rows(); ++i) {
            const Eigen::Vector3d v = tip.vertices.row(i).transpose();
            if (v.norm() > 0) widest = std::max(widest, (v - v.dot(n) * n).norm() / v.dot(n));
        }
        // The inscribed k-gon's inner radius is mu cos(pi / k).
        grasp.contacts[0].friction = 1.5 * widest / std::cos(3.141592653589793 / c.cone_edges);
        grasp.contacts[0].normal = n;
        tgq::validate(grasp);
    }
};

}  // namespace

TEST_CASE("paper baselines: 17 (2N) and 11 (N+1) object force vertices, inside cone and fingertip set",
          "[object_force_set][paper]") {
    const std::pair<const char*, int> cases[] = {
        {"2N_2finger.json", 17}, {"2N_3finger.json", 17}, {"N+1_2finger.json", 11}, {"N+1_3finger.json", 11}};
    for (const auto& [file, count] : cases) {
        const tgq::Grasp g = paper(file);
        for (int c = 0; c < static_cast<int>(g.contacts.size()); ++c) {
            INFO(file << " contact " << c);
            const int finger = g.finger_index(g.contacts[c].finger);
            const tgq::Polytope3 tip = tgq::fingertip_force_set(g, finger);
            const Eigen::MatrixX3d inward = cone_face_normals(tgq::friction_cone(g, c));
            const double tol = 1e-9 * tip.vertices.cwiseAbs().maxCoeff();
            // Exact on the two-finger files only: the three-finger top contacts are
            // the same finger turned, and each exact call rebuilds every contact.
            const bool two_fingers = g.contacts.size() == 2;
            for (const auto arithmetic : {tgq::Arithmetic::Float, tgq::Arithmetic::Exact}) {
                if (arithmetic == tgq::Arithmetic::Exact && !two_fingers) continue;
                const tgq::Polytope3 obj = tgq::object_force_set(g, c, arithmetic);
                CHECK(obj.dimension == 3);
                CHECK(obj.vertices.rows() == count);
                CHECK((obj.vertices * inward.transpose()).minCoeff() >= -tol);
                CHECK(((obj.vertices * tip.normals.transpose()).rowwise() - tip.offsets.transpose()).maxCoeff() <= tol);
            }
        }
    }
}

TEST_CASE("a fingertip set inside the pyramid is kept whole; one behind it leaves the zero force",
          "[object_force_set][degenerate]") {
    const FlexorArm arm;
    tgq::Grasp g = arm.grasp;
    const double tol = 1e-9 * arm.tip.vertices.cwiseAbs().maxCoeff();
    for (const auto arithmetic : {tgq::Arithmetic::Float, tgq::Arithmetic::Exact}) {
        g.contacts[0].normal = arm.n;
        const auto inside = tgq::object_force_set(g, 0, arithmetic);
        CHECK(inside.dimension == 3);
        REQUIRE(inside.vertices.rows() == 8);
        CHECK(one_sided_distance(inside.vertices, arm.tip.vertices) < tol);
        CHECK(one_sided_distance(arm.tip.vertices, inside.vertices) < tol);
    }
    g.contacts[0].normal = -arm.n;
    const auto behind = tgq::object_force_set(g, 0, tgq::Arithmetic::Exact);
    CHECK(behind.dimension == 0);
    REQUIRE(behind.vertices.rows() == 1);
    CHECK(behind.vertices.row(0).norm() == 0.0);
}

// In float the tip set's faces through the shared corner give rounding-noise
// points (|f| ~ 1e-16), which hull3 would keep as a 3-D set of 9 vertices;
// such points are snapped to the apex, so the set is the zero force alone.
TEST_CASE("float: a fingertip set behind the pyramid leaves the zero force",
          "[object_force_set][degenerate]") {
    const FlexorArm arm;
    tgq::Grasp g = arm.grasp;
    g.contacts[0].normal = -arm.n;
    const auto behind = tgq::object_force_set(g, 0);
    CHECK(behind.dimension == 0);
    REQUIRE(behind.vertices.rows() == 1);
    CHECK(behind.vertices.row(0).norm() == 0.0);
}

TEST_CASE("a finger that cannot hold its posture has empty sets and no force closure",
          "[object_force_set][degenerate]") {
    // Minimal tensions that no balance of the null-space torque allows: the
    // tension polytope is empty, so is every set downstream.
    tgq::Grasp g = tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/N+1_2finger.json");
    g.fingers[0].min_tensions = g.fingers[0].max_tensions;
    for (auto arithmetic : {tgq::Arithmetic::Float, tgq::Arithmetic::Exact}) {
        CHECK(tgq::fingertip_force_set(g, 0, arithmetic).dimension == -1);
        CHECK(tgq::object_force_set(g, 0, arithmetic).dimension == -1);
    }
    CHECK_FALSE(tgq::quality(g).force_closure);
}
