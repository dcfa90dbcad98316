// Fingertip force sets (strong sense) against hand-derived answers: a square
// Jacobian with antagonistic tendon pairs maps the tension box onto a
// parallelepiped; the paper's fingers give the vertex counts of its setup.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "stages/stages.hpp"
#include "tgq/errors.hpp"
#include "tgq/fingertip_force_set.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/kinematics.hpp"

namespace {

const double kPi = std::acos(-1.0);
const tgq::Arithmetic kBoth[] = {tgq::Arithmetic::Float, tgq::Arithmetic::Exact};

// A 3-joint arm (yaw, then two pitches) at a bent posture, one antagonistic
// pair of arm r per joint, pair i limited to tmax[i].
tgq::Grasp arm_grasp(const Eigen::Vector3d& tmax, double r = 0.01) {
    tgq::Finger f;
    f.name = "arm";
    f.dh.resize(3, 4);
    f.dh << 0, kPi / 2, 0, 0, 0.05, 0, 0, 0, 0.05, 0, 0, 0;
    f.posture = Eigen::Vector3d(0.3, 0.7, -1.2);
    f.moment_arms = Eigen::MatrixXd::Zero(3, 6);
    f.max_tensions.resize(6);
    for (int i = 0; i < 3; ++i) {
        f.moment_arms(i, 2 * i) = r;
        f.moment_arms(i, 2 * i + 1) = -r;
        f.max_tensions(2 * i) = f.max_tensions(2 * i + 1) = tmax(i);
    }
    tgq::Grasp g;
    g.fingers = {f};
    tgq::Contact c;
    c.finger = "arm";
    c.normal = Eigen::Vector3d::UnitX();
    g.contacts = {c};
    tgq::validate(g);
    return g;
}

// Largest distance from a row of `a` to its nearest row of `b`.
double one_sided_distance(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
    double worst = 0;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        worst = std::max(worst, (b.rowwise() - a.row(i)).rowwise().norm().minCoeff());
    return worst;
}

// Every vertex obeys every face inequality, and the face's own vertices are on it.
void check_faces(const tgq::Polytope3& p, double tol) {
    REQUIRE(p.normals.rows() == static_cast<Eigen::Index>(p.faces.size()));
    for (std::size_t f = 0; f < p.faces.size(); ++f) {
        CHECK(p.normals.row(f).norm() == Approx(1.0).epsilon(1e-12));
        const Eigen::VectorXd s = p.vertices * p.normals.row(f).transpose();
        CHECK(s.maxCoeff() <= p.offsets(f) + tol);
        for (int v : p.faces[f]) CHECK(std::abs(s(v) - p.offsets(f)) <= tol);
    }
}

tgq::Grasp paper(const std::string& file) { return tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + file); }

}  // namespace

TEST_CASE("antagonistic pairs on a square Jacobian give the predicted parallelepiped", "[fingertip_force_set]") {
    const Eigen::Vector3d tmax(10, 20, 30);
    const double r = 0.01;
    const tgq::Grasp g = arm_grasp(tmax, r);
    const Eigen::Matrix3d jac = tgq::finger_kinematics(g.fingers[0]).jacobian;
    // J^T f = R T with R T = r (T+ - T-) per joint, which ranges over r [-tmax, tmax].
    Eigen::MatrixX3d corners(8, 3);
    for (int m = 0; m < 8; ++m) {
        Eigen::Vector3d torque;
        for (int i = 0; i < 3; ++i) torque(i) = ((m >> i) & 1 ? r : -r) * tmax(i);
        corners.row(m) = jac.transpose().fullPivLu().solve(torque).transpose();
    }
    for (const auto arithmetic : kBoth) {
        const tgq::Polytope3 s = tgq::fingertip_force_set(g, 0, arithmetic);
        CHECK(s.dimension == 3);
        REQUIRE(s.vertices.rows() == 8);
        REQUIRE(s.faces.size() == 6);
        for (const auto& f : s.faces) CHECK(f.size() == 4);
        CHECK(one_sided_distance(corners, s.vertices) < 1e-9);
        check_faces(s, 1e-9);
        CHECK(s.exact_vertices.size() == (arithmetic == tgq::Arithmetic::Exact ? 8u : 0u));
    }
}

TEST_CASE("minimum tensions shrink the parallelepiped symmetrically", "[fingertip_force_set]") {
    tgq::Grasp g = arm_grasp(Eigen::Vector3d(10, 20, 30));
    g.fingers[0].min_tensions = Eigen::VectorXd::Constant(6, 4.0);
    tgq::Grasp narrower = arm_grasp(Eigen::Vector3d(6, 16, 26));
    // Each pair's net tension T+ - T- spans +-(tmax - tmin) either way.
    for (const auto arithmetic : kBoth) {
        const auto a = tgq::fingertip_force_set(g, 0, arithmetic);
        const auto b = tgq::fingertip_force_set(narrower, 0, arithmetic);
        REQUIRE(a.vertices.rows() == 8);
        REQUIRE(b.vertices.rows() == 8);
        CHECK(one_sided_distance(a.vertices, b.vertices) < 1e-9);
    }
}

