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
    std::string quality_squared_exact;                    ///< "p/q" (Exact and certified)
    std::string arithmetic;                               ///< "float", "exact" or "certified"
    /// Certified mode: "verified" when the float enumeration's own boundary
    /// complex was proved exactly (see grasp_wrench_set), "corrected" when
    /// the answer had to come from another enumeration.
    std::string certificate;
    double float_volume = 0;  ///< certified mode: the float volume checked (NaN if the float path gave up)
};

/// The grasp wrench set of a valid grasp, fully enumerated. Float: with
/// relative tolerances; throws tgq::NumericalFailure where the float hull
/// cannot stay convex. Exact: in rationals throughout (slow: minutes on the
/// paper's baselines). Certified (`certified`, which overrides
/// `arithmetic`): the float enumeration, then a proof of it on the exact
/// contact sets: every boundary simplex lies on an exact hyperplane that
/// supports the set, the simplices form a cycle that winds around the
/// interior (so they cover the boundary), and then facets, offsets, force
/// closure, quality and volume are computed exactly from them, so they are
/// the exact enumeration's (volume_exact, quality_squared_exact; facets one
/// per exact facet plane, even where float split or merged one). Vertices
/// include every extreme point; a support point float put on a facet's
/// interior is not removed. If the proof fails, a float enumeration of the
/// exact sets rounded once is proved instead, and failing that the exact
/// enumeration runs.
GraspWrenchSet grasp_wrench_set(const Grasp& grasp, Arithmetic arithmetic = Arithmetic::Float, bool certified = false);

}  // namespace tgq
