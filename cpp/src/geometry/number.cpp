#include "geometry/number.hpp"

#include <gmp.h>

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <stdexcept>

namespace tgq::detail {

std::string to_string(const Exact& x) {
    const mpq_srcptr q = x.mpq();
    char* num = mpz_get_str(nullptr, 10, mpq_numref(q));
    std::string s(num);
    void (*freefunc)(void*, size_t);
    mp_get_memory_functions(nullptr, nullptr, &freefunc);
    freefunc(num, std::char_traits<char>::length(num) + 1);
    if (mpz_cmp_ui(mpq_denref(q), 1) != 0) {
        char* den = mpz_get_str(nullptr, 10, mpq_denref(q));
        s += "/";
        s += den;
        freefunc(den, std::char_traits<char>::length(den) + 1);
    }
    return s;
}

namespace {

// Rounds the positive integer m * 2^e (with `sticky` set when the true value
// is strictly above m * 2^e) to the nearest double, ties to even.
double round_to_double(mpz_t m, long e, bool sticky) {
    const long bits = static_cast<long>(mpz_sizeinbase(m, 2));
    if (bits > 53) {
        const long drop = bits - 53;
        mpz_t kept, rest, half;
        mpz_inits(kept, rest, half, nullptr);
        mpz_fdiv_q_2exp(kept, m, drop);
        mpz_fdiv_r_2exp(rest, m, drop);
        mpz_setbit(half, drop - 1);
        const int c = mpz_cmp(rest, half);
        const bool up = c > 0 || (c == 0 && (sticky || mpz_odd_p(kept)));
        if (up) mpz_add_ui(kept, kept, 1);
        const double r = std::ldexp(mpz_get_d(kept), static_cast<int>(e + drop));
        mpz_clears(kept, rest, half, nullptr);
        return r;
    }
    return std::ldexp(mpz_get_d(m), static_cast<int>(e));
}

}  // namespace

std::pair<double, double> enclose(mpz_srcptr num, mpz_srcptr den, long shift) {
    const int s = mpz_sgn(num);
    if (s == 0) return {0.0, 0.0};
    constexpr double kUlp = 0x1p-53;  // of a double in [0.5, 1)
    long en = 0, ed = 0;
    // Truncated towards zero, in [0.5, 1): |num| lies in [mn, mn + kUlp) * 2^en.
    const double mn = std::fabs(mpz_get_d_2exp(&en, num));
    const double md = mpz_get_d_2exp(&ed, den);
    // A double: den a power of two and num's odd part within 53 bits, so mn
    // is num's whole mantissa; then in the normal range the value is mn * 2^e.
    // (An odd den, the common case, fails the first test at its lowest bit.)
    const long den_bits = static_cast<long>(mpz_sizeinbase(den, 2));
    if (static_cast<long>(mpz_scan1(den, 0)) == den_bits - 1 &&
        static_cast<long>(mpz_sizeinbase(num, 2)) - static_cast<long>(mpz_scan1(num, 0)) <= 53) {
        const long e = en - (den_bits - 1) - shift;
        if (e >= -1021 && e <= 1024) {
            const double v = std::ldexp(s > 0 ? mn : -mn, static_cast<int>(e));
            return {v, v};
        }
    }
    const long e = en - ed - shift;
    // |num / den| lies in [mn / (md + kUlp), (mn + kUlp) / md] * 2^e. The sums
    // are exact (multiples of kUlp up to 1); each quotient is within an ulp of
    // the true one in any rounding mode, so one step outwards bounds it.
    double lo = std::nextafter(mn / (md + kUlp), 0.0);
    double hi = std::nextafter((mn + kUlp) / md, HUGE_VAL);
    // Scaled by 2^e: exact in the normal range. Below it ldexp may round, by
    // less than the smallest subnormal, which can carry a result up to
    // DBL_MIN but not to 2 DBL_MIN: there the lower bound becomes 0 and the
    // upper one steps up. Above the range an overflow gives infinity or, when
    // rounding down or towards zero, DBL_MAX: the upper bound becomes
    // infinite and the lower one the largest double.
    const int k = static_cast<int>(std::clamp(e, -2200L, 2200L));
    lo = std::ldexp(lo, k);
    hi = std::ldexp(hi, k);
    if (!(lo >= 2 * DBL_MIN)) lo = 0.0;
    if (lo > DBL_MAX) lo = DBL_MAX;
    if (hi < 2 * DBL_MIN) hi = std::nextafter(hi, HUGE_VAL);
    if (hi >= DBL_MAX) hi = HUGE_VAL;
    return s > 0 ? std::pair<double, double>{lo, hi} : std::pair<double, double>{-hi, -lo};
}

double to_double_correctly_rounded(const Exact& x) {
    const int s = CGAL::sign(x);
    if (s == 0) return 0.0;
    const mpq_srcptr q = x.mpq();
    mpz_t num, den, quo, rem;
    mpz_inits(num, den, quo, rem, nullptr);
    mpz_abs(num, mpq_numref(q));
    mpz_set(den, mpq_denref(q));
    // Scale so that the integer quotient has at least 55 bits.
    long e = 55 - (static_cast<long>(mpz_sizeinbase(num, 2)) - static_cast<long>(mpz_sizeinbase(den, 2)));
    if (e > 0) mpz_mul_2exp(num, num, e); else mpz_mul_2exp(den, den, -e);
    mpz_fdiv_qr(quo, rem, num, den);
    const double r = round_to_double(quo, -e, mpz_sgn(rem) != 0);
    mpz_clears(num, den, quo, rem, nullptr);
    return s > 0 ? r : -r;
}

double sqrt_correctly_rounded(const Exact& x) {
    const int s = CGAL::sign(x);
    if (s < 0) throw std::domain_error("sqrt of a negative rational");
    if (s == 0) return 0.0;
    const mpq_srcptr q = x.mpq();
    mpz_t num, den, quo, rem, root;
    mpz_inits(num, den, quo, rem, root, nullptr);
    mpz_set(num, mpq_numref(q));
    mpz_set(den, mpq_denref(q));
    // sqrt(num/den) = sqrt(num * 2^(2k) / den) * 2^-k; pick k so the integer
    // square root has at least 55 bits, then the remainder decides stickiness.
    long k = 56 - (static_cast<long>(mpz_sizeinbase(num, 2)) - static_cast<long>(mpz_sizeinbase(den, 2))) / 2;
    if (k > 0) mpz_mul_2exp(num, num, 2 * k); else mpz_mul_2exp(den, den, -2 * k);
    mpz_fdiv_qr(quo, rem, num, den);
    mpz_t sq;
    mpz_init(sq);
    mpz_sqrtrem(root, sq, quo);
    const bool sticky = mpz_sgn(sq) != 0 || mpz_sgn(rem) != 0;
    const double r = round_to_double(root, -k, sticky);
    mpz_clears(num, den, quo, rem, root, sq, nullptr);
    return r;
}

}  // namespace tgq::detail
