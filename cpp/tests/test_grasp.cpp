// tgq::validate: every field of the contract is checked and the error names
// the first offending field with its full path and both sides of the story.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "tgq/errors.hpp"
#include "tgq/grasp.hpp"

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

tgq::Finger make_finger(const std::string& name, double x) {
    tgq::Finger f;
    f.name = name;
    f.base(0, 3) = x;
    f.dh.resize(3, 4);
    f.dh << 0, M_PI / 2, 0, 0, 0.05, 0, 0, 0, 0.03, 0, 0, 0;
    f.posture = Eigen::Vector3d(0.1, 0.4, 0.3);
    f.moment_arms.resize(3, 4);
    f.moment_arms << 0.01, -0.01, 0.01, -0.01, 0.01, 0.01, -0.01, -0.01, 0.008, 0.006, 0.006, -0.009;
    f.max_tensions = Eigen::Vector4d(3, 3, 3, 3);
    return f;
}

// Two fingers "a" and "b", one contact each: valid as built.
tgq::Grasp make_grasp() {
    tgq::Grasp g;
    g.torque_scale = 20;
    g.fingers = {make_finger("a", -0.1), make_finger("b", 0.1)};
    g.fingers[1].base.topLeftCorner<3, 3>() = Eigen::Vector3d(-1, -1, 1).asDiagonal();
    tgq::Contact c0, c1;
    c0.finger = "a";
    c0.normal = Eigen::Vector3d(1, 0, 0);
    c1.finger = "b";
    c1.normal = Eigen::Vector3d(-1, 0, 0);
    g.contacts = {c0, c1};
    return g;
}

// The message of the InvalidInput that validate throws for the grasp after
// `edit`; fails the test if validate accepts it or throws something else.
std::string error_after(const std::function<void(tgq::Grasp&)>& edit, std::string* field = nullptr) {
    tgq::Grasp g = make_grasp();
    edit(g);
    try {
        tgq::validate(g);
    } catch (const tgq::InvalidInput& e) {
        if (field) *field = e.field();
        return e.what();
    }
    FAIL("validate accepted the edited grasp");
    return "";
}

}  // namespace

TEST_CASE("a valid grasp passes and finger_index finds fingers", "[grasp]") {
    const tgq::Grasp g = make_grasp();
    REQUIRE_NOTHROW(tgq::validate(g));
    CHECK(g.finger_index("a") == 0);
    CHECK(g.finger_index("b") == 1);
    CHECK(g.finger_index("c") == -1);
    CHECK(g.finger_index("") == -1);
}

TEST_CASE("optional fields: min_tensions, coupling, cone_reference, torsion", "[grasp]") {
    tgq::Grasp g = make_grasp();
    g.fingers[0].min_tensions = Eigen::Vector4d(0, 0.5, 1, 3);  // min == max is allowed
    g.fingers[1].coupling.resize(3, 2);
    g.fingers[1].coupling << 1, 0, 0, 1, 0, 0.7;
    g.contacts[0].has_cone_reference = true;
    g.contacts[0].cone_reference = Eigen::Vector3d(0, 0, 1);
    g.contacts[1].torsional_friction = 0.01;
    REQUIRE_NOTHROW(tgq::validate(g));
    // The default reference is only used when it is not parallel: a stored
    // but unused reference must not be judged.
    g.contacts[0].has_cone_reference = false;
    g.contacts[0].cone_reference = Eigen::Vector3d(2, 0, 0);
    REQUIRE_NOTHROW(tgq::validate(g));
}

TEST_CASE("tension ranges", "[grasp]") {
    std::string field;
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].max_tensions[2] = -1; }, &field) ==
          "fingers[0].max_tensions[2]: expected a finite number >= 0, got -1");
    CHECK(field == "fingers[0].max_tensions[2]");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].max_tensions[0] = kInf; }) ==
          "fingers[1].max_tensions[0]: expected a finite number >= 0, got inf");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].min_tensions = Eigen::Vector4d(0, 5, 0, 0); }) ==
          "fingers[0].min_tensions[1]: expected <= max_tensions[1] = 3, got 5");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].min_tensions = Eigen::Vector4d(0, -0.5, 0, 0); }) ==
          "fingers[0].min_tensions[1]: expected a finite number >= 0, got -0.5");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].min_tensions = Eigen::Vector3d(0, 0, 0); }) ==
          "fingers[0].min_tensions: expected 4 numbers (one per moment_arms column) or none, got 3");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].max_tensions = Eigen::Vector3d(1, 1, 1); }) ==
          "fingers[1].max_tensions: expected 4 numbers (one per moment_arms column), got 3");
}

