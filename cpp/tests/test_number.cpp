// number.hpp: the exact number type's conversions and gcd-sparing
// arithmetic. Oracles: GMP's own rational comparisons and CGAL::Gmpq's
// operators, which reduce after every step.
#include <catch2/catch.hpp>

#include <cfenv>
#include <cfloat>
#include <cmath>
#include <limits>
#include <random>

#include "geometry/number.hpp"

using namespace tgq::detail;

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


// dot and cross over Exact reduce once (signed_products); the oracle is the
// same sum in Gmpq operators. The rationals mix integers (the exact normals),
// zeros, equal and coprime denominators, and numerators of up to 2000 bits.
TEST_CASE("exact dot and cross are the Gmpq sums of products", "[number]") {
    std::mt19937_64 rng(7);
    auto big = [&](int bits) {
        CGAL::Gmpz z(0);
        for (int b = 0; b < bits; b += 60) z = z * CGAL::Gmpz(static_cast<long>(1L << 60)) + CGAL::Gmpz(static_cast<long>(rng() >> 4));
        return z;
    };
    const CGAL::Gmpz shared = big(120) + 1;
    auto rational = [&]() -> Exact {
        switch (rng() % 5) {
            case 0: return Exact(0);
            case 1: return Exact(big(1 + static_cast<int>(rng() % 2000)));                      // an integer
            case 2: return Exact(big(1 + static_cast<int>(rng() % 300))) / Exact(shared);      // a shared denominator
            case 3: return -Exact(big(1 + static_cast<int>(rng() % 2000))) / Exact(big(1 + static_cast<int>(rng() % 200)) + 1);
            default: return Exact(std::ldexp(static_cast<double>(rng() >> 11), -static_cast<int>(rng() % 80)));
        }
    };
    for (int trial = 0; trial < 3000; ++trial) {
        V6<Exact> a, b;
        for (int i = 0; i < 6; ++i) a[i] = rational(), b[i] = rational();
        Exact ref6 = a[0] * b[0];
        for (int i = 1; i < 6; ++i) ref6 += a[i] * b[i];
        const Exact got6 = dot(a, b);
        REQUIRE(got6 == ref6);
        // Reduced: the same numerator and denominator as Gmpq's.
        CHECK(mpz_cmp(mpq_denref(got6.mpq()), mpq_denref(ref6.mpq())) == 0);
        const V3<Exact> x{a[0], a[1], a[2]}, y{b[0], b[1], b[2]};
        const V3<Exact> c = cross(x, y);
        CHECK(c[0] == x[1] * y[2] - x[2] * y[1]);
        CHECK(c[1] == x[2] * y[0] - x[0] * y[2]);
        CHECK(c[2] == x[0] * y[1] - x[1] * y[0]);
        CHECK(mpz_cmp(mpq_denref(c[2].mpq()), mpq_denref((x[0] * y[1] - x[1] * y[0]).mpq())) == 0);
    }
    // Cancellation to zero: the canonical zero is 0/1.
    const V3<Exact> p{Exact(1) / 3, Exact(2) / 7, Exact(5)}, q{Exact(2) / 3, Exact(4) / 7, Exact(10)};
    for (const auto& v : cross(p, q)) {
        CHECK(v == 0);
        CHECK(mpz_cmp_ui(mpq_denref(v.mpq()), 1) == 0);
    }
}
