// The support-function construction of fingertip force sets against the
// reference enumeration of every basic solution of the tension slice, on
// random fingers: generic ones and degenerate ones (moment arms on a coarse
// grid so that many vertices are exactly coplanar, duplicated and opposed
// tendons, zero rows, fixed tensions, minimum tensions, 3 to 6 joints,
// coupling). Exact: the vertex sets must be identical. Float: the same
// vertex count and the same vertices to rounding.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "hull_oracles.hpp"
#include "stages/stages.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/errors.hpp"
#include "tgq/kinematics.hpp"

namespace {

using tgq::detail::Exact;
using tgq::detail::Hull3;
using tgq::detail::V3;

const double kPi = std::acos(-1.0);

struct Case {
    tgq::Finger finger;
    bool degenerate = false;
};

Case random_finger(std::mt19937& rng, int index) {
    std::uniform_real_distribution<double> u(0, 1);
    auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    Case c;
    c.degenerate = index % 2 == 1;
    tgq::Finger& f = c.finger;
    f.name = "f";
    const int n = 3 + pick(4);                       // 3..6 joints
    const int l = std::min(n + 1 + pick(5), 9);      // up to 9 tendons (exact enumeration stays fast)
    f.dh.resize(n, 4);
    for (int i = 0; i < n; ++i) {
        const double alpha = i == 0 ? kPi / 2 : (i == 1 && n > 4 ? -kPi / 2 : 0.0);
        f.dh.row(i) << 0.02 + 0.04 * u(rng), alpha, i == 0 ? 0.01 * u(rng) : 0.0, 0.0;
    }
    f.posture.resize(n);
    for (int i = 0; i < n; ++i) f.posture(i) = 0.2 + 0.9 * u(rng) * (i % 2 ? -1 : 1);
    f.moment_arms.resize(n, l);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < l; ++j) {
            if (c.degenerate) {
                // a coarse grid: equal and opposite arms give exact ties
                f.moment_arms(i, j) = 0.002 * (pick(5) - 2);
            } else {
                f.moment_arms(i, j) = (u(rng) < 0.15 ? 0.0 : (u(rng) < 0.5 ? -1 : 1) * (0.002 + 0.008 * u(rng)));
            }
        }
    f.max_tensions.resize(l);
    for (int j = 0; j < l; ++j) f.max_tensions(j) = c.degenerate ? 10.0 * (1 + pick(2)) : 5 + 20 * u(rng);
    if (c.degenerate) {
        if (l >= 2 && pick(2)) f.moment_arms.col(l - 1) = f.moment_arms.col(0);   // duplicated tendon
        if (l >= 3 && pick(2)) f.moment_arms.col(l - 2) = -f.moment_arms.col(1);  // opposed tendon
        if (pick(3) == 0) f.moment_arms.row(pick(n)).setZero();                    // a joint no tendon crosses
    }
    if (pick(3) == 0) {
        f.min_tensions = Eigen::VectorXd::Zero(l);
        for (int j = 0; j < l; ++j) f.min_tensions(j) = std::floor(f.max_tensions(j) * 0.3 * u(rng));
        if (c.degenerate) f.min_tensions(0) = f.max_tensions(0);  // a fixed tension
    }
    if (n >= 5 && pick(3) == 0) {
        // the last two joints coupled 1:1
        f.coupling = Eigen::MatrixXd::Zero(n, n - 1);
        for (int i = 0; i < n - 1; ++i) f.coupling(i, i) = 1;
        f.coupling(n - 1, n - 2) = 1;
    }
    return c;
}

template <class NT>
std::vector<V3<NT>> sorted_vertices(const Hull3<NT>& h) {
    std::vector<V3<NT>> v = h.vertices;
    std::sort(v.begin(), v.end());
    return v;
}

