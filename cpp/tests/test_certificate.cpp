// The exact certificate of float quality answers (certificate.cpp). It must
// accept the float polytope of an honest run with the exact answer, and
// refuse every tampered polytope. Oracle for the accepted value: the
// expanding iteration run in rationals (QualityOptions::exact_search).
#include <catch2/catch.hpp>

#include "geometry/certificate.hpp"
#include "geometry/expanding_polytope.hpp"
#include "stages/stages.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/quality.hpp"

using namespace tgq::detail;

namespace {

struct Case {
    tgq::Grasp grasp;
    std::vector<std::vector<V6<Exact>>> exact;
    std::vector<std::vector<V6<double>>> rounded;
    std::vector<std::vector<int>> id;
    Epa<double> epa;
};

Case make(const std::string& name) {
    Case c;
    c.grasp = tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/paper/" + name);
    for (const auto& s : contact_sets<Exact>(c.grasp)) {
        c.exact.push_back(s.wrenches);
        c.rounded.emplace_back();
        c.id.emplace_back();
        for (const auto& w : s.wrenches) {
            c.id.back().push_back(static_cast<int>(c.rounded.back().size()));
            c.rounded.back().push_back(to_double(w));
        }
    }
    SupportFunction<double> support(c.rounded);
    c.epa = run(c.rounded, support, 100000);
    REQUIRE(c.epa.has_binding);
    return c;
}

std::string exact_search(const tgq::Grasp& g) {
    tgq::QualityOptions o;
    o.arithmetic = tgq::Arithmetic::Exact;
    o.exact_search = true;
    const auto r = tgq::quality(g, o);
    REQUIRE(r.exact_route == "search");
    return r.value_squared;
}

// How far facet f's hyperplane is from supporting K, relative to its offset
// (float; only used to pick test facets far from the borderline).
double support_gap(Case& c, int f) {
    SupportFunction<double> support(c.rounded);
    const auto& F = c.epa.hull.facets[f];
    return (dot(F.u, support(F.u).p) - F.b) / std::fabs(F.b);
}

}  // namespace

TEST_CASE("certificate accepts honest float polytopes with the exact answer", "[certificate][exact]") {
    for (const char* name : {"N+1_2finger.json", "2N_2finger.json"}) {
        Case c = make(name);
        const Certificate cert = certify(c.epa.hull, c.epa.binding, c.exact, c.id);
        INFO(name << ": " << cert.failure);
        REQUIRE(cert.ok);
        CHECK(cert.force_closure);
        CHECK(to_string(cert.quality_squared) == exact_search(c.grasp));
    }
}

TEST_CASE("certificate refuses a polytope with a facet missing", "[certificate]") {
    Case c = make("N+1_2finger.json");
    auto hull = c.epa.hull;
    for (std::size_t f = 0; f < hull.facets.size(); ++f)
        if (hull.facets[f].alive && static_cast<int>(f) != c.epa.binding) {
            hull.facets[f].alive = false;
            break;
        }
    const Certificate cert = certify(hull, c.epa.binding, c.exact, c.id);
    CHECK_FALSE(cert.ok);
    CHECK(cert.failure.find("close up") != std::string::npos);
}

TEST_CASE("certificate refuses a binding facet that does not support the set", "[certificate]") {
    Case c = make("N+1_2finger.json");
    int inner = -1;
    for (std::size_t f = 0; f < c.epa.hull.facets.size() && inner < 0; ++f)
        if (c.epa.hull.facets[f].alive && support_gap(c, static_cast<int>(f)) > 1e-3) inner = static_cast<int>(f);
    REQUIRE(inner >= 0);
    const Certificate cert = certify(c.epa.hull, inner, c.exact, c.id);
    CHECK_FALSE(cert.ok);
    CHECK(cert.failure.find("does not support") != std::string::npos);
}

TEST_CASE("certificate moves from a supporting but farther facet to the nearest one", "[certificate][exact]") {
    Case c = make("N+1_2finger.json");
    const auto& B = c.epa.hull.facets[c.epa.binding];
    const double q = B.b / std::sqrt(dot(B.u, B.u));
    int farther = -1;
    for (std::size_t f = 0; f < c.epa.hull.facets.size() && farther < 0; ++f) {
        const auto& F = c.epa.hull.facets[f];
        if (F.alive && F.b / std::sqrt(dot(F.u, F.u)) > 1.01 * q && std::fabs(support_gap(c, static_cast<int>(f))) < 1e-12)
            farther = static_cast<int>(f);
    }
    REQUIRE(farther >= 0);
    const Certificate from_far = certify(c.epa.hull, farther, c.exact, c.id);
    const Certificate direct = certify(c.epa.hull, c.epa.binding, c.exact, c.id);
    REQUIRE(from_far.ok);
    CHECK(from_far.quality_squared == direct.quality_squared);
}

