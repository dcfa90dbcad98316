// Oracles and measures shared by the 3-D hull tests (test_hull3,
// test_growing_hull, test_fingertip_support).
#pragma once

#include <CGAL/Simple_cartesian.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <set>
#include <vector>

#include "geometry/hull3.hpp"

namespace tgq_test {

/// The extreme points of `pts` by CGAL on a plain rational kernel (no
/// filters, and a different algorithm from tgq's hulls), as exact coordinates.
inline std::set<tgq::detail::V3<tgq::detail::Exact>> extreme_oracle(
    const std::vector<tgq::detail::V3<tgq::detail::Exact>>& pts) {
    using K = CGAL::Simple_cartesian<tgq::detail::Exact>;
    std::vector<K::Point_3> in, out;
    for (const auto& p : pts) in.emplace_back(K::FT(p[0]), K::FT(p[1]), K::FT(p[2]));
    CGAL::extreme_points_3(in, std::back_inserter(out));
    std::set<tgq::detail::V3<tgq::detail::Exact>> r;
    for (const auto& p : out) r.insert({p.x(), p.y(), p.z()});
    return r;
}

/// Largest distance, along the unit normal and in doubles, by which a point
/// of `pts` lies beyond a halfspace of h (-inf when h has none).
template <class NT, class PT>
double worst_beyond(const tgq::detail::Hull3<NT>& h, const std::vector<tgq::detail::V3<PT>>& pts) {
    double worst = -INFINITY;
    for (const auto& f : h.halfspaces) {
        const auto a = tgq::detail::to_double(f.a);
        const double n = std::sqrt(tgq::detail::dot(a, a));
        const double b = tgq::detail::Num<NT>::to_double(f.b);
        for (const auto& p : pts) worst = std::max(worst, (tgq::detail::dot(a, tgq::detail::to_double(p)) - b) / n);
    }
    return worst;
}

}  // namespace tgq_test
