// The fully enumerated grasp wrench set of the N+1 two-finger baseline: its
// facets support the Minkowski sum, its vertices are points of the sum, and
// the quality read off its facets equals tgq::quality's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "geometry/expanding_polytope.hpp"
#include "stages/stages.hpp"
#include "tgq/contact_wrenches.hpp"
#include "tgq/errors.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/grasp_wrench_set.hpp"
#include "tgq/quality.hpp"

namespace {

using Wrenches = Eigen::Matrix<double, Eigen::Dynamic, 6>;

tgq::Grasp paper(const std::string& file) { return tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + file); }

}  // namespace

TEST_CASE("full enumeration of N+1_2finger: facets, vertices, volume and quality", "[grasp_wrench_set][paper]") {
    const tgq::Grasp g = paper("N+1_2finger.json");
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(g);
    REQUIRE(s.dimension == 6);
    CHECK(s.force_closure);
    CHECK(s.volume > 0);
    CHECK(s.quality == Approx(tgq::quality(g).value).epsilon(1e-9));
    REQUIRE(s.offsets.size() > 0);
    CHECK(s.quality == Approx(s.offsets.minCoeff()).epsilon(1e-15));
    CHECK(s.simplices >= s.offsets.size());

    std::vector<Wrenches> w;
    for (int c = 0; c < 2; ++c) w.push_back(tgq::contact_wrenches(g, c).wrenches);
    const double scale = s.vertices.cwiseAbs().maxCoeff();
    const double tol = 1e-9 * scale;
    REQUIRE(s.normals.rows() == s.offsets.size());
    REQUIRE(s.facet_vertices.size() == static_cast<std::size_t>(s.offsets.size()));
    for (Eigen::Index f = 0; f < s.offsets.size(); ++f) {
        const Eigen::Matrix<double, 6, 1> u = s.normals.row(f).transpose();
        CHECK(u.norm() == Approx(1.0).epsilon(1e-12));
        // The support function of a Minkowski sum is the sum of the supports.
        const double support = (w[0] * u).maxCoeff() + (w[1] * u).maxCoeff();
        CHECK(support == Approx(s.offsets(f)).margin(tol));
        CHECK((s.vertices * u).maxCoeff() <= s.offsets(f) + tol);
        CHECK(s.facet_vertices[f].size() >= 6);
        for (int v : s.facet_vertices[f]) CHECK(s.vertices.row(v).dot(u) == Approx(s.offsets(f)).margin(tol));
    }
    // Every vertex is a sum of one wrench per contact.
    for (Eigen::Index v = 0; v < s.vertices.rows(); ++v) {
        double nearest = 1e300;
        for (Eigen::Index i = 0; i < w[0].rows(); ++i)
            nearest = std::min(nearest, ((w[1].rowwise() + w[0].row(i)).rowwise() - s.vertices.row(v)).rowwise().norm().minCoeff());
        CHECK(nearest < tol);
    }
}

// The float volume sums |det| over the boundary simplices, so it is right
// only when the float hull is convex: zero-volume simplices with noise
// normals once made it 3e-6 (here) to 2e-4 (N+1 three-finger) too large.
// Oracle: the volumes of scipy's Qhull over the explicit sum (tests/oracle.py),
// which the exact enumeration also gives for N+1_2finger.
TEST_CASE("float volumes of the baselines agree with Qhull", "[grasp_wrench_set][paper]") {
    CHECK(tgq::grasp_wrench_set(paper("2N_2finger.json")).volume == Approx(166711373.26033074).epsilon(1e-9));
    CHECK(tgq::grasp_wrench_set(paper("N+1_2finger.json")).volume == Approx(39470533.208586894).epsilon(1e-9));
    CHECK(tgq::grasp_wrench_set(paper("N+1_3finger.json")).volume == Approx(1117962895.0272968).epsilon(1e-9));
}

TEST_CASE("two hard antipodal contacts span no 6-D set with the origin inside", "[grasp_wrench_set][degenerate]") {
    tgq::Grasp g = paper("2N_2finger.json");
    for (auto& c : g.contacts) c.torsional_friction = 0.0;
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(g);
    CHECK_FALSE(s.force_closure);
    CHECK(s.quality == 0.0);
}

// The facet counts of the unsimplified baselines, as SETUP.md's
// Qhull-derived figures (about 88 and 670) have them. Before the float hull
// kept zero-volume simplices out, a change in the last bits of the 3-D
// stages turned 670 into 699, and the one-way merge test merged two true
// facets of N+1_2finger (59 instead of 60).
TEST_CASE("full enumeration finds the baselines' true facet counts", "[grasp_wrench_set][paper]") {
    CHECK(tgq::grasp_wrench_set(paper("2N_2finger.json")).offsets.size() == 88);
    CHECK(tgq::grasp_wrench_set(paper("N+1_2finger.json")).offsets.size() == 60);  // as the exact enumeration
    CHECK(tgq::grasp_wrench_set(paper("N+1_3finger.json")).offsets.size() == 670);
}

