// The exact certificate of float full enumerations (enumeration_certificate.cpp).
// It must prove an honest float enumeration, giving the exact enumeration's
// facets and volume, and refuse a complex that is not the boundary of K.
// Oracle for the accepted values: tgq's exact enumeration, run once (89.7 s:
// 60 facets, volume 39470533.20858718 correctly rounded) and tgq's exact
// quality (the expanding iteration and its certificate, another code path);
// both are tgq's own, so this is a regression guard.
#include <catch2/catch.hpp>

#include "geometry/enumeration_certificate.hpp"
#include "geometry/expanding_polytope.hpp"
#include "stages/stages.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/grasp_wrench_set.hpp"
#include "tgq/quality.hpp"

using namespace tgq::detail;

namespace {
tgq::Grasp paper(const std::string& file) { return tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + file); }
}  // namespace

TEST_CASE("certified enumeration of N+1_2finger is the exact one", "[enumeration_certificate][paper]") {
    const tgq::Grasp g = paper("N+1_2finger.json");
    const tgq::GraspWrenchSet w = tgq::grasp_wrench_set(g, tgq::Arithmetic::Float, true);
    CHECK(w.arithmetic == "certified");
    CHECK(w.certificate == "verified");
    CHECK(w.offsets.size() == 60);
    CHECK(w.volume == 39470533.20858718);
    CHECK(to_double_correctly_rounded(Exact(w.volume_exact)) == w.volume);
    tgq::QualityOptions o;
    o.arithmetic = tgq::Arithmetic::Exact;
    CHECK(w.quality_squared_exact == tgq::quality(g, o).value_squared);
    CHECK(w.float_volume == Approx(w.volume).epsilon(1e-12));
}

// The expanding iteration's polytope Q is inside K and only its binding
// facet is known to support K: as an enumeration it must be refused.
TEST_CASE("an inner polytope is not accepted as the enumeration", "[enumeration_certificate]") {
    const tgq::Grasp g = paper("N+1_2finger.json");
    std::vector<std::vector<V6<Exact>>> exact;
    std::vector<std::vector<V6<double>>> rounded;
    std::vector<std::vector<int>> id;
    for (const auto& s : contact_sets<Exact>(g)) {
        exact.push_back(s.wrenches);
        rounded.emplace_back();
        id.emplace_back();
        for (const auto& x : s.wrenches) {
            id.back().push_back(static_cast<int>(rounded.back().size()));
            rounded.back().push_back(to_double(x));
        }
    }
    SupportFunction<double> support(rounded);
    const Epa<double> e = run(rounded, support, 100000);
    std::vector<std::vector<int>> groups;
    for (std::size_t f = 0; f < e.hull.facets.size(); ++f)
        if (e.hull.facets[f].alive) groups.push_back({static_cast<int>(f)});
    const EnumerationCertificate c = certify_enumeration(e.hull, groups, exact, id);
    CHECK_FALSE(c.ok);
    CHECK(c.failure == "a facet plane does not support the grasp wrench set");
}

TEST_CASE("certified enumeration without force closure", "[enumeration_certificate][degenerate]") {
    tgq::Grasp g = paper("2N_2finger.json");
    for (auto& c : g.contacts) c.torsional_friction = 0.0;
    const tgq::GraspWrenchSet w = tgq::grasp_wrench_set(g, tgq::Arithmetic::Float, true);
    CHECK_FALSE(w.force_closure);
    CHECK(w.quality == 0.0);
    CHECK(w.quality_squared_exact == "0");
    CHECK((w.certificate == "verified" || w.certificate == "corrected"));
}
