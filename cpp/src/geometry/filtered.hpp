// The filtered predicate of the exact path (private): CGAL's
// Filtered_predicate pattern, in the one form every exact stage uses.
//
// A sign decision (which side of a plane, which orientation) is written once
// over the number type. It is evaluated first on intervals that enclose the
// rational inputs, and in rationals only when that interval cannot tell; on
// the paper's sets most decisions are far from zero, and an interval product
// costs a few instructions where a product of multi-hundred-digit rationals
// costs thousands.
//
// Why the answer is exact:
//  - Every input interval encloses its rational (enclose in number.hpp bounds
//    it in any FPU mode; scaled_interval encloses x / 2^s, whose sign is x's
//    for any s).
//  - Iv is CGAL::Interval_nt_advanced, whose arithmetic is outward rounded
//    only while the FPU rounds towards +infinity. interval_sign_of holds
//    CGAL::Protect_FPU_rounding<true> for exactly the interval evaluation and
//    restores the caller's mode after it, so the exact fallback and all float
//    code run in the default mode. Under that mode each Iv operation returns
//    an interval containing the exact result of the operation on any points
//    of its operands, so by induction the final interval contains the exact
//    value of the predicate at the rational inputs.
//  - Hence a final interval [lo, hi] with lo > 0 (hi < 0) proves the sign +1
//    (-1), and [0, 0] proves 0. Otherwise the interval "cannot decide" and the
//    same predicate is evaluated in rationals: the answer never depends on
//    how tight the intervals were, only the cost does.
//  - Inputs must be finite: exact normals (integers of thousands of bits) are
//    scaled into double range by scaled_interval first. An overflowed or NaN
//    bound makes the comparisons above false, which reads as undecided.
#pragma once

#include <CGAL/FPU.h>

#include <array>
#include <cstddef>
#include <tuple>
#include <utility>

#include "geometry/number.hpp"

namespace tgq::detail {

/// A 6-vector as intervals (the exact 6-D hull's and the certificates').
using Box6 = std::array<Iv, 6>;

/// What interval_sign_of returns when the interval straddles zero.
constexpr int kUndecided = 2;

/// +1, -1 or 0 as the interval v proves of the value it encloses, else kUndecided.
inline int proven_sign(const Iv& v) {
    if (v.inf() > 0) return 1;
    if (v.sup() < 0) return -1;
    return v.inf() == 0 && v.sup() == 0 ? 0 : kUndecided;
}

/// proven_sign(on_intervals()), the interval arithmetic run under upward
/// rounding (the contract of Iv) and the caller's rounding mode restored.
template <class F>
int interval_sign_of(F&& on_intervals) {
    CGAL::Protect_FPU_rounding<true> guard;
    return proven_sign(on_intervals());
}

/// The filtered predicate: the sign proven by `on_intervals` (returning an
/// Iv), or `exactly()` (returning -1, 0 or 1) when the interval cannot
/// decide. The two evaluate the same predicate, on enclosures and on the
/// rationals (or on an integer form of them: a common denominator cleared
/// does not change a sign).
template <class F, class G>
int filtered_sign(F&& on_intervals, G&& exactly) {
    const int s = interval_sign_of(std::forward<F>(on_intervals));
    return s != kUndecided ? s : exactly();
}

/// Interval enclosures of rationals, of their arrays (to_iv(x) for each x),
/// and of intervals (themselves): the argument conversion of filtered_sign_of.
inline Iv to_iv(const Exact& x) { return scaled_interval(x, 0); }
inline const Iv& to_iv(const Iv& x) { return x; }
template <class T, std::size_t N>
auto to_iv(const std::array<T, N>& a) {
    std::array<Iv, N> r;
    for (std::size_t i = 0; i < N; ++i) r[i] = to_iv(a[i]);
    return r;
}

/// The sign of pred(args...) for a predicate written once, generically over
/// the number type (e.g. a generic lambda returning a.p - b): evaluated on
/// the arguments' enclosures (converted before the rounding mode changes),
/// and on the rational arguments themselves only when those cannot decide.
template <class Pred, class... Args>
int filtered_sign_of(const Pred& pred, const Args&... args) {
    const auto boxes = std::make_tuple(to_iv(args)...);
    return filtered_sign([&] { return std::apply(pred, boxes); }, [&] { return CGAL::sign(pred(args...)); });
}

/// a . p - b over any number type: the affine side test of the hulls, the
/// cone cut and the certificates, as a predicate for filtered_sign_of.
struct AffineValue {
    template <class T, std::size_t N>
    T operator()(const std::array<T, N>& a, const std::array<T, N>& p, const T& b) const {
        return dot(a, p) - b;
    }
};

}  // namespace tgq::detail