TEST_CASE("base pose", "[grasp]") {
    const std::string expected =
        "fingers[1].base: expected an orthonormal rotation (R^T R = I within 1e-9) with last row [0 0 0 1], got ";
    std::string msg = error_after([](tgq::Grasp& g) { g.fingers[1].base(0, 0) = -1.1; });
    CHECK(msg.rfind(expected, 0) == 0);
    CHECK(msg.find("-1.1") != std::string::npos);
    msg = error_after([](tgq::Grasp& g) { g.fingers[1].base(3, 2) = 0.5; });
    CHECK(msg == expected + "last row [0, 0, 0.5, 1]");
    msg = error_after([](tgq::Grasp& g) { g.fingers[1].base(2, 2) = -1; });  // a mirror
    CHECK(msg.rfind(expected, 0) == 0);
    CHECK(msg.find("reflection") != std::string::npos);
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].base(1, 3) = kNaN; }) ==
          "fingers[0].base[1][3]: expected a finite number, got nan");
    // Rounding far below the tolerance is not an error.
    tgq::Grasp g = make_grasp();
    g.fingers[0].base.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
    CHECK_NOTHROW(tgq::validate(g));
}

TEST_CASE("shapes of the finger matrices", "[grasp]") {
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].dh.conservativeResize(3, 3); }) ==
          "fingers[0].dh: expected n >= 1 rows of [a, alpha, d, theta_offset], got 3 rows of 3 numbers");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].dh.resize(0, 4); }) ==
          "fingers[0].dh: expected n >= 1 rows of [a, alpha, d, theta_offset], got 0 rows of 4 numbers");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].posture = Eigen::Vector2d(0, 0); }) ==
          "fingers[1].posture: expected 3 numbers (one per dh row), got 2");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].moment_arms.conservativeResize(2, 4); }) ==
          "fingers[0].moment_arms: expected 3 rows (one per dh row) of l >= 1 numbers (one per tendon), "
          "got 2 rows of 4 numbers");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].moment_arms.resize(3, 0); }) ==
          "fingers[0].moment_arms: expected 3 rows (one per dh row) of l >= 1 numbers (one per tendon), "
          "got 3 rows of 0 numbers");
    const std::string coupling = "fingers[1].coupling: expected 3 rows (one per dh row) of k numbers with 1 <= k <= 3, got ";
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].coupling = Eigen::MatrixXd::Identity(3, 4); }) ==
          coupling + "3 rows of 4 numbers");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].coupling = Eigen::MatrixXd::Identity(2, 2); }) ==
          coupling + "2 rows of 2 numbers");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].coupling.resize(3, 0); }) == coupling + "3 rows of 0 numbers");
}

TEST_CASE("NaN and infinity anywhere", "[grasp]") {
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].dh(2, 1) = kNaN; }) ==
          "fingers[0].dh[2][1]: expected a finite number, got nan");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].posture[2] = -kInf; }) ==
          "fingers[1].posture[2]: expected a finite number, got -inf");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].moment_arms(1, 3) = kNaN; }) ==
          "fingers[0].moment_arms[1][3]: expected a finite number, got nan");
    CHECK(error_after([](tgq::Grasp& g) {
              g.fingers[1].coupling = Eigen::MatrixXd::Identity(3, 3);
              g.fingers[1].coupling(2, 0) = kInf;
          }) == "fingers[1].coupling[2][0]: expected a finite number, got inf");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[1].normal[1] = kNaN; }) ==
          "contacts[1].normal[1]: expected a finite number, got nan");
    CHECK(error_after([](tgq::Grasp& g) {
              g.contacts[0].has_cone_reference = true;
              g.contacts[0].cone_reference = Eigen::Vector3d(0, kNaN, 1);
          }) == "contacts[0].cone_reference[1]: expected a finite number, got nan");
    CHECK(error_after([](tgq::Grasp& g) { g.torque_origin[0] = kInf; }) ==
          "grasp.torque_origin[0]: expected a finite number, got inf");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[0].friction = kNaN; }) ==
          "contacts[0].friction: expected a finite number > 0, got nan");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[0].torsional_friction = kNaN; }) ==
          "contacts[0].torsional_friction: expected a finite number >= 0, got nan");
}

TEST_CASE("torque scale", "[grasp]") {
    for (double bad : {0.0, -1.0, kInf, kNaN}) {
        std::string field;
        const std::string msg = error_after([bad](tgq::Grasp& g) { g.torque_scale = bad; }, &field);
        CHECK(field == "grasp.torque_scale");
        CHECK(msg.rfind("grasp.torque_scale: expected a finite number > 0, got ", 0) == 0);
    }
}

