// The LP route of the quality (whole hands): agreement with the Minkowski
// route on Minkowski-shaped grasps (the sum route is an independent program:
// per-contact polytopes summed, no linear program), and the properties any
// right answer has on coupled grasps: a contact that loads no joint makes
// the set unbounded, adding a contact never lowers the quality, a shared
// tendon is at most as strong as two private copies, unbalanceable minimal
// tensions leave an empty set, and a box of palm contacts all of wrench space.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>

#include "tgq/errors.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/quality.hpp"

namespace {

const std::string kDir = std::string(TGQ_DATA_DIR) + "/grasps/";

tgq::Grasp two_finger() { return tgq::read_grasp(kDir + "valid_two_finger.json"); }

tgq::QualityResult q_of(const tgq::Grasp& g, tgq::Route route, tgq::Arithmetic a = tgq::Arithmetic::Float) {
    tgq::QualityOptions o;
    o.route = route;
    o.arithmetic = a;
    return tgq::quality(g, o);
}

tgq::Contact palm_contact(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
    tgq::Contact c;
    c.finger = "palm";
    c.link = 0;
    c.point = point;
    c.normal = normal;
    c.friction = 0.5;
    c.cone_edges = 4;
    return c;
}

tgq::Finger palm() {
    tgq::Finger p;
    p.name = "palm";
    p.dh.resize(0, 4);
    return p;
}

}  // namespace

TEST_CASE("hand quality: a Minkowski-shaped grasp gives the sum route's answer", "[hand_quality]") {
    // The paper's two-finger baselines (the sum route needs full-rank fingertip Jacobians).
    const std::string file = GENERATE(std::string("N+1_2finger.json"), std::string("2N_2finger.json"));
    const tgq::Grasp g = tgq::read_grasp(kDir + "paper/" + file);
    const auto sum = q_of(g, tgq::Route::Sum), lp = q_of(g, tgq::Route::LP);
    CHECK(sum.route == "sum");
    CHECK(lp.route == "lp");
    REQUIRE(sum.force_closure == lp.force_closure);
    CHECK(std::fabs(lp.value - sum.value) <= 1e-12 * sum.value);
    CHECK(lp.bounded);
    // The baselines are symmetric: their binding facets tie, so the two routes may report
    // different ones, each at the quality's distance.
    CHECK(std::fabs(lp.binding.normal.norm() - 1) < 1e-12);
    CHECK(std::fabs(lp.binding.offset - lp.value) <= 1e-12 * lp.value);
    const auto exact_sum = q_of(g, tgq::Route::Sum, tgq::Arithmetic::Exact);
    const auto exact_lp = q_of(g, tgq::Route::LP, tgq::Arithmetic::Exact);
    CHECK(exact_lp.value_squared == exact_sum.value_squared);
    CHECK(q_of(g, tgq::Route::Auto).route == "sum");
}

TEST_CASE("hand quality: a palm contact makes the set unbounded and never lowers the quality", "[hand_quality]") {
    tgq::Grasp g = two_finger();
    const double before = q_of(g, tgq::Route::LP).value;
    g.format_version = 2;
    g.fingers.push_back(palm());
    g.contacts.push_back(palm_contact(Eigen::Vector3d(0, -0.02, 0.01), Eigen::Vector3d(0, 1, 0)));
    const auto r = q_of(g, tgq::Route::Auto);
    CHECK(r.route == "lp");
    CHECK_FALSE(r.bounded);
    REQUIRE_FALSE(r.recession_directions.empty());
    CHECK(std::fabs(r.recession_directions[0].norm() - 1) < 1e-12);
    CHECK(r.value >= before * (1 - 1e-12));
    CHECK(std::isfinite(r.value));
    // A second contact on the same finger adds to the set too.
    tgq::Grasp h = g;
    tgq::Contact extra = g.contacts[0];
    extra.link = 2;
    extra.point = Eigen::Vector3d(-0.01, 0.0, 0.0);
    h.contacts.push_back(extra);
    CHECK(q_of(h, tgq::Route::LP).value >= r.value * (1 - 1e-12));
    tgq::QualityOptions sum;
    sum.route = tgq::Route::Sum;
    CHECK_THROWS_AS(tgq::quality(g, sum), tgq::InvalidInput);
}

