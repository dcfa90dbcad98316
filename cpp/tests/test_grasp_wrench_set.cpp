// The fully enumerated grasp wrench set of the N+1 two-finger baseline: its
// facets support the Minkowski sum, its vertices are points of the sum, and
// the quality read off its facets equals tgq::quality's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "tgq/contact_wrenches.hpp"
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

// Known bug (reported): the float volume sums |det| over the boundary
// simplices and comes out 3e-6 too large here; the exact enumeration and
// scipy's Qhull over the explicit sum (tests/oracle.py) both give the value
// below. Drop the [!shouldfail] tag once the float volume is fixed.
TEST_CASE("float volume of N+1_2finger agrees with Qhull", "[grasp_wrench_set][paper][!shouldfail]") {
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(paper("N+1_2finger.json"));
    CHECK(s.volume == Approx(39470533.208586894).epsilon(1e-9));
}

TEST_CASE("two hard antipodal contacts span no 6-D set with the origin inside", "[grasp_wrench_set][degenerate]") {
    tgq::Grasp g = paper("2N_2finger.json");
    for (auto& c : g.contacts) c.torsional_friction = 0.0;
    const tgq::GraspWrenchSet s = tgq::grasp_wrench_set(g);
    CHECK_FALSE(s.force_closure);
    CHECK(s.quality == 0.0);
}

// Float facet merging is sensitive to the last bits of the 3-D stages (a
// faster choice of face planes once gave 699 here): the facet counts of the
// unsimplified baselines, as SETUP.md's Qhull-derived figures (about 88 and
// 670) have them.
TEST_CASE("full enumeration finds the baselines' true facet counts", "[grasp_wrench_set][paper]") {
    CHECK(tgq::grasp_wrench_set(paper("2N_2finger.json")).offsets.size() == 88);
    CHECK(tgq::grasp_wrench_set(paper("N+1_3finger.json")).offsets.size() == 670);
}
