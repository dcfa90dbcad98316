// The filtered predicate (filtered.hpp), the interval determinant (det6 on
// Iv) and the certificates' exact plane (exact_plane.hpp). Oracle: the same
// predicate evaluated in rationals (GMP), and hand-computed signs of inputs
// chosen 1e-40 from zero, far below what a double interval can resolve.
#include <catch2/catch.hpp>

#include "geometry/exact_plane.hpp"
#include "geometry/filtered.hpp"
#include "geometry/hull3.hpp"
#include "geometry/hull6.hpp"

using namespace tgq::detail;

namespace {

Exact q(long p, long d) { return Exact(p) / Exact(d); }
const Exact kTiny = Exact(1) / Exact(CGAL::Gmpz("10000000000000000000000000000000000000000"));  // 1e-40

// filtered_sign on AffineValue with the exact branch counted.
int counted_affine(const V3<Exact>& a, const V3<Exact>& p, const Exact& b, int& exact_calls) {
    const auto ai = to_iv(a), pi = to_iv(p);
    const Iv bi = to_iv(b);
    return filtered_sign([&] { return AffineValue{}(ai, pi, bi); },
                         [&] {
                             ++exact_calls;
                             return CGAL::sign(AffineValue{}(a, p, b));
                         });
}

}  // namespace

TEST_CASE("filtered sign: clear cases are decided on intervals alone", "[filtered]") {
    int calls = 0;
    const V3<Exact> a{Exact(1), Exact(2), Exact(3)}, p{q(1, 3), q(1, 7), q(1, 11)};
    CHECK(counted_affine(a, p, Exact(0), calls) == 1);
    CHECK(counted_affine(a, p, Exact(2), calls) == -1);
    // An interval that is exactly [0, 0] proves 0: exact inputs, exact sums.
    CHECK(counted_affine({Exact(1), Exact(0), Exact(0)}, {Exact(2), Exact(5), Exact(7)}, Exact(2), calls) == 0);
    CHECK(calls == 0);
}

TEST_CASE("filtered sign: what intervals cannot decide falls back and is still right", "[filtered]") {
    // 1/3 has no double: its interval has width > 0, so a.p - b straddles
    // zero whenever the exact value is within ~1e-16 of it.
    const V3<Exact> a{Exact(1), Exact(1), Exact(1)}, p{q(1, 3), q(1, 3), q(1, 3)};
    int calls = 0;
    CHECK(counted_affine(a, p, Exact(1), calls) == 0);
    CHECK(counted_affine(a, p, Exact(1) - kTiny, calls) == 1);
    CHECK(counted_affine(a, p, Exact(1) + kTiny, calls) == -1);
    CHECK(calls == 3);
    // The public forms agree: the written-once predicate and sign_affine.
    CHECK(filtered_sign_of(AffineValue{}, a, p, Exact(1) + kTiny) == -1);
    CHECK(filtered_sign_of(AffineValue{}, a, p, Exact(1) - kTiny) == 1);
    CHECK(sign_affine(a, p, Exact(1), 0.0) == 0);
    CHECK(sign_affine(a, p, Exact(1) + kTiny, 0.0) == -1);
}

TEST_CASE("filtered sign: intervals run under upward rounding, and the mode is restored", "[filtered]") {
    const auto before = CGAL::FPU_get_cw();
    bool upward = false;
    const int s = interval_sign_of([&] {
        upward = CGAL::FPU_get_cw() == CGAL_FE_UPWARD;
        return Iv(1) / Iv(3) - to_iv(q(1, 3));  // encloses 0 only if 1/3 rounds both ways
    });
    CHECK(upward);
    CHECK(s == kUndecided);
    CHECK(CGAL::FPU_get_cw() == before);
    // The exact branch runs in the caller's mode.
    filtered_sign([] { return Iv(-1, 1); }, [&] {
        CHECK(CGAL::FPU_get_cw() == before);
        return 0;
    });
}

