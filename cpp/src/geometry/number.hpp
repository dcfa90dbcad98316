// The arithmetic axis of tgq (private). Every geometric stage is a template
// over a number type NT, instantiated for `double` (fast, tolerances) and
// `Exact` (GMP rationals, no tolerances). Num<NT> is the one place where the
// two differ: how a quantity is compared with zero.
#pragma once

#include <CGAL/Gmpq.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace tgq::detail {

using Exact = CGAL::Gmpq;

template <class NT>
struct Num;

template <>
struct Num<double> {
    static constexpr bool exact = false;
    /// Relative tolerance of the float path's sign decisions. The paper's sets
    /// are built from quantities of order 1e-3..1e3; 1e-10 relative keeps
    /// near-coincident vertices merged while being far above double rounding.
    static constexpr double eps = 1e-10;
    static double from(double x) { return x; }
    static double to_double(double x) { return x; }
    /// Sign of x where |x| <= eps * scale counts as zero.
    static int sign(double x, double scale) {
        const double t = eps * scale;
        return x > t ? 1 : (x < -t ? -1 : 0);
    }
    /// Sign of x where |x| <= tol counts as zero (absolute tolerance).
    static int sign_within(double x, double tol) { return x > tol ? 1 : (x < -tol ? -1 : 0); }
    static double magnitude(double x) { return std::fabs(x); }
    /// Sign of a - b where |a - b| <= eps * scale counts as zero.
    static int compare(double a, double b, double scale) { return sign(a - b, scale); }
};

template <>
struct Num<Exact> {
    static constexpr bool exact = true;
    static Exact from(double x) { return Exact(x); }
    static double to_double(const Exact& x) { return CGAL::to_double(x); }
    static int sign(const Exact& x, double /*scale*/) { return CGAL::sign(x); }
    static int sign_within(const Exact& x, double /*tol*/) { return CGAL::sign(x); }
    static double magnitude(const Exact& x) { return std::fabs(CGAL::to_double(x)); }
    /// Sign of a - b (a comparison: no rational subtraction).
    static int compare(const Exact& a, const Exact& b, double /*scale*/) { return CGAL::compare(a, b); }
};

/// mpz_t with value semantics, for the exact stages' hot spots: products of
/// integers (rationals brought to a common denominator) need no gcd, where
/// every Gmpq operation reduces its result.
class Z {
public:
    Z() { mpz_init(v_); }
    Z(const Z& o) { mpz_init_set(v_, o.v_); }
    Z(Z&& o) noexcept { mpz_init(v_); mpz_swap(v_, o.v_); }
    Z& operator=(Z o) noexcept { mpz_swap(v_, o.v_); return *this; }
    ~Z() { mpz_clear(v_); }
    mpz_ptr get() { return v_; }
    mpz_srcptr get() const { return v_; }

private:
    mpz_t v_;
};

/// l = lcm(l, d) (skipped when d already divides l).
inline void lcm_into(Z& l, mpz_srcptr d) {
    if (!mpz_divisible_p(l.get(), d)) mpz_lcm(l.get(), l.get(), d);
}

/// out = v * den, an integer: den must be a multiple of v's denominator.
inline void to_multiple(Z& out, const Exact& v, const Z& den) {
    mpz_divexact(out.get(), den.get(), mpq_denref(v.mpq()));
    mpz_mul(out.get(), out.get(), mpq_numref(v.mpq()));
}

/// v as integers over one positive denominator: d = the lcm of v's
/// denominators and x[k] = v[k] d, so that products of coordinates of such
/// points (the exact fallbacks of the filtered predicates) need no gcd.
template <std::size_t N>
void to_integers(const std::array<Exact, N>& v, Z& d, std::array<Z, N>& x) {
    mpz_set_ui(d.get(), 1);
    for (const auto& c : v) lcm_into(d, mpq_denref(c.mpq()));
    for (std::size_t k = 0; k < N; ++k) to_multiple(x[k], v[k], d);
}

/// The exact stages' filter type: interval arithmetic, valid while the
/// caller holds CGAL::Protect_FPU_rounding<true> (filtered.hpp).
using Iv = CGAL::Interval_nt_advanced;

