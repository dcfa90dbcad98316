// Stage 5: the feasible grasp wrench set, the convex hull of the Minkowski
// sum of the contacts' wrench sets, enumerated in full: vertices, true
// (merged) facets and volume. Only support queries are used: the hull grows
// until every facet supports the sum, so the explicit product of all
// contact vertex combinations is never formed.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "tgq/grasp.hpp"
#include "tgq/polytope.hpp"

namespace tgq {

/// The grasp wrench set enumerated in full, and the quality read off its facets.
struct GraspWrenchSet {
    int dimension = -1;                                   ///< 6 when full-dimensional; -1 when empty or flat
    Eigen::Matrix<double, Eigen::Dynamic, 6> vertices;    ///< extreme points
    Eigen::Matrix<double, Eigen::Dynamic, 6> normals;     ///< one unit outward normal per true facet
    Eigen::VectorXd offsets;                              ///< normal . w <= offset
    std::vector<std::vector<int>> facet_vertices;         ///< vertex indices on each true facet
    int simplices = 0;                                    ///< simplicial facets of the triangulated boundary
    double volume = 0;
    double quality = 0;                                   ///< min offset, 0 without force closure
    bool force_closure = false;
    std::string volume_exact;                             ///< "p/q" (Exact only)
    std::string quality_squared_exact;                    ///< "p/q" (Exact only)
};

/// Every vertex and true facet of the grasp wrench set of a valid grasp, in the
/// given arithmetic. Float raises tgq::NumericalFailure rather than return a
/// hull that lost convexity; use Exact there.
GraspWrenchSet grasp_wrench_set(const Grasp& grasp, Arithmetic arithmetic = Arithmetic::Float);

}  // namespace tgq
