// Stage 6: grasp quality, the radius of the largest origin-centred ball in
// the feasible grasp wrench set (0 without force closure), computed from the
// contacts' support functions without forming the Minkowski sum.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "tgq/grasp.hpp"
#include "tgq/polytope.hpp"

namespace tgq {

/// Which program computes the quality. Sum: the paper's Minkowski sum of
/// per-contact sets (Minkowski-shaped grasps only, Grasp::is_minkowski).
/// LP: one support linear program over every contact and tendon per query
/// (any grasp). Auto: Sum exactly when the grasp is Minkowski-shaped.
enum class Route { Auto, Sum, LP };

/// How quality() computes: the arithmetic and its checks, simplification, ties.
struct QualityOptions {
    Arithmetic arithmetic = Arithmetic::Float;
    Route route = Route::Auto;
    /// Float answer, then an exact check of that answer (its binding facet
    /// supports the set exactly and its polytope holds the ball exactly);
    /// if the check fails the answer is computed exactly instead. Implies
    /// exact arithmetic for the reported value.
    bool certified = false;
    /// Exact arithmetic only (tgq::InvalidInput otherwise, and with
    /// certified): decide every step of the expanding iteration in rationals
    /// instead of certifying a float iteration run on the exact sets. Same
    /// answer, 10-100x slower; kept as an independent check.
    bool exact_search = false;
    /// Safety cap on hull refinements (float path); exceeding it throws
    /// tgq::NumericalFailure rather than looping.
    int max_iterations = 200000;
    /// Simplify every object force set to at most this many vertices before
    /// forming wrenches (0: no simplification), by quadric-error edge
    /// collapse; with `conservative` the simplified set is contained in the
    /// original, so the quality is a certified lower bound.
    int simplify = 0;
    bool conservative = false;
    /// Float arithmetic only: after the binding facet is found, keep refining
    /// the facets as near as it (within 1e-10 of the set's size) and report
    /// every one that supports the set in QualityResult::ties. Symmetric
    /// grasps have several binding facets, and the quality's one-sided
    /// derivatives (tgq.sensitivity) need all of them.
    bool ties = false;
};

/// Per-contact sizes (the spec's `contacts` result entry).
struct ContactSummary {
    int fingertip_vertices = 0;
    int object_vertices = 0;
    int wrenches = 0;
};

/// The facet of the grasp wrench set that is nearest to the origin.
struct BindingFacet {
    Eigen::Matrix<double, 6, 1> normal = Eigen::Matrix<double, 6, 1>::Zero();  ///< unit, outward
    double offset = 0;  ///< normal . w <= offset on the set; equals the quality
    /// The 6 support points spanning it: for each, the index of the wrench
    /// chosen in every contact (rows of contact_wrenches()).
    std::vector<std::vector<int>> support;
};

/// The quality and how it was obtained (the spec's result object, and more).
struct QualityResult {
    double value = 0;             ///< N; correctly rounded sqrt of value_squared when exact
    bool force_closure = false;
    std::string arithmetic;       ///< "float", "exact" or "certified"
    std::string value_squared;    ///< exact "p/q" (exact and certified only)
    std::vector<ContactSummary> contacts;
    bool has_binding = false;
    BindingFacet binding;
    int iterations = 0;           ///< hull refinements
    int support_queries = 0;
    int hull_vertices = 0;        ///< support points held at the end
    /// Certified mode: "verified" when the exact check accepted the float
    /// polytope's answer with no further refinement, "corrected" otherwise.
    std::string certificate;
    double float_value = 0;       ///< certified mode: the float answer checked (NaN if the float path gave up)
    /// Exact and certified modes: how the exact answer was obtained,
    /// "certificate" (a float iteration proved exactly, see certified) or
    /// "search" (the iteration itself run in rationals).
    std::string exact_route;
    /// With QualityOptions::ties: every binding facet (the one in `binding`
    /// first), each a supporting hyperplane of the set at the quality's distance.
    std::vector<BindingFacet> ties;
    /// "sum" or "lp": the program that computed it.
    std::string route;
    /// False when the set is unbounded (LP route only; a Minkowski sum of
    /// polytopes is bounded). The quality is then the distance to the
    /// nearest facet, or +inf (value_squared "inf") when the set is all of
    /// wrench space.
    bool bounded = true;
    /// Unit directions along which the set was found unbounded (not
    /// necessarily all of its recession cone).
    std::vector<Eigen::Matrix<double, 6, 1>> recession_directions;
};

/// Grasp quality of a valid grasp.
QualityResult quality(const Grasp& grasp, const QualityOptions& options = {});

}  // namespace tgq