/// Bounds [lo, hi] of num / den / 2^shift (den > 0; shift may be negative),
/// in any rounding mode: the value itself where it is a double (a dyadic
/// rational whose odd part has at most 53 bits, in the normal range), else
/// the quotient of the leading bits of num and den widened to hold the
/// truncated rest, at most 8 eps wide relative. It replaces
/// CGAL::to_interval, which converts through MPFR: on the exact 2N/3
/// baseline (callgrind) mpfr_set_q took about 1300 instructions per call and
/// 9 % of the quality, where enclose takes about 480.
std::pair<double, double> enclose(mpz_srcptr num, mpz_srcptr den, long shift);

/// An interval holding x / 2^shift (shift may be negative): exact normals
/// are multi-thousand-bit integers, outside double range until scaled.
inline Iv scaled_interval(const Exact& x, long shift) {
    return Iv(enclose(mpq_numref(x.mpq()), mpq_denref(x.mpq()), shift));
}

inline Iv scaled_interval(mpz_srcptr z, long shift) {
    static const Z one = [] {
        Z u;
        mpz_set_ui(u.get(), 1);
        return u;
    }();
    return Iv(enclose(z, one.get(), shift));
}

template <class NT>
using V3 = std::array<NT, 3>;
template <class NT>
using V6 = std::array<NT, 6>;

template <class NT, std::size_t D>
NT dot(const std::array<NT, D>& a, const std::array<NT, D>& b) {
    NT s = a[0] * b[0];
    for (std::size_t i = 1; i < D; ++i) s += a[i] * b[i];
    return s;
}

/// sum_k sign_k x_k y_k (sign_k = +1 or -1), the same rational as the sum of
/// Gmpq products but reduced once: each Gmpq product and sum takes gcds of
/// its multi-thousand-bit numerators (a quarter of an exact quality, with
/// dot and cross its largest users), where this takes one, of the sum and
/// the common denominator.
template <std::size_t K>
Exact signed_products(const std::array<const Exact*, K>& x, const std::array<const Exact*, K>& y,
                      const std::array<int, K>& sign) {
    Z den, t, acc;
    mpz_set_ui(den.get(), 1);
    std::array<Z, K> dk;
    for (std::size_t k = 0; k < K; ++k) {
        mpz_mul(dk[k].get(), mpq_denref(x[k]->mpq()), mpq_denref(y[k]->mpq()));
        lcm_into(den, dk[k].get());
    }
    for (std::size_t k = 0; k < K; ++k) {
        if (mpq_sgn(x[k]->mpq()) == 0 || mpq_sgn(y[k]->mpq()) == 0) continue;
        mpz_divexact(t.get(), den.get(), dk[k].get());
        mpz_mul(t.get(), t.get(), mpq_numref(x[k]->mpq()));
        mpz_mul(t.get(), t.get(), mpq_numref(y[k]->mpq()));
        if (sign[k] > 0) mpz_add(acc.get(), acc.get(), t.get());
        else mpz_sub(acc.get(), acc.get(), t.get());
    }
    Exact r;  // its own GMP value (a fresh Gmpq shares no rep)
    mpz_swap(mpq_numref(r.mpq()), acc.get());
    mpz_swap(mpq_denref(r.mpq()), den.get());
    mpq_canonicalize(r.mpq());
    return r;
}

template <std::size_t D>
Exact dot(const std::array<Exact, D>& a, const std::array<Exact, D>& b) {
    std::array<const Exact*, D> x, y;
    std::array<int, D> sign;
    for (std::size_t i = 0; i < D; ++i) x[i] = &a[i], y[i] = &b[i], sign[i] = 1;
    return signed_products<D>(x, y, sign);
}

template <class NT, std::size_t D>
std::array<NT, D> sub(const std::array<NT, D>& a, const std::array<NT, D>& b) {
    std::array<NT, D> r;
    for (std::size_t i = 0; i < D; ++i) r[i] = a[i] - b[i];
    return r;
}

