// Contact wrenches: w = [f; lambda d x f] per object force vertex f, and a
// soft contact's pair [f; lambda d x f +- lambda gamma (f . n) n].
#include <catch2/catch.hpp>

#include <string>

#include "tgq/contact_wrenches.hpp"
#include "tgq/errors.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/object_force_set.hpp"

namespace {

tgq::Grasp paper(const std::string& file) { return tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + file); }

using Wrench = Eigen::Matrix<double, 1, 6>;

// Distance from w to the nearest row of `ws`.
double distance(const Eigen::Matrix<double, Eigen::Dynamic, 6>& ws, const Wrench& w) {
    return (ws.rowwise() - w).rowwise().norm().minCoeff();
}

}  // namespace

TEST_CASE("a hard contact gives one wrench [f; lambda d x f] per object force vertex", "[contact_wrenches]") {
    tgq::Grasp g = paper("2N_2finger.json");
    for (auto& c : g.contacts) c.torsional_friction = 0.0;
    // Off-centre torque origin: d is relative to it.
    g.torque_origin = Eigen::Vector3d(0.01, -0.02, 0.005);
    g.torque_scale = 7.5;
    for (const auto arithmetic : {tgq::Arithmetic::Float, tgq::Arithmetic::Exact}) {
        for (int c = 0; c < 2; ++c) {
            const auto obj = tgq::object_force_set(g, c, arithmetic);
            const auto cw = tgq::contact_wrenches(g, c, arithmetic);
            REQUIRE(cw.wrenches.rows() == obj.vertices.rows());
            CHECK(cw.point.norm() == Approx(0.06).epsilon(1e-12));  // on the sphere
            const Eigen::Vector3d d = cw.point - g.torque_origin;
            const double scale = obj.vertices.cwiseAbs().maxCoeff();
            for (Eigen::Index i = 0; i < obj.vertices.rows(); ++i) {
                const Eigen::Vector3d f = obj.vertices.row(i).transpose();
                Wrench w;
                w << f.transpose(), g.torque_scale * d.cross(f).transpose();
                CHECK(distance(cw.wrenches, w) < 1e-12 * scale);
            }
            const std::size_t exact_rows = arithmetic == tgq::Arithmetic::Exact ? static_cast<std::size_t>(obj.vertices.rows()) : 0;
            CHECK(cw.exact_wrenches.size() == exact_rows);
        }
    }
}

TEST_CASE("a soft contact doubles the wrenches with +- lambda gamma (f . n) n", "[contact_wrenches]") {
    tgq::Grasp g = paper("N+1_2finger.json");
    const double gamma = g.contacts[1].torsional_friction;
    REQUIRE(gamma > 0);
    tgq::Grasp hard = g;
    hard.contacts[1].torsional_friction = 0;
    const double lambda = g.torque_scale;
    const Eigen::Vector3d n = g.contacts[1].normal.normalized();
    for (const auto arithmetic : {tgq::Arithmetic::Float, tgq::Arithmetic::Exact}) {
        const auto obj = tgq::object_force_set(g, 1, arithmetic);
        const auto soft = tgq::contact_wrenches(g, 1, arithmetic);
        const auto point = tgq::contact_wrenches(hard, 1, arithmetic);
        REQUIRE(obj.vertices.rows() == 11);
        REQUIRE(point.wrenches.rows() == 11);
        REQUIRE(soft.wrenches.rows() == 22);
        const Eigen::Vector3d d = soft.point - g.torque_origin;
        const double scale = obj.vertices.cwiseAbs().maxCoeff();
        for (Eigen::Index i = 0; i < obj.vertices.rows(); ++i) {
            const Eigen::Vector3d f = obj.vertices.row(i).transpose();
            const Eigen::Vector3d m = lambda * d.cross(f), tau = lambda * gamma * f.dot(n) * n;
            Wrench plus, minus, base;
            plus << f.transpose(), (m + tau).transpose();
            minus << f.transpose(), (m - tau).transpose();
            base << f.transpose(), m.transpose();
            CHECK(distance(soft.wrenches, plus) < 1e-12 * scale);
            CHECK(distance(soft.wrenches, minus) < 1e-12 * scale);
            CHECK(distance(point.wrenches, base) < 1e-12 * scale);
        }
    }
}

TEST_CASE("a contact naming no finger is an InvalidInput naming the field", "[contact_wrenches]") {
    tgq::Grasp g = paper("N+1_2finger.json");
    g.contacts[1].finger = "thumb";
    try {
        tgq::contact_wrenches(g, 1);
        FAIL("contact_wrenches accepted an unknown finger");
    } catch (const tgq::InvalidInput& e) {
        CHECK(e.field() == "contacts[1].finger");
    }
    CHECK_THROWS_AS(tgq::contact_wrenches(g, 2), tgq::InvalidInput);
}
