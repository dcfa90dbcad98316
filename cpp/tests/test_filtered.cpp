// The filtered predicate (filtered.hpp), the interval determinant (det6 on
// Iv) and the certificates' exact plane (exact_plane.hpp). Oracle: the same
// predicate evaluated in rationals (GMP), and hand-computed signs of inputs
// chosen 1e-40 from zero, far below what a double interval can resolve.
#include <catch2/catch.hpp>

#include <cfenv>
#include <cfloat>
#include <cmath>
#include <limits>
#include <random>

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

// enclose (number.hpp) replaces CGAL::to_interval for every rational the
// filters see. Oracle: exact comparisons in GMP rationals of the bounds with
// the value, on rationals of 1 to 3000 bits scaled far out of double range
// either way, on exact doubles (normal, subnormal, huge), and on zero.
TEST_CASE("enclose bounds every rational, and is the double itself for a double", "[filtered][number]") {
    std::mt19937_64 rng(31);
    auto big = [&](int bits) {
        CGAL::Gmpz z(0);
        for (int b = 0; b < bits; b += 60) z = z * CGAL::Gmpz(static_cast<long>(1L << 60)) + CGAL::Gmpz(static_cast<long>(rng() >> 4));
        return z == 0 ? CGAL::Gmpz(1) : z;
    };
    auto value = [](const Exact& x, long shift) {
        Exact y;
        mpq_set(y.mpq(), x.mpq());
        if (shift > 0) mpq_div_2exp(y.mpq(), y.mpq(), static_cast<unsigned long>(shift));
        else mpq_mul_2exp(y.mpq(), y.mpq(), static_cast<unsigned long>(-shift));
        return y;
    };
    // Every rounding mode: the bounds are taken outside any
    // Protect_FPU_rounding scope and inside one (upward), and nothing in
    // tgq sets the others, but a caller's program may.
    int tight = 0;
    for (int mode : {FE_TONEAREST, FE_UPWARD, FE_DOWNWARD, FE_TOWARDZERO}) {
        const int saved = std::fegetround();
        std::fesetround(mode);
        for (int trial = 0; trial < 5000; ++trial) {
            const int nb = 1 + static_cast<int>(rng() % 3000), db = 1 + static_cast<int>(rng() % 3000);
            Exact x = Exact(big(nb)) / Exact(big(db));
            if (rng() % 2) x = -x;
            const long shift = static_cast<long>(rng() % 6001) - 3000;
            const auto [lo, hi] = enclose(mpq_numref(x.mpq()), mpq_denref(x.mpq()), shift);
            const Exact v = value(x, shift);
            REQUIRE(lo <= hi);
            if (std::isfinite(lo)) CHECK(Exact(lo) <= v);
            if (std::isfinite(hi)) CHECK(v <= Exact(hi));
            if (!std::isfinite(hi)) CHECK(v > Exact(DBL_MAX));
            // In the normal range a few ulps wide: each quotient's operands
            // carry an ulp of truncation (2 eps relative in all), its rounding
            // an ulp, and each bound one step outwards.
            if (std::fabs(lo) > 1e-300 && std::fabs(hi) < 1e300) {
                CHECK(hi - lo <= 8 * std::numeric_limits<double>::epsilon() * std::fabs(hi));
                ++tight;
            }
        }
        std::fesetround(saved);
    }
    for (double d : {1.0, -0.1, 3.0e-310, -4.9e-324, 1.7e308, 0x1p-1022, 123456789.125, -0x1.fffffffffffffp1023}) {
        const Exact x(d);
        const auto [lo, hi] = enclose(mpq_numref(x.mpq()), mpq_denref(x.mpq()), 0);
        CHECK(Exact(lo) <= x);
        CHECK(x <= Exact(hi));
        if (std::fabs(d) >= 0x1p-1022) {  // normal: the double itself
            CHECK(lo == d);
            CHECK(hi == d);
        }
    }
    const Exact zero(0);
    CHECK(enclose(mpq_numref(zero.mpq()), mpq_denref(zero.mpq()), 5) == std::pair<double, double>{0.0, 0.0});
}