template <class NT, std::size_t D>
std::array<NT, D> add(const std::array<NT, D>& a, const std::array<NT, D>& b) {
    std::array<NT, D> r;
    for (std::size_t i = 0; i < D; ++i) r[i] = a[i] + b[i];
    return r;
}

template <class NT, std::size_t D>
std::array<NT, D> scale_v(const std::array<NT, D>& a, const NT& s) {
    std::array<NT, D> r;
    for (std::size_t i = 0; i < D; ++i) r[i] = a[i] * s;
    return r;
}

template <class NT>
V3<NT> cross(const V3<NT>& a, const V3<NT>& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

inline V3<Exact> cross(const V3<Exact>& a, const V3<Exact>& b) {
    auto term = [&](int i, int j) { return signed_products<2>({&a[i], &a[j]}, {&b[j], &b[i]}, {1, -1}); };
    return {term(1, 2), term(2, 0), term(0, 1)};
}

/// Largest |coordinate| as a double: the scale of the float tolerances.
template <class NT, std::size_t D>
double magnitude(const std::array<NT, D>& a) {
    double m = 0;
    for (const auto& x : a) m = std::max(m, Num<NT>::magnitude(x));
    return m;
}

template <class NT, std::size_t D>
std::array<double, D> to_double(const std::array<NT, D>& a) {
    std::array<double, D> r;
    for (std::size_t i = 0; i < D; ++i) r[i] = Num<NT>::to_double(a[i]);
    return r;
}

/// The exponent e of a's largest |coordinate|, to within one: 2^e times a
/// is within double range whatever a's own scale (0 when a is 0). Exact
/// normals of sets whose inputs reach the subnormals (friction 5e-324) have
/// entries far below 2^-1074, which to_double() makes 0 and a normalised
/// direction NaN.
template <class NT, std::size_t D>
long largest_exponent(const std::array<NT, D>& a) {
    long e = LONG_MIN;
    for (const auto& x : a) {
        if (x == NT(0)) continue;
        if constexpr (Num<NT>::exact) {
            const long bits = static_cast<long>(mpz_sizeinbase(mpq_numref(x.mpq()), 2)) -
                              static_cast<long>(mpz_sizeinbase(mpq_denref(x.mpq()), 2));
            e = std::max(e, bits);
        } else {
            e = std::max(e, static_cast<long>(std::ilogb(x)));
        }
    }
    return e == LONG_MIN ? 0 : e;
}

/// x times 2^-e, exactly (for double: while the result stays normal).
template <class NT>
double to_double_scaled(const NT& x, long e) {
    if constexpr (Num<NT>::exact) {
        mpq_t y;  // not through x.mpq(): Gmpq shares its representation between copies
        mpq_init(y);
        if (e >= 0) mpq_div_2exp(y, x.mpq(), static_cast<mp_bitcnt_t>(e));
        else mpq_mul_2exp(y, x.mpq(), static_cast<mp_bitcnt_t>(-e));
        const double d = mpq_get_d(y);
        mpq_clear(y);
        return d;
    } else {
        return std::ldexp(x, -static_cast<int>(std::clamp(e, -4000L, 4000L)));
    }
}

/// The unit vector along a (in doubles) and the factor 2^-e it was scaled
/// by before its norm was taken: u = a 2^-e / |a 2^-e|, n = |a 2^-e|, so
/// an offset b of the plane a . x = b is to_double_scaled(b, e) / n.
template <class NT, std::size_t D>
std::array<double, D> unit_of(const std::array<NT, D>& a, long& e, double& n) {
    e = largest_exponent(a);
    std::array<double, D> u;
    double s = 0;
    for (std::size_t i = 0; i < D; ++i) {
        u[i] = to_double_scaled(a[i], e);
        s += u[i] * u[i];
    }
    n = std::sqrt(s);
    for (double& x : u) x /= n;
    return u;
}

/// "p/q" in lowest terms ("p" when q = 1).
std::string to_string(const Exact& x);

/// The double nearest to sqrt(x) (ties to even), for x >= 0.
double sqrt_correctly_rounded(const Exact& x);

/// The double nearest to x (ties to even).
double to_double_correctly_rounded(const Exact& x);

}  // namespace tgq::detail