// Near-degenerate random grasps found by a hypothesis volume test against
// Qhull. Oracle: scipy Qhull over the explicit sum (tests/oracle.py).
namespace {
const std::pair<const char*, double> kDegenerate[] = {{"enum_volume_high.json", 0.006154544145185425},
                                                      {"enum_loses_convexity.json", 0.006096860528982215},
                                                      {"sliver_soft_a.json", 74462.99813372758}};
tgq::Grasp regression(const char* file) { return tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/regression/" + file); }
}  // namespace

// Rounding folds the float complex of the first grasp (slivers flipped over
// their neighbours, up to 114 tolerances); a sum of |det| counted the folds
// twice and overstated the volume by 7e-4. Signed by the complex's own
// orientation, the folds cancel.
TEST_CASE("a folded float complex still gives the hull's volume", "[grasp_wrench_set][degenerate]") {
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(regression(kDegenerate[0].first));
    CHECK(s.volume == Approx(kDegenerate[0].second).epsilon(1e-9));
    CHECK(s.offsets.size() == 144);  // as the exact enumeration
}

// The one promise on every input: Qhull's volume or a NumericalFailure.
TEST_CASE("the float full enumeration never returns a wrong volume", "[grasp_wrench_set][degenerate]") {
    for (const auto& [file, volume] : kDegenerate) {
        double got = 0;
        try {
            got = tgq::grasp_wrench_set(regression(file)).volume;
        } catch (const tgq::NumericalFailure&) {
            continue;
        }
        INFO(file);
        CHECK(got == Approx(volume).epsilon(1e-8));
    }
}

// A draw on which Qhull itself is wrong: it merges nearly coplanar facets
// widely and reports 62081878.79 (its triangulated facets give 63434490.6).
// Oracle: tgq's exact enumeration, run once (196 s): 62119802.44980236, 151 facets.
TEST_CASE("float full enumeration agrees with the exact one where Qhull does not", "[grasp_wrench_set][degenerate]") {
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(regression("qhull_wide_merge.json"));
    CHECK(s.volume == Approx(62119802.44980236).epsilon(1e-10));
    CHECK(s.offsets.size() == 151);
}

// A draw on which Qhull's joggled hull (QJ) is 1.2e-3 off while its merged
// one is right. Oracle: tgq's exact enumeration, run once (184 s):
// 9628712.5058603548, 434 facets. The float enumeration splits 8 of those
// facets in two (442) but its volume is within 2e-12.
TEST_CASE("float full enumeration agrees with the exact one where Qhull's joggle does not", "[grasp_wrench_set][degenerate]") {
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(regression("qhull_joggle_off.json"));
    CHECK(s.volume == Approx(9628712.5058603548).epsilon(1e-11));
}

// The second grasp's float enumeration depends on the last bits of its 3-D
// sets: with other bits it can lose convexity and raise NumericalFailure.
// Its sets as the float 3-D stage builds them keep the enumeration convex,
// and it is pinned to Qhull's volume and the exact enumeration's facet count.
TEST_CASE("enum_loses_convexity stays convex and gives Qhull's volume", "[grasp_wrench_set][degenerate]") {
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(regression(kDegenerate[1].first));
    CHECK(s.volume == Approx(kDegenerate[1].second).epsilon(1e-9));
    CHECK(s.offsets.size() == 144);
}

// The enumeration's last guard, fed a hull that is not convex: one facet's
// plane moved inwards past its own vertices (as a flipped sliver's would be).
TEST_CASE("require_beneath refuses a facet with a vertex of Q beyond it", "[grasp_wrench_set][degenerate]") {
    using namespace tgq::detail;
    std::vector<std::vector<V6<double>>> sets;
    for (const auto& c : contact_sets<double>(tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/N+1_2finger.json")))
        sets.push_back(c.wrenches);
    SupportFunction<double> support(sets);
    Epa<double> e = run(sets, support, 1000);
    REQUIRE(e.has_binding);
    std::vector<int> alive;
    for (int f = 0; f < static_cast<int>(e.hull.facets.size()); ++f)
        if (e.hull.facets[f].alive) alive.push_back(f);
    CHECK_NOTHROW(e.hull.require_beneath(alive, "test"));
    auto& F = e.hull.facets[e.binding];
    F.b -= 0.01 * std::sqrt(dot(F.u, F.u)) * e.hull.scale;
    CHECK_THROWS_AS(e.hull.require_beneath(alive, "test"), tgq::NumericalFailure);
}

// Known bug (open): on sliver_soft_a the enumeration loses convexity (a held
// vertex 1 % of the set's size beyond a well-shaped facet, after an earlier
// near-degenerate insertion), and the guard stops it with NumericalFailure.
// The quality iteration is right there. Drop [!shouldfail] once fixed.
TEST_CASE("float full enumeration of sliver_soft_a agrees with Qhull", "[grasp_wrench_set][degenerate][!shouldfail]") {
    tgq::GraspWrenchSet s;
    CHECK_NOTHROW(s = tgq::grasp_wrench_set(regression(kDegenerate[2].first)));
    CHECK(s.volume == Approx(kDegenerate[2].second).epsilon(1e-8));
}

TEST_CASE("the quality iteration is right where the full enumeration is not", "[quality][degenerate]") {
    // Oracle: scipy Qhull over the explicit sum (tests/oracle.py).
    for (const char* file : {"enum_volume_high.json", "enum_loses_convexity.json"})
        CHECK(tgq::quality(regression(file)).value == Approx(0.0012955680033515).epsilon(1e-9));
}
