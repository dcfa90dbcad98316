// The inscribed friction pyramid: k edges by the spec's formula
// n + mu (cos(2 pi j/k) t + sin(2 pi j/k) n x t), and its reference rule.
#include <catch2/catch.hpp>

#include <cmath>

#include "tgq/errors.hpp"
#include "tgq/friction_cone.hpp"

namespace {

const double kPi = std::acos(-1.0);

tgq::Grasp one_contact(const Eigen::Vector3d& normal, double mu = 0.5, int k = 8) {
    tgq::Grasp g;
    tgq::Contact c;
    c.finger = "f";
    c.normal = normal;
    c.friction = mu;
    c.cone_edges = k;
    g.contacts = {c};
    return g;
}

Eigen::MatrixX3d spec_edges(const Eigen::Vector3d& n, const Eigen::Vector3d& t, double mu, int k) {
    Eigen::MatrixX3d e(k, 3);
    for (int j = 0; j < k; ++j) {
        const double th = 2 * kPi * j / k;
        e.row(j) = (n + mu * (std::cos(th) * t + std::sin(th) * n.cross(t))).transpose();
    }
    return e;
}

}  // namespace

TEST_CASE("the pyramid has k edges at the friction angle", "[friction_cone]") {
    const Eigen::Vector3d n = Eigen::Vector3d(1, -2, 2) / 3;
    for (int k : {3, 4, 5, 8, 17}) {
        for (double mu : {0.1, 0.5, 1.3}) {
            const Eigen::MatrixX3d e = tgq::friction_cone(one_contact(n, mu, k), 0);
            REQUIRE(e.rows() == k);
            for (int j = 0; j < k; ++j) {
                const Eigen::Vector3d v = e.row(j).transpose();
                CHECK(v.dot(n) == Approx(1.0).epsilon(1e-14));
                CHECK((v - v.dot(n) * n).norm() == Approx(mu).epsilon(1e-14));
                // Consecutive edges turn counter-clockwise about n by 2 pi / k.
                const Eigen::Vector3d w = e.row((j + 1) % k).transpose();
                const Eigen::Vector3d a = v - n, b = w - n;
                CHECK(std::atan2(a.cross(b).dot(n), a.dot(b)) == Approx(2 * kPi / k).epsilon(1e-12));
            }
        }
    }
}

TEST_CASE("an explicit reference follows the spec's formula", "[friction_cone]") {
    // Neither the normal nor the reference is unit, and the reference has a
    // normal component: only its tangential direction may matter.
    tgq::Grasp g = one_contact(Eigen::Vector3d(0, 0, 2), 0.4, 6);
    g.contacts[0].has_cone_reference = true;
    g.contacts[0].cone_reference = Eigen::Vector3d(3, 3, 5);
    const Eigen::Vector3d n(0, 0, 1), t = Eigen::Vector3d(1, 1, 0).normalized();
    CHECK((tgq::friction_cone(g, 0) - spec_edges(n, t, 0.4, 6)).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("the default reference is x, or y when x is parallel to the normal", "[friction_cone]") {
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
    CHECK((tgq::friction_cone(one_contact(y), 0) - spec_edges(y, x, 0.5, 8)).cwiseAbs().maxCoeff() < 1e-15);
    CHECK((tgq::friction_cone(one_contact(-z, 0.5, 4), 0) - spec_edges(-z, x, 0.5, 4)).cwiseAbs().maxCoeff() < 1e-15);
    // Oblique normal: t is the unit tangential part of x.
    const Eigen::Vector3d n = Eigen::Vector3d(1, 1, 0).normalized();
    const Eigen::Vector3d t = Eigen::Vector3d(1, -1, 0).normalized();
    CHECK((tgq::friction_cone(one_contact(n), 0) - spec_edges(n, t, 0.5, 8)).cwiseAbs().maxCoeff() < 1e-15);
    for (const Eigen::Vector3d& along_x : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-2.5, 0, 0)}) {
        const Eigen::Vector3d nx = along_x.normalized();
        CHECK((tgq::friction_cone(one_contact(along_x), 0) - spec_edges(nx, y, 0.5, 8)).cwiseAbs().maxCoeff() < 1e-15);
    }
}

TEST_CASE("a contact index out of range is an InvalidInput", "[friction_cone]") {
    const tgq::Grasp g = one_contact(Eigen::Vector3d::UnitZ());
    try {
        tgq::friction_cone(g, 1);
        FAIL("friction_cone accepted contact 1 of 1");
    } catch (const tgq::InvalidInput& e) {
        CHECK(e.field() == "contact");
    }
}
