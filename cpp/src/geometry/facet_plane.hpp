// Float: the plane of a thin binding facet, fitted again (private).
//
// A facet of the inner polytope Q is a simplex of six support points; its
// normal comes from their 5x6 edge matrix and is only as good as eps times
// that matrix's condition number. On near-degenerate grasps the binding
// simplex can be very thin (six points nearly in a 4-flat) while the true
// facet of K it lies on is not: measured on the N+1 two-finger baseline with
// fingers[0].dh[2][1] = 1e-9, a simplex of condition 7e10 whose normal was
// tilted enough to put its distance 1.9e-8 (relative) below the exact
// quality, with Hull6's widened tolerance still calling it supporting.
// The plane of the whole facet is well conditioned: it is fitted (least
// squares, by SVD) through the points of Q and the support points of K near
// the simplex's plane, and then the distance is the support value along the
// fitted normal. The fit is accepted only when those points are coplanar to
// within the float rounding and spread over five dimensions; else the
// caller raises NumericalFailure.
//
// The constants below (the tilt's clamp, the spread 1e-6) decide only
// whether a fit is found, not how right its distance is: b = h(u) is the
// support value along a unit u, an upper bound of the quality for any u,
// and the caller (refine_thin_binding) proves the lower bound to within
// `tight` over every simplex of Q. A poor choice costs a NumericalFailure,
// never a wrong number.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "geometry/hull6.hpp"

namespace tgq::detail {

struct FittedPlane {
    bool ok = false;
    V6<double> u{};      ///< unit, outward
    double b = 0;        ///< h(u): u . x <= b on K
    double residual = 0; ///< largest |u . p - b| over the points fitted
};

/// Facet f's hyperplane fitted through every point of Q and every support
/// point of K (along f's normal tilted by a small angle towards each of
/// five in-plane directions) within f's tolerance of it; `tight` is the
/// coplanarity (absolute) the fit must reach.
template <class Support>
FittedPlane fit_facet_plane(const Hull6<double>& hull, int f, Support& support, double tight) {
    FittedPlane out;
    const auto& F = hull.facets[f];
    const double un = std::sqrt(dot(F.u, F.u));
    V6<double> u0;
    for (int j = 0; j < 6; ++j) u0[j] = F.u[j] / un;
    const double b0 = F.b / un, t0 = F.tol / un;
    std::vector<V6<double>> cand;
    std::set<std::vector<int>> seen;
    for (const auto& p : hull.points)
        if (std::fabs(dot(u0, p.p) - b0) <= t0 && seen.insert(p.parts).second) cand.push_back(p.p);
    // Tilts: larger than the normal's own error (t0 over the set's size),
    // so that each exposes a vertex of the true facet extreme in that
    // direction, and small against the angles to the neighbouring facets.
    // At least 1e-9 = 10 Num<double>::eps: the support query counts values
    // within eps |u| scale as ties, so a smaller tilt could not change its
    // choice; at most 1e-3, below the dihedral angles of the paper's sets.
    Eigen::Matrix<double, 6, 6> basis = Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::Matrix<double, 6, 1> n0;
    for (int j = 0; j < 6; ++j) n0(j) = u0[j];
    basis.col(0) = n0;
    const Eigen::Matrix<double, 6, 6> q = Eigen::HouseholderQR<Eigen::Matrix<double, 6, 6>>(basis).householderQ();
    const double tilt = std::clamp(10 * t0 / hull.scale, 1e-9, 1e-3);
    for (int k = 1; k < 6; ++k)
        for (int sgn : {1, -1}) {
            V6<double> d;
            for (int j = 0; j < 6; ++j) d[j] = u0[j] + sgn * tilt * q(j, k);
            SupportPoint<double> sp = support(d);
            if (std::fabs(dot(u0, sp.p) - b0) <= t0 && seen.insert(sp.parts).second) cand.push_back(sp.p);
        }
    // Fit, then keep the points on the fitted plane to within `tight` and
    // fit again (the wide gather can hold a neighbouring facet's points).
    V6<double> u = u0;
    double b = b0, gather = t0;
    for (int round = 0; round < 3; ++round) {
        std::vector<const V6<double>*> on;
        for (const auto& p : cand)
            if (std::fabs(dot(u, p) - b) <= gather) on.push_back(&p);
        if (on.size() < 6) return out;
        Eigen::Matrix<double, Eigen::Dynamic, 6> m(on.size(), 6);
        Eigen::Matrix<double, 1, 6> mean = Eigen::Matrix<double, 1, 6>::Zero();
        for (std::size_t i = 0; i < on.size(); ++i)
            for (int j = 0; j < 6; ++j) m(i, j) = (*on[i])[j];
        mean = m.colwise().mean();
        m.rowwise() -= mean;
        Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 6>> svd(m, Eigen::ComputeFullV);
        const auto s = svd.singularValues();
        // Spread over five dimensions: else the fit is as thin as the simplex
        // (1e-6 only refuses fits: see the note at the top).
        if (!(s(4) > 1e-6 * s(0))) return out;
        const Eigen::Matrix<double, 6, 1> v = svd.matrixV().col(5);
        double along = 0;
        for (int j = 0; j < 6; ++j) along += v(j) * u0[j];
        for (int j = 0; j < 6; ++j) u[j] = along < 0 ? -v(j) : v(j);
        b = 0;
        for (int j = 0; j < 6; ++j) b += u[j] * mean(j);
        double res = 0;
        for (const auto* p : on) res = std::max(res, std::fabs(dot(u, *p) - b));
        out.residual = res;
        gather = tight;
    }
    if (out.residual > tight) return out;
    out.b = dot(u, support(u).p);
    // The fitted plane must support K: no point of K beyond it.
    if (out.b - b > tight) return out;
    out.u = u;
    out.ok = true;
    return out;
}

}  // namespace tgq::detail