TEST_CASE("the paper fingers: 2N has 12 vertices, N+1 has 17", "[fingertip_force_set][paper]") {
    const tgq::Grasp two_n = paper("2N_2finger.json");
    for (const auto arithmetic : kBoth) {
        const auto s = tgq::fingertip_force_set(two_n, 0, arithmetic);
        CHECK(s.dimension == 3);
        CHECK(s.vertices.rows() == 12);  // a hexagonal prism
        CHECK(s.faces.size() == 8);
        check_faces(s, 1e-9 * s.vertices.cwiseAbs().maxCoeff());
    }
    const tgq::Grasp n_plus_1 = paper("N+1_2finger.json");
    const auto f = tgq::fingertip_force_set(n_plus_1, 0);
    CHECK(f.dimension == 3);
    CHECK(f.vertices.rows() == 17);
    const double scale = f.vertices.cwiseAbs().maxCoeff();
    check_faces(f, 1e-9 * scale);
    // In exact arithmetic on the once-rounded inputs a vertex where more than
    // three constraints meet may split into a cluster of nearby vertices; the
    // set itself must still be the float one.
    const auto e = tgq::fingertip_force_set(n_plus_1, 0, tgq::Arithmetic::Exact);
    CHECK(e.vertices.rows() >= 17);
    CHECK(one_sided_distance(f.vertices, e.vertices) < 1e-9 * scale);
    CHECK(one_sided_distance(e.vertices, f.vertices) < 1e-9 * scale);
}

TEST_CASE("zero tensions leave the single zero force", "[fingertip_force_set][degenerate]") {
    for (tgq::Grasp g : {arm_grasp(Eigen::Vector3d(1, 1, 1)), paper("N+1_2finger.json")}) {
        g.fingers[0].max_tensions.setZero();
        for (const auto arithmetic : kBoth) {
            const auto s = tgq::fingertip_force_set(g, 0, arithmetic);
            CHECK(s.dimension == 0);
            REQUIRE(s.vertices.rows() == 1);
            CHECK(s.vertices.row(0).norm() == 0.0);
            CHECK(s.faces.empty());
        }
    }
}

TEST_CASE("a finger index out of range is an InvalidInput", "[fingertip_force_set]") {
    const tgq::Grasp g = arm_grasp(Eigen::Vector3d(1, 1, 1));
    CHECK_THROWS_AS(tgq::fingertip_force_set(g, 1), tgq::InvalidInput);
    CHECK_THROWS_AS(tgq::fingertip_force_set(g, -1), tgq::InvalidInput);
}

// A finger of another's design gets its set by the map between the bases
// (rebased_fingertip_set) instead of a hull; the oracle is the direct build
// of the same finger. The third finger's base is orthonormal only to 4e-10,
// which the file format allows: a map that took the bases for rotations
// (A A_like^T) is off by that much, 1000 times the tolerance here.
TEST_CASE("a finger of another's design maps that one's set by the bases", "[fingertip_force_set][paper]") {
    tgq::Grasp g = paper("2N_3finger.json");
    g.fingers[2].base.topLeftCorner<3, 3>() *= Eigen::Vector3d(1 + 4e-10, 1 - 3e-10, 1 + 2e-10).asDiagonal();
    tgq::validate(g);
    tgq::FingerKinematics kin0, kin, kin_direct;
    tgq::detail::Hull3<double> tip0, tip, direct;
    const int k0 = tgq::detail::unit_scaled_fingertip_set(g.fingers[0], "fingers[0]", kin0, tip0);
    for (int i : {1, 2}) {
        REQUIRE(tgq::detail::same_design_but_base(g.fingers[i], g.fingers[0]));
        const std::string field = "fingers[" + std::to_string(i) + "]";
        const int k = tgq::detail::rebased_fingertip_set(g.fingers[i], field, g.fingers[0], tip0, kin, tip);
        CHECK(k == tgq::detail::unit_scaled_fingertip_set(g.fingers[i], field, kin_direct, direct));
        CHECK(k == k0);
        CHECK((kin.fingertip - kin_direct.fingertip).norm() == 0.0);
        const auto a = tgq::detail::to_public(tip), b = tgq::detail::to_public(direct);
        const double scale = b.vertices.cwiseAbs().maxCoeff();
        REQUIRE(a.vertices.rows() == b.vertices.rows());
        CHECK(a.faces.size() == b.faces.size());
        CHECK(one_sided_distance(a.vertices, b.vertices) < 1e-13 * scale);
        CHECK(one_sided_distance(b.vertices, a.vertices) < 1e-13 * scale);
        check_faces(a, 1e-13 * scale);  // mapped planes still hold their faces' vertices
        for (const auto& h : tip.halfspaces)
            for (const auto& v : tip.vertices)
                CHECK(h.a[0] * v[0] + h.a[1] * v[1] + h.a[2] * v[2] - h.b <=
                      1e-13 * scale * std::sqrt(h.a[0] * h.a[0] + h.a[1] * h.a[1] + h.a[2] * h.a[2]));
    }
    // Any other difference than the base is another design.
    tgq::Finger other = g.fingers[1];
    other.max_tensions(3) *= 1 + 1e-15;
    CHECK_FALSE(tgq::detail::same_design_but_base(other, g.fingers[0]));
    other = g.fingers[1];
    other.coupling = Eigen::MatrixXd::Identity(other.joints(), other.joints());
    CHECK_FALSE(tgq::detail::same_design_but_base(other, g.fingers[0]));
    other = g.fingers[1];
    other.posture(1) = -other.posture(1);
    CHECK_FALSE(tgq::detail::same_design_but_base(other, g.fingers[0]));
}