double hausdorff(const std::vector<V3<double>>& a, const std::vector<V3<double>>& b) {
    double worst = 0;
    for (int pass = 0; pass < 2; ++pass) {
        const auto& x = pass ? b : a;
        const auto& y = pass ? a : b;
        for (const auto& p : x) {
            double best = INFINITY;
            for (const auto& q : y)
                best = std::min(best, std::max({std::fabs(p[0] - q[0]), std::fabs(p[1] - q[1]), std::fabs(p[2] - q[2])}));
            worst = std::max(worst, best);
        }
    }
    return worst;
}

}  // namespace

TEST_CASE("support hull equals the enumeration on random fingers, exact and float", "[fingertip_force_set][support]") {
    std::mt19937 rng(20261217);
    int compared = 0, degenerate = 0, ties = 0, proved = 0, solid = 0;
    for (int index = 0; index < 120; ++index) {
        const Case c = random_finger(rng, index);
        tgq::FingerKinematics kin;
        try {
            kin = tgq::finger_kinematics(c.finger, "f");
        } catch (const tgq::Error&) {
            continue;
        }
        Hull3<Exact> ee, es;
        try {
            ee = tgq::detail::fingertip_set_enumerated<Exact>(c.finger, kin, "f");
        } catch (const tgq::DegenerateInput&) {
            CHECK_THROWS_AS(tgq::detail::fingertip_set_support<Exact>(c.finger, kin, "f"), tgq::DegenerateInput);
            continue;
        }
        es = tgq::detail::fingertip_set_support<Exact>(c.finger, kin, "f");
        INFO("case " << index << ", " << c.finger.joints() << " joints, " << c.finger.tendons() << " tendons");
        CHECK(es.dimension == ee.dimension);
        REQUIRE(es.vertices.size() == ee.vertices.size());
        CHECK(sorted_vertices(es) == sorted_vertices(ee));
        CHECK(es.faces.size() == ee.faces.size());
        // The exact set proved from the float enumeration (the exact
        // pipeline's route above 256 bases): the same vertices, or no
        // answer at all. Half the cases (both kinds alternate) keep the
        // test's time down.
        const bool prove = index < 60;
        solid += prove && ee.dimension == 3;
        if (const auto ep = prove ? tgq::detail::fingertip_set_proved(c.finger, kin, "f") : std::nullopt) {
            CHECK(ep->dimension == 3);
            CHECK(sorted_vertices(*ep) == sorted_vertices(ee));
            CHECK(ep->faces.size() == ee.faces.size());
            ++proved;
        }

        const Hull3<double> fe = tgq::detail::fingertip_set_enumerated<double>(c.finger, kin, "f");
        const Hull3<double> fs = tgq::detail::fingertip_set_support<double>(c.finger, kin, "f");
        CHECK(fs.dimension == fe.dimension);
        CHECK(fs.vertices.size() == fe.vertices.size());
        double scale = 1e-300;
        for (const auto& v : fe.vertices) scale = std::max(scale, tgq::detail::magnitude(v));
        CHECK(hausdorff(fs.vertices, fe.vertices) <= 1e-9 * scale);
        ++compared;
        degenerate += c.degenerate;
        // faces with more than three vertices: exactly coplanar vertices
        for (const auto& face : ee.faces) ties += face.size() > 3;
    }
    // the generator must really produce both kinds, and coplanar faces
    CHECK(compared >= 80);
    CHECK(degenerate >= 30);
    CHECK(ties >= 100);
    // The route gives up only where float does (flat or refused sets): every
    // solid set here is proved, the degenerate ones with their ties included.
    CHECK(proved == solid);
    CHECK(solid >= 30);
}

