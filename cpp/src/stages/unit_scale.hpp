// Power-of-two normalisation of the tensions (private).
//
// Every set tgq builds is homogeneous of degree 1 in the tensions (forces,
// wrenches, the ball's radius), so the answer at tensions x s is s times the
// answer at the natural scale. The float geometry, however, only works in a
// band of scales: hull3's triple test squares cross products (degree 4 in
// the forces) and hull6's facet normals are 5x5 minors (degree 5, squared
// degree 10), so at forces of 1e+-80 those products overflow to inf or
// underflow to 0 and the sets silently come out wrong (measured on main: the
// N+1 fingertip set had 8 vertices instead of 17 at tensions x 1e80, and the
// float quality was 0 without force closure at x 1e+-100). Its tolerances are
// already relative (eps times the data's own magnitude); the range is what
// breaks.
//
// Multiplying a double by 2^k is exact as long as the result stays a normal
// number, and + - * / sqrt and every relative tolerance commute with it. So
// the float stages run on tensions times 2^-k, with k the exponent of the
// largest tension (the largest scaled tension lies in [1, 2)), and their
// results are multiplied by 2^k: for every s = 2^j that is bit for bit the
// computation at s = 1, and for other s it differs only by the rounding of
// the scaled inputs. A tension below 2^-1022 times the largest one would lose
// bits when scaled; it is then far below the others' rounding error.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>

#include "geometry/hull3.hpp"
#include "tgq/grasp.hpp"

namespace tgq::detail {

/// Exponent k with 2^k <= the finger's largest maximal tension < 2^(k+1);
/// 0 when every tension is 0 (nothing to normalise).
inline int tension_exponent(const Finger& f) {
    double m = 0;
    for (Eigen::Index j = 0; j < f.max_tensions.size(); ++j) m = std::max(m, f.max_tensions(j));
    return m > 0 && std::isfinite(m) ? std::ilogb(m) : 0;
}

inline int tension_exponent(const Grasp& g) {
    int k = INT_MIN;
    for (const Finger& f : g.fingers)
        if (f.max_tensions.size() && f.max_tensions.maxCoeff() > 0) k = std::max(k, tension_exponent(f));
    for (const Tendon& t : g.tendons)
        if (t.max_tension > 0 && std::isfinite(t.max_tension)) k = std::max(k, std::ilogb(t.max_tension));
    return k == INT_MIN ? 0 : k;
}

/// The finger with every tension limit multiplied by 2^k.
inline Finger scale_tensions(Finger f, int k) {
    auto by = [k](double x) { return std::ldexp(x, k); };
    f.max_tensions = f.max_tensions.unaryExpr(by);
    if (f.min_tensions.size()) f.min_tensions = f.min_tensions.unaryExpr(by);
    return f;
}

inline Grasp scale_tensions(Grasp g, int k) {
    for (Finger& f : g.fingers) f = scale_tensions(std::move(f), k);
    for (Tendon& t : g.tendons) {
        t.max_tension = std::ldexp(t.max_tension, k);
        t.min_tension = std::ldexp(t.min_tension, k);
    }
    return g;
}

// Lengths (DH a and d, the base translation, moment arms) enter a finger's
// force set only as the ratio of moment arms to the Jacobian: f solves
// J^T f = R t, and J and R both scale with the unit of length. The same
// power-of-two normalisation therefore leaves the force set bit for bit as it
// is while keeping J J^T (degree 2 in lengths) inside the double range; at
// lengths of 1e+-200 it underflowed and the posture was reported singular.

/// Exponent m with 2^m <= the finger's largest length < 2^(m+1); 0 if all are 0.
inline int length_exponent(const Finger& f) {
    double m = f.base.topRightCorner<3, 1>().cwiseAbs().maxCoeff();
    if (f.moment_arms.size()) m = std::max(m, f.moment_arms.cwiseAbs().maxCoeff());
    if (f.dh.rows()) m = std::max({m, f.dh.col(0).cwiseAbs().maxCoeff(), f.dh.col(2).cwiseAbs().maxCoeff()});
    return m > 0 && std::isfinite(m) ? std::ilogb(m) : 0;
}

/// The finger with every length multiplied by 2^m (its force sets are unchanged).
inline Finger scale_lengths(Finger f, int m) {
    auto by = [m](double x) { return std::ldexp(x, m); };
    f.base.topRightCorner<3, 1>() = f.base.topRightCorner<3, 1>().unaryExpr(by);
    f.dh.col(0) = f.dh.col(0).unaryExpr(by);
    f.dh.col(2) = f.dh.col(2).unaryExpr(by);
    f.moment_arms = f.moment_arms.unaryExpr(by);
    return f;
}

// A direction (a contact normal, a cone reference) is given by any nonzero
// finite vector, and Eigen's normalized() squares its entries: a normal of
// length 1e-300 or 1e300 would underflow to 0 or overflow to inf. Dividing
// by a power of two first brings the largest entry into [1, 2) without a
// rounding, so the unit vector is bit for bit that of the vector at the
// natural scale.

/// v times 2^-e, e the exponent of v's largest entry (v itself if it is 0).
inline Eigen::Vector3d binary_normalised(const Eigen::Vector3d& v) {
    const double m = v.cwiseAbs().maxCoeff();
    if (!(m > 0) || !std::isfinite(m)) return v;
    const int e = std::ilogb(m);
    return v.unaryExpr([e](double x) { return std::ldexp(x, -e); });
}

/// The unit vector along a nonzero finite v, at any scale of v.
inline Eigen::Vector3d unit_direction(const Eigen::Vector3d& v) { return binary_normalised(v).normalized(); }

/// A float 3-D set built from tensions times 2^-k, brought back to the
/// original scale: points and offsets are multiplied by 2^k, normals keep
/// their direction (they are not unit, so leaving them as they are is exact).
inline void unscale(Hull3<double>& h, int k) {
    for (auto& v : h.vertices)
        for (double& x : v) x = std::ldexp(x, k);
    for (auto& f : h.facets) f.b = std::ldexp(f.b, k);
    for (auto& f : h.halfspaces) f.b = std::ldexp(f.b, k);
}

}  // namespace tgq::detail
