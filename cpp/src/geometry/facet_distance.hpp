// The origin against a facet plane (private): the one force-closure and
// distance rule of the quality iteration, its thin-facet refit, the full
// enumeration and both certificates.
//
// A polytope P with u.x <= b on P, its facet plane u.x = b: the origin is
// strictly inside P's side of it when b > 0 (P has the origin in its
// interior iff that holds for every facet), and its distance to the plane
// is b / |u|. Float: b is the float offset of a normal with error of order
// Hull6<double>::tol() relative (hull6.hpp), so |b| within
// |u| * scale * Hull6<double>::tol() of 0 counts as on the plane (no force
// closure); exact: the sign of b.
#pragma once

#include <cmath>

#include "geometry/hull6.hpp"
#include "geometry/number.hpp"

namespace tgq::detail {

template <class NT>
struct FacetDistance {
    bool inside = false;  ///< the origin is strictly beneath the plane (b > 0 beyond tolerance)
    /// The priority of facets: the signed distance b / |u| (float), or the
    /// signed squared distance sign(b) b^2 / |u|^2 (exact: no square root).
    NT key;
};

/// The origin against u.x = b, for a polytope of size `scale` (the bound
/// of |coordinate| that scales the float tolerance; unused when exact).
template <class NT>
FacetDistance<NT> facet_distance(const V6<NT>& u, const NT& b, double scale) {
    FacetDistance<NT> d;
    if constexpr (Num<NT>::exact) {
        d.inside = CGAL::sign(b) > 0;
        d.key = (b < 0 ? NT(-1) : NT(1)) * b * b / dot(u, u);
    } else {
        const double un = std::sqrt(dot(u, u));
        d.inside = Num<NT>::sign_within(b, un * scale * Hull6<NT>::tol()) > 0;
        d.key = b / un;
    }
    return d;
}

}  // namespace tgq::detail