TEST_CASE("det6 on intervals encloses the exact determinant, undecided when singular", "[filtered][det]") {
    std::array<V6<Exact>, 6> m;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) m[i][j] = q((i * 7 + j * 3) % 11 - 5 + (i == j ? 9 : 0), 3 + (i + j) % 4);
    const Exact d = det6(m);
    REQUIRE(CGAL::sign(d) != 0);
    std::array<Box6, 6> mi;
    for (int i = 0; i < 6; ++i) mi[i] = to_iv(m[i]);
    Iv di;
    {
        CGAL::Protect_FPU_rounding<true> guard;
        di = det6(mi);
    }
    CHECK(di.inf() <= CGAL::to_double(d));
    CHECK(di.sup() >= CGAL::to_double(d));
    CHECK(interval_sign_of([&] { return det6(mi); }) == CGAL::sign(d));
    // Row 5 = row 0 + row 1 / 3: singular; the intervals cannot prove 0 and
    // must not claim a sign.
    for (int j = 0; j < 6; ++j) m[5][j] = m[0][j] + m[1][j] / Exact(3);
    REQUIRE(CGAL::sign(det6(m)) == 0);
    for (int i = 0; i < 6; ++i) mi[i] = to_iv(m[i]);
    CHECK(interval_sign_of([&] { return det6(mi); }) == kUndecided);
}

TEST_CASE("exact plane: side tests are filtered, cached, and turn with flip", "[filtered][certificate]") {
    // u = (3, 0, ...), b = 1: the point (1/3, ...) is on the plane, which
    // only the exact fallback can tell.
    V6<Exact> u{Exact(3), Exact(0), Exact(0), Exact(0), Exact(0), Exact(0)};
    ExactPlane P(u, Exact(1), 3);
    const std::vector<V6<Exact>> pts{{q(1, 3), Exact(0), Exact(0), Exact(0), Exact(0), Exact(0)},
                                     {q(1, 3) + kTiny, Exact(5), Exact(0), Exact(0), Exact(0), Exact(0)},
                                     {Exact(1), Exact(0), Exact(0), Exact(0), Exact(0), Exact(0)}};
    int exact_tests = 0;
    auto side = [&](int v) { return P.side(v, to_iv(pts[v]), [&]() -> const V6<Exact>& { return pts[v]; }, exact_tests); };
    CHECK(side(0) == 0);
    CHECK(side(1) == 1);
    CHECK(side(2) == 1);
    CHECK(exact_tests == 2);  // point 2 is clear on intervals
    CHECK(side(1) == 1);
    CHECK(exact_tests == 2);  // cached
    P.flip();
    CHECK(side(0) == 0);
    CHECK(side(1) == -1);
    CHECK(side(2) == -1);
    CHECK(exact_tests == 2);
    // A huge normal (beyond double range) is scaled, not overflowed.
    CGAL::Gmpz big(1);
    big <<= 3000;
    ExactPlane H({Exact(big), Exact(0), Exact(0), Exact(0), Exact(0), Exact(0)}, Exact(big) / Exact(3), 1);
    CHECK(H.ui[0].sup() < 1e300);
    CHECK(H.side(0, to_iv(pts[2]), [&]() -> const V6<Exact>& { return pts[2]; }, exact_tests) == 1);
    CHECK(H.dir[0] == 1.0);
}

TEST_CASE("exact plane: supports_k decides ties exactly", "[filtered][certificate]") {
    // One contact; the plane x_0 <= 1/3 with wrenches at 1/3 (the first),
    // 1/3 - 1e-40 and (in the second set) 1/3 + 1e-40.
    auto w = [](const Exact& x) { return V6<Exact>{x, Exact(0), Exact(0), Exact(0), Exact(0), Exact(0)}; };
    const std::vector<std::vector<V6<Exact>>> below{{w(q(1, 3)), w(q(1, 3) - kTiny), w(Exact(0))}};
    const std::vector<std::vector<V6<Exact>>> above{{w(q(1, 3)), w(q(1, 3) + kTiny), w(Exact(0))}};
    const ExactPlane P(w(Exact(1)), q(1, 3), 0);
    int exact_tests = 0;
    CHECK(supports_k(P, {0}, below, boxes_of(below), exact_tests));
    CHECK(!supports_k(P, {0}, above, boxes_of(above), exact_tests));
    CHECK(exact_tests == 2);
}