TEST_CASE("certificate refuses wrenches that are not the float run's", "[certificate]") {
    Case c = make("N+1_2finger.json");
    auto shifted = c.id;
    const int m = static_cast<int>(shifted[0].size());
    for (int j = 0; j < m; ++j) shifted[0][j] = (j + 1) % m;
    const Certificate cert = certify(c.epa.hull, c.epa.binding, c.exact, shifted);
    CHECK_FALSE(cert.ok);
}

TEST_CASE("certificate does not depend on the vertex order inside a facet", "[certificate]") {
    Case c = make("N+1_2finger.json");
    auto hull = c.epa.hull;
    for (auto& f : hull.facets) std::swap(f.v[0], f.v[3]);
    const Certificate a = certify(hull, c.epa.binding, c.exact, c.id);
    const Certificate b = certify(c.epa.hull, c.epa.binding, c.exact, c.id);
    REQUIRE(a.ok);
    REQUIRE(b.ok);
    CHECK(a.quality_squared == b.quality_squared);
}

TEST_CASE("match_wrenches pairs each float wrench with its exact twin or none", "[certificate]") {
    const std::vector<std::vector<V6<Exact>>> exact = {{V6<Exact>{1, 0, 0, 0, 0, 0}, V6<Exact>{0, 1, 0, 0, 0, 0}}};
    const std::vector<std::vector<V6<double>>> flt = {{V6<double>{0, 1 + 1e-12, 0, 0, 0, 0}, V6<double>{0, 0, 1, 0, 0, 0}}};
    const auto m = match_wrenches(flt, exact, 1e-9);
    REQUIRE(m.size() == 1);
    CHECK(m[0] == std::vector<int>{1, -1});
}

// The boundary of a 6-simplex, facet k (without vertex k) with sign (-1)^k,
// is a cycle (the boundary of a boundary is zero); any one sign flipped, or
// a facet left out, is not. Both paths of ridges_cancel: point ids packed
// into 64-bit keys (below 2^12) and the general one (ids up to 10^6), and
// ids straddling 2^12.
TEST_CASE("ridges_cancel accepts the boundary of a simplex and nothing less", "[certificate]") {
    for (const std::array<int, 7>& ids : {std::array<int, 7>{0, 1, 2, 3, 4, 5, 6},
                                          std::array<int, 7>{3, 17, 40, 41, 900, 2000, 4095},
                                          std::array<int, 7>{4090, 4093, 4094, 4095, 4096, 4097, 9000},
                                          std::array<int, 7>{5000, 5001, 70000, 123456, 200000, 999998, 999999}}) {
        std::vector<std::array<int, 6>> facets(7);
        std::vector<int> signs(7);
        for (int k = 0; k < 7; ++k) {
            for (int i = 0, t = 0; i < 7; ++i)
                if (i != k) facets[k][t++] = ids[i];
            signs[k] = k % 2 ? -1 : 1;
        }
        // Vertex order inside a facet is a permutation: swapping two ids
        // flips the orientation, which the sign must then undo.
        std::swap(facets[2][0], facets[2][3]);
        signs[2] = -signs[2];
        std::vector<const std::array<int, 6>*> simplices;
        for (const auto& f : facets) simplices.push_back(&f);
        CHECK(ridges_cancel(simplices, signs));
        for (int k = 0; k < 7; ++k) {
            std::vector<int> flipped = signs;
            flipped[k] = -flipped[k];
            CHECK_FALSE(ridges_cancel(simplices, flipped));
            std::vector<const std::array<int, 6>*> fewer = simplices;
            std::vector<int> fewer_signs = signs;
            fewer.erase(fewer.begin() + k);
            fewer_signs.erase(fewer_signs.begin() + k);
            CHECK_FALSE(ridges_cancel(fewer, fewer_signs));
        }
        // Two copies cancel whatever their signs: each is a cycle on its own.
        std::vector<const std::array<int, 6>*> twice = simplices;
        twice.insert(twice.end(), simplices.begin(), simplices.end());
        std::vector<int> opposite = signs, same = signs;
        for (int s : signs) opposite.push_back(-s), same.push_back(s);
        CHECK(ridges_cancel(twice, opposite));
        CHECK(ridges_cancel(twice, same));
    }
}
