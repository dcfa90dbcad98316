// Exact certificate of a float grasp quality (private).
//
// The float expanding-polytope iteration ends with an inner polytope Q of
// support points and a binding facet F. Re-deciding every step of that
// iteration in rationals is what made the exact path slow; instead its end
// result is checked once, in exact arithmetic, on the exact contact sets:
//
//  upper bound: F's hyperplane, through F's six vertices made exact,
//    supports K exactly: in every contact, the wrench that F's first vertex
//    uses maximises the exact normal over that contact's exact set. So no
//    ball wider than q* = dist(0, aff F) fits in K.
//  lower bound: the open ball B(0, q*) lies in K. Orient every facet of Q so
//    that the origin sees it positively (det[p_0; ...; p_5] > 0). If the
//    oriented facets form a cycle (every ridge cancels) and each lies in a
//    closed halfspace u.x >= b with b / |u| >= q*, the ball misses the cycle,
//    so the cycle's winding number is the same about every point of the
//    ball as about the origin, where it is positive (each simplex a ray
//    crosses counts +1). Points of nonzero winding lie in conv(Q), inside K.
//
// Nothing is assumed of the float run, so a float polytope built from sets
// that differ from the exact ones (a vertex split by rounding) is checked
// just the same. Each test runs in interval arithmetic first and in
// rationals only where the interval cannot decide (ties: facets on the
// binding hyperplane or on a symmetric twin of it), so the cost is a few
// interval operations per facet plus a handful of exact normals. A failed
// check is not an error: the caller then runs the exact iteration.
#pragma once

#include <string>
#include <vector>

#include "geometry/hull6.hpp"
#include "geometry/number.hpp"

namespace tgq::detail {

struct Certificate {
    bool ok = false;             ///< the float polytope proves the exact answer below
    bool force_closure = false;
    Exact quality_squared;       ///< exact q*^2 (0 without force closure)
    std::string failure;         ///< which check failed, when !ok
    int exact_tests = 0;         ///< decisions the interval filter left to rationals
};

/// Checks `hull`'s answer against the exact contact wrench sets.
/// `to_exact[c][j]` is the index in `exact_sets[c]` of the float wrench j
/// of contact c (the identity when the float sets are the exact ones
/// rounded), or -1 when wrench j has no exact counterpart.
Certificate certify(const Hull6<double>& hull, int binding, const std::vector<std::vector<V6<Exact>>>& exact_sets,
                    const std::vector<std::vector<int>>& to_exact);

/// True when the 6-vertex simplices (point ids), each with its sign (+-1),
/// cancel on every ridge: as a chain their boundary is zero, a cycle. Both
/// certificates rest on it (winding numbers are defined for cycles).
bool ridges_cancel(const std::vector<const std::array<int, 6>*>& simplices, const std::vector<int>& signs);

/// The float hull's live facets (`alive`) and, for every point they use, the
/// exact wrench index chosen in each contact (`idx[v][c]`; empty for unused
/// points), through `to_exact` as for certify. Both certificates start from
/// it. Returns nullptr, or why the float points have no exact counterpart.
const char* exact_support_indices(const Hull6<double>& hull, const std::vector<std::vector<V6<Exact>>>& exact_sets,
                                  const std::vector<std::vector<int>>& to_exact, std::vector<int>& alive,
                                  std::vector<std::vector<int>>& idx);

/// match_wrenches' tolerance, relative to the sets' size. A float wrench
/// and the exact wrench it stands for differ by the float stages' error:
/// each decides to Num<double>::eps (1e-10) of the size (points that close
/// are merged, and an exact cluster 1e-31 wide shows as one float vertex),
/// a few stages deep; 1e-7 is 1000 eps. It need not be tight: with a float
/// wrench matched to a wrong exact one, or to none, a certificate fails (it
/// proves its claims on the exact sets, whatever indices it is given) and
/// the caller falls back to the exact path, so this trades speed only.
constexpr double kMatchRelTol = 1e-7;

/// For each float wrench of every contact, the index of the exact wrench
/// nearest to it, or -1 when none is within `tol` (max-norm, absolute).
std::vector<std::vector<int>> match_wrenches(const std::vector<std::vector<V6<double>>>& float_sets,
                                             const std::vector<std::vector<V6<Exact>>>& exact_sets, double tol);

}  // namespace tgq::detail
