// The project's simplex: variables bounded below only, unbounded programs
// returning their ray, and both pricing rules, against optima worked out by
// hand (the oracle: small programs solved on paper).
#include <catch2/catch.hpp>

#include <vector>

#include "geometry/bounded_lp.hpp"

namespace {

using tgq::detail::BoundedLP;
using tgq::detail::Exact;
using tgq::detail::Matrix;
using tgq::detail::Pricing;

template <class NT>
struct Levels {
    std::vector<std::vector<NT>> c;
    int count() const { return static_cast<int>(c.size()); }
    const std::vector<NT>& level(int k) { return c[k]; }
};

// x0 - x1 = 0, x1 - x2 = 0 (x0 = x1 = x2), x0 >= 0 unbounded above, x1 in
// [0, 2], x2 >= 0 unbounded above.
template <class NT>
BoundedLP<NT> chain(std::vector<char> above, Pricing pricing) {
    Matrix<NT> a(2, 3);
    a(0, 0) = NT(1);
    a(0, 1) = NT(-1);
    a(1, 1) = NT(1);
    a(1, 2) = NT(-1);
    return BoundedLP<NT>(a, {NT(0), NT(0), NT(0)}, {NT(0), NT(2), NT(0)}, 2.0, 1.0, above, pricing);
}

}  // namespace

TEMPLATE_TEST_CASE("bounded_lp: one bounded variable bounds the chain", "[bounded_lp]", double, Exact) {
    for (Pricing pricing : {Pricing::Bland, Pricing::Largest}) {
        auto lp = chain<TestType>({0, 1, 0}, pricing);
        REQUIRE(lp.feasible());
        Levels<TestType> lv{{std::vector<TestType>(lp.variables(), TestType(0))}};
        lv.c[0][0] = TestType(1);
        lv.c[0][2] = TestType(1);
        REQUIRE(lp.maximise(lv));  // max x0 + x2 = 4 at x = (2, 2, 2)
        CHECK(lp.values()[0] == TestType(2));
        CHECK(lp.values()[1] == TestType(2));
        CHECK(lp.values()[2] == TestType(2));
    }
}

TEMPLATE_TEST_CASE("bounded_lp: an unbounded program returns its ray", "[bounded_lp]", double, Exact) {
    for (Pricing pricing : {Pricing::Bland, Pricing::Largest}) {
        // x1 unbounded too: max x0 grows along (1, 1, 1).
        auto lp = chain<TestType>({0, 0, 0}, pricing);
        REQUIRE(lp.feasible());
        Levels<TestType> lv{{std::vector<TestType>(lp.variables(), TestType(0))}};
        lv.c[0][0] = TestType(1);
        REQUIRE_FALSE(lp.maximise(lv));
        const auto& r = lp.ray();
        REQUIRE(r.size() == static_cast<std::size_t>(lp.variables()));
        CHECK(r[0] > TestType(0));
        CHECK(r[0] == r[1]);
        CHECK(r[1] == r[2]);
        // Minimising instead is bounded (x = 0).
        lv.c[0][0] = TestType(-1);
        REQUIRE(lp.maximise(lv));
        CHECK(lp.values()[0] == TestType(0));
    }
}

TEST_CASE("bounded_lp: infeasible bounds are reported", "[bounded_lp]") {
    // x0 - x1 = 0 with x0 in [3, 4] and x1 in [0, 1].
    Matrix<double> a(1, 2);
    a(0, 0) = 1;
    a(0, 1) = -1;
    BoundedLP<double> lp(a, {3, 0}, {4, 1}, 4.0, 1.0, {}, Pricing::Largest);
    CHECK_FALSE(lp.feasible());
}
