#include "tgq/friction_cone.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "stages/stages.hpp"
#include "stages/unit_scale.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {

Cone friction_cone_of(const Contact& c) {
    // Directions at any scale (unit_scale.hpp): the reference only orients
    // the pyramid, so its power-of-two normalisation changes no bit of t.
    const Eigen::Vector3d n = unit_direction(c.normal);
    Eigen::Vector3d ref = c.has_cone_reference ? binary_normalised(c.cone_reference) : Eigen::Vector3d::UnitX();
    Eigen::Vector3d t = ref - ref.dot(n) * n;
    // "Parallel" is decided relative to |ref|, so scaled references agree.
    if (!c.has_cone_reference && t.norm() <= 1e-12 * ref.norm()) {
        ref = Eigen::Vector3d::UnitY();
        t = ref - ref.dot(n) * n;
    }
    t.normalize();
    const Eigen::Vector3d b = n.cross(t);
    Cone cone;
    cone.normal = {n(0), n(1), n(2)};
    const double pi = std::acos(-1.0);
    // An edge is a ray, known only up to a positive factor: near the top of
    // the double range mu (cos t + sin b) would overflow (mu sqrt 2), so
    // there the ray is taken times 2^-e (exact on mu; n's share is below
    // mu's rounding anyway).
    const double s = c.friction >= 0x1p512 ? std::ldexp(1.0, -std::ilogb(c.friction)) : 1.0;
    for (int j = 0; j < c.cone_edges; ++j) {
        const double th = 2.0 * pi * j / c.cone_edges;
        const Eigen::Vector3d e = s * n + (s * c.friction) * (std::cos(th) * t + std::sin(th) * b);
        cone.edges.push_back({e(0), e(1), e(2)});
    }
    return cone;
}

void require_resolved(const Cone& cone, const std::string& field, bool float_path) {
    // The edges n + mu (cos t + sin b) are rounded to doubles, and both
    // arithmetics cut by the planes through consecutive edges. Where mu is
    // below the rounding of n's entries (1e-17 for a normal off the axes)
    // the edges round to fewer than three directions: the planes are then
    // zero or opposite and would keep the whole fingertip set, the answer
    // of unbounded friction. No arithmetic has this pyramid's edges.
    int distinct = 0;
    for (std::size_t j = 0; j < cone.edges.size() && distinct < 3; ++j) {
        bool seen = false;
        for (std::size_t i = 0; i < j && !seen; ++i) seen = cone.edges[i] == cone.edges[j];
        distinct += !seen;
    }
    if (distinct < 3)
        throw NumericalFailure(field + ": the friction pyramid's edges round to fewer than 3 directions around the normal (the friction is below the rounding of the normal's entries); no arithmetic represents this pyramid");
    if (!float_path) return;
    // Float: the cut of the fingertip set is a needle whose width is the
    // sine w between adjacent edges times its length, and the 3-D stages
    // resolve eps = 1e-10 of a set's size; below 1000 eps the cut's faces
    // are within a few tolerances of one another and float would return a flat
    // set (quality 0, no force closure).
    // (w from unit edges scaled by a power of two: adjacent edges of
    // subnormal mu have products below the double range.)
    double w = 1;
    const std::size_t k = cone.edges.size();
    for (std::size_t j = 0; j < k; ++j) {
        const Eigen::Vector3d a = unit_direction({cone.edges[j][0], cone.edges[j][1], cone.edges[j][2]});
        const Eigen::Vector3d b = unit_direction({cone.edges[(j + 1) % k][0], cone.edges[(j + 1) % k][1], cone.edges[(j + 1) % k][2]});
        w = std::min(w, (b - a).norm());
    }
    if (w < 1e3 * Num<double>::eps)
        throw NumericalFailure(field + ": the friction pyramid is thinner (adjacent edges " + std::to_string(w) +
                               " apart) than float arithmetic resolves against the fingertip set (1e-7); use certified=True or exact arithmetic");
}

}  // namespace tgq::detail

namespace tgq {

Eigen::MatrixX3d friction_cone(const Grasp& grasp, int contact) {
    if (contact < 0 || contact >= static_cast<int>(grasp.contacts.size()))
        throw InvalidInput("contact", "an index in [0, " + std::to_string(grasp.contacts.size()) + ")", std::to_string(contact));
    const detail::Cone cone = detail::friction_cone_of(grasp.contacts[contact]);
    Eigen::MatrixX3d e(cone.edges.size(), 3);
    for (std::size_t j = 0; j < cone.edges.size(); ++j)
        for (int i = 0; i < 3; ++i) e(j, i) = cone.edges[j][i];
    return e;
}

}  // namespace tgq