TEST_CASE("hand quality: a shared tendon is at most two private copies", "[hand_quality]") {
    tgq::Grasp priv = two_finger();
    priv.format_version = 2;
    // Each finger's first tendon, privately, against one tendon both share.
    tgq::Grasp shared = priv;
    const double cap = 20;
    for (auto* g : {&priv, &shared})
        for (auto& f : g->fingers) {
            f.moment_arms.col(0) *= 0.5;
            f.max_tensions(0) = cap;
            if (f.min_tensions.size()) f.min_tensions(0) = 0;
        }
    for (auto& f : shared.fingers) {
        const Eigen::VectorXd arms = f.moment_arms.col(0);
        f.shared_moment_arms["flexor"] = arms;
        const Eigen::Index l = f.moment_arms.cols();
        f.moment_arms = f.moment_arms.rightCols(l - 1).eval();
        f.max_tensions = f.max_tensions.tail(l - 1).eval();
        if (f.min_tensions.size()) f.min_tensions = f.min_tensions.tail(l - 1).eval();
    }
    shared.tendons.push_back({"flexor", cap, 0});
    const double qp = q_of(priv, tgq::Route::LP).value, qs = q_of(shared, tgq::Route::LP).value;
    CHECK(qs <= qp * (1 + 1e-12));
    CHECK(qs > 0);
    CHECK(qs < qp * (1 - 1e-6));  // here the coupling costs quality
}

TEST_CASE("hand quality: minimal tensions nothing balances leave an empty set", "[hand_quality]") {
    tgq::Grasp g = two_finger();
    g.format_version = 2;
    tgq::Finger idle = g.fingers[0];
    idle.name = "idle";
    idle.moment_arms.resize(3, 0);
    idle.max_tensions.resize(0);
    idle.min_tensions.resize(0);
    idle.shared_moment_arms["tonic"] = Eigen::Vector3d(0.01, 0.01, 0.01);
    g.fingers.push_back(idle);
    g.tendons.push_back({"tonic", 5, 5});  // always pulling, on a finger touching nothing
    const auto r = q_of(g, tgq::Route::LP);
    CHECK(r.value == 0);
    CHECK_FALSE(r.force_closure);
    const auto e = q_of(g, tgq::Route::LP, tgq::Arithmetic::Exact);
    CHECK(e.value_squared == "0");
}

TEST_CASE("hand quality: palm contacts all round a box span wrench space", "[hand_quality]") {
    tgq::Grasp g = two_finger();
    g.format_version = 2;
    g.fingers.push_back(palm());
    g.contacts.clear();
    for (int axis = 0; axis < 3; ++axis)
        for (int sgn : {1, -1})
            for (int off : {1, -1}) {
                Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
                p(axis) = -0.05 * sgn;
                p((axis + 1) % 3) = 0.02 * off;
                n(axis) = sgn;
                g.contacts.push_back(palm_contact(p, n));
            }
    const auto r = q_of(g, tgq::Route::LP);
    CHECK(std::isinf(r.value));
    CHECK(r.force_closure);
    CHECK_FALSE(r.bounded);
    const auto e = q_of(g, tgq::Route::LP, tgq::Arithmetic::Exact);
    CHECK(e.value_squared == "inf");
    // Half of them (one side of each axis) leave a finite quality of 0: no closure.
    g.contacts.resize(2);
    const auto half = q_of(g, tgq::Route::LP);
    CHECK(half.value == 0);
    CHECK_FALSE(half.force_closure);
}