TEST_CASE("finger names", "[grasp]") {
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[1].name = "a"; }) ==
          "fingers[1].name: expected a unique finger name (it is used by an earlier finger), got \"a\"");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers[0].name = ""; }) ==
          "fingers[0].name: expected a nonempty string, got \"\"");
    CHECK(error_after([](tgq::Grasp& g) { g.fingers.clear(); }) == "fingers: expected at least one finger, got none");
}

TEST_CASE("contacts", "[grasp]") {
    CHECK(error_after([](tgq::Grasp& g) { g.contacts.clear(); }) == "contacts: expected at least one contact, got none");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[0].finger = "c"; }) ==
          "contacts[0].finger: expected the name of a finger (one of \"a\", \"b\"), got \"c\"");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[1].finger = "a"; }) ==
          "contacts[1].finger: expected a finger not used by another contact (contacts[0] uses \"a\"), got \"a\"");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[1].normal.setZero(); }) ==
          "contacts[1].normal: expected a nonzero vector, got [0, 0, 0]");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[0].friction = 0; }) ==
          "contacts[0].friction: expected a finite number > 0, got 0");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[0].friction = -0.2; }) ==
          "contacts[0].friction: expected a finite number > 0, got -0.2");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[0].cone_edges = 2; }) ==
          "contacts[0].cone_edges: expected an integer >= 3, got 2");
    CHECK(error_after([](tgq::Grasp& g) { g.contacts[1].torsional_friction = -0.1; }) ==
          "contacts[1].torsional_friction: expected a finite number >= 0, got -0.1");
    CHECK(error_after([](tgq::Grasp& g) {
              g.contacts[1].has_cone_reference = true;
              g.contacts[1].cone_reference = Eigen::Vector3d(2, 0, 0);
          }) == "contacts[1].cone_reference: expected a nonzero vector not parallel to the normal [-1, 0, 0], "
                "got [2, 0, 0]");
    CHECK(error_after([](tgq::Grasp& g) {
              g.contacts[1].has_cone_reference = true;
              g.contacts[1].cone_reference = Eigen::Vector3d(0, 0, 0);
          }) == "contacts[1].cone_reference: expected a nonzero vector not parallel to the normal [-1, 0, 0], "
                "got [0, 0, 0]");
    // A tiny tilt is a legitimate (if odd) reference.
    tgq::Grasp g = make_grasp();
    g.contacts[1].has_cone_reference = true;
    g.contacts[1].cone_reference = Eigen::Vector3d(1, 1e-6, 0);
    CHECK_NOTHROW(tgq::validate(g));
    // Normals need not be unit: they are normalised where used.
    g.contacts[1].normal = Eigen::Vector3d(-3e-5, 0, 0);
    CHECK_NOTHROW(tgq::validate(g));
}

TEST_CASE("the first offending field is reported", "[grasp]") {
    // Errors in file order: grasp before fingers before contacts, and
    // earlier items before later ones.
    CHECK(error_after([](tgq::Grasp& g) {
              g.contacts[0].friction = 0;
              g.fingers[1].posture[0] = kNaN;
              g.torque_scale = -1;
          }).rfind("grasp.torque_scale:", 0) == 0);
    CHECK(error_after([](tgq::Grasp& g) {
              g.contacts[0].friction = 0;
              g.fingers[1].posture[0] = kNaN;
          }).rfind("fingers[1].posture[0]:", 0) == 0);
    CHECK(error_after([](tgq::Grasp& g) {
              g.contacts[1].cone_edges = 1;
              g.contacts[0].friction = 0;
          }).rfind("contacts[0].friction:", 0) == 0);
}

// Pins kParallelTol = 1e-9 (grasp.cpp): a cone reference at sin 3e-9 from
// the contact normal is accepted, one at sin 3e-10 refused, so moving the
// tolerance 10x either way breaks one of the two.
TEST_CASE("a cone reference is parallel to the normal within sin 1e-9", "[grasp][tolerance]") {
    for (const auto& [s, ok] : {std::pair{3e-9, true}, std::pair{3e-10, false}}) {
        tgq::Grasp g = make_grasp();
        g.contacts[0].has_cone_reference = true;
        g.contacts[0].cone_reference = Eigen::Vector3d(std::sqrt(1 - s * s), s, 0);  // normal (1, 0, 0)
        if (ok) {
            CHECK_NOTHROW(tgq::validate(g));
        } else {
            CHECK_THROWS_AS(tgq::validate(g), tgq::InvalidInput);
        }
    }
}