TEST_CASE("support hull: an infeasible slice is empty, a fixed one is a point", "[fingertip_force_set][support]") {
    std::mt19937 rng(7);
    Case c = random_finger(rng, 0);
    while (c.finger.joints() != 4) c = random_finger(rng, 0);
    tgq::Finger f = c.finger;
    const int l = f.tendons();
    const tgq::FingerKinematics kin = tgq::finger_kinematics(f, "f");
    // every tension fixed at its maximum: balanced only by chance, so empty,
    // unless the balance row happens to vanish there (then a single point)
    f.min_tensions = f.max_tensions;
    const auto e = tgq::detail::fingertip_set_support<Exact>(f, kin, "f");
    const auto r = tgq::detail::fingertip_set_enumerated<Exact>(f, kin, "f");
    CHECK(e.dimension == r.dimension);
    CHECK(e.dimension <= 0);
    // all tensions zero: the zero force
    f.min_tensions = Eigen::VectorXd::Zero(l);
    f.max_tensions = Eigen::VectorXd::Zero(l);
    for (const auto& h : {tgq::detail::fingertip_set_support<double>(f, kin, "f")}) {
        CHECK(h.dimension == 0);
        CHECK(h.vertices.size() == 1);
    }
}

TEST_CASE("support hull: 40 tendons take well under a second", "[fingertip_force_set][support]") {
    std::mt19937 rng(40);
    std::uniform_real_distribution<double> u(0, 1);
    tgq::Finger f;
    f.name = "f";
    const int n = 4, l = 40;
    f.dh.resize(n, 4);
    f.dh << 0, kPi / 2, 0, 0, 0.05, 0, 0, 0, 0.04, 0, 0, 0, 0.03, 0, 0, 0;
    f.posture = Eigen::Vector4d(0.2, 0.5, 0.6, 0.4);
    f.moment_arms.resize(n, l);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < l; ++j) f.moment_arms(i, j) = (u(rng) < 0.5 ? -1 : 1) * (0.002 + 0.008 * u(rng));
    f.max_tensions = Eigen::VectorXd::Constant(l, 25.0);
    const tgq::FingerKinematics kin = tgq::finger_kinematics(f, "f");
    const auto t0 = std::chrono::steady_clock::now();
    const auto h = tgq::detail::fingertip_set_support<double>(f, kin, "f");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(h.dimension == 3);
    CHECK(h.vertices.size() > 50);
    CHECK(s < 1.0);
    // every reported face supports every vertex
    double worst = -INFINITY;
    for (const auto& facet : h.facets) {
        const double n = std::sqrt(tgq::detail::dot(facet.a, facet.a));
        for (const auto& v : h.vertices) worst = std::max(worst, (tgq::detail::dot(facet.a, v) - facet.b) / n);
    }
    CHECK(worst <= 1e-9 * 1e3);
}

TEST_CASE("exact set from float on the paper fingers: a split cluster is found by the exact oracle",
          "[fingertip_force_set][support][paper]") {
    // 2N: the float vertices are the exact ones and every facet is proved by
    // a dual. N+1: the once-rounded inputs split a vertex into a cluster
    // ~1e-31 wide that float sees as one point (17 vertices against the
    // exact 20); the facets over it fail their duals and the exact support
    // oracle adds the missing vertices.
    for (const char* file : {"2N_2finger.json", "N+1_2finger.json"}) {
        INFO(file);
        const tgq::Grasp g = tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + file);
        const tgq::Finger& f = g.fingers[0];
        const tgq::FingerKinematics kin = tgq::finger_kinematics(f, "f");
        const auto ep = tgq::detail::fingertip_set_proved(f, kin, "f");
        REQUIRE(ep);
        const Hull3<Exact> ee = tgq::detail::fingertip_set_enumerated<Exact>(f, kin, "f");
        CHECK(sorted_vertices(*ep) == sorted_vertices(ee));
        CHECK(ep->faces.size() == ee.faces.size());
        const Hull3<double> fe = tgq::detail::fingertip_set_enumerated<double>(f, kin, "f");
        CHECK(ee.vertices.size() == (std::string(file) == "N+1_2finger.json" ? 20u : 12u));
        CHECK(fe.vertices.size() == (std::string(file) == "N+1_2finger.json" ? 17u : 12u));
    }
}

namespace {

using tgq_test::worst_beyond;

template <class NT>
std::vector<V3<double>> double_vertices(const Hull3<NT>& h) {
    std::vector<V3<double>> v;
    for (const auto& x : h.vertices) v.push_back(tgq::detail::to_double(x));
    return v;
}

// Both float routes against the exact set of the same (once-rounded)
// inputs: each set within the other's halfspaces to 1e-9 of the size, so no
// vertex of one is missing from the other, and no face turned inside out
// (that puts vertices far beyond it). Vertex counts may differ (float
// merges exact vertices closer than its tolerance), and a set thinner than
// the tolerance may be flat to float.
void check_near_degenerate(const tgq::Finger& f) {
    tgq::FingerKinematics kin;
    try {
        kin = tgq::finger_kinematics(f, "f");
    } catch (const tgq::Error&) {
        return;
    }
    const Hull3<Exact> ee = tgq::detail::fingertip_set_enumerated<Exact>(f, kin, "f");
    if (ee.dimension < 3) return;
    const std::vector<V3<double>> ev = double_vertices(ee);
    double scale = 1e-300;
    for (const auto& v : ev) scale = std::max(scale, tgq::detail::magnitude(v));
    const Hull3<double> fe = tgq::detail::fingertip_set_enumerated<double>(f, kin, "f");
    const Hull3<double> fs = tgq::detail::fingertip_set_support<double>(f, kin, "f");
    for (const Hull3<double>* h : {&fe, &fs}) {
        INFO((h == &fe ? "float enumeration" : "float support hull") << ": " << h->vertices.size()
             << " vertices, exact " << ee.vertices.size());
        CHECK(h->dimension >= 2);
        CHECK(worst_beyond(*h, ev) <= 1e-9 * scale);
        CHECK(worst_beyond(ee, h->vertices) <= 1e-9 * scale);
    }
}

}  // namespace

TEST_CASE("support hull on near-degenerate fingers: exact ties broken by 1e-9 to 1e-5", "[fingertip_force_set][support]") {
    // The paper's 2N baseline finger (the third of the three-finger grasp,
    // whose set lies across the object's axes) with one zero moment arm
    // nudged to -2.5e-8 m: its set splits a vertex into two 2.4e-4 N apart
    // (5e-6 of its size), one end of a large face. The float support hull
    // once grew a region from a triangle the new point was only marginally
    // beyond and folded that face inside out (19 vertices, the others up to
    // 26 N beyond a facet).
    tgq::Grasp g = tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/2N_3finger.json");
    tgq::Finger f = g.fingers[2];
    REQUIRE(f.moment_arms(3, 3) == 0.0);
    for (double nudge : {-2.5e-8, 2.5e-8, -1e-9, 1e-9, -1e-7}) {
        INFO("paper finger, moment_arms[3][3] = " << nudge);
        f.moment_arms(3, 3) = nudge;
        check_near_degenerate(f);
    }
    // Random grid fingers (exact ties everywhere), one arm nudged.
    std::mt19937 rng(2026121717);
    int solid = 0;
    for (int index = 0; index < 60; ++index) {
        Case c = random_finger(rng, 2 * index + 1);
        tgq::Finger& r = c.finger;
        const int i = static_cast<int>(rng() % static_cast<unsigned>(r.joints()));
        const int j = static_cast<int>(rng() % static_cast<unsigned>(r.tendons()));
        const double rel = std::pow(10.0, -5.0 - static_cast<double>(rng() % 5u));
        r.moment_arms(i, j) += (rng() % 2 ? 1 : -1) * 0.002 * rel;
        INFO("random case " << index << ", arm (" << i << ", " << j << ") nudged by " << rel << " of its grid step");
        check_near_degenerate(r);
        solid += 1;
    }
    CHECK(solid == 60);
}
