// The expanding-polytope iteration of the quality stage (private; defined
// in quality.cpp for both number types), declared here so that the
// certificate's tests can build the float polytopes it checks.
#pragma once

#include <vector>

#include "geometry/hull6.hpp"
#include "tgq/quality.hpp"

namespace tgq::detail {

/// Outcome of the iteration: the inner polytope and its binding facet.
template <class NT>
struct Epa {
    bool force_closure = false;
    bool has_binding = false;  ///< false when K is flat or empty
    int binding = -1;          ///< facet of `hull` nearest the origin, supporting K
    int iterations = 0;
    std::vector<int> ties;     ///< with collect_ties: every supporting facet as near as `binding`, it first
    Hull6<NT> hull;
};

/// Refines the facet nearest the origin until it supports K = sum of
/// `sets`; throws NumericalFailure after `max_iter` refinements. With
/// `collect_ties`, goes on refining the facets within the tie tolerance of
/// the binding one and records those that support K as well. `Support` is
/// SupportFunction<NT> (K the Minkowski sum of `sets`) or HandSupport<NT>
/// (K a whole hand's set, `sets` empty): the iteration only asks it for
/// support points and their scale.
template <class NT, class Support>
Epa<NT> run(const std::vector<std::vector<V6<NT>>>& sets, Support& support, int max_iter,
            bool collect_ties = false);

/// The quality result of a finished iteration (defined in quality.cpp);
/// `refine`: a float answer that stands is fitted again where its binding
/// facet is thin.
template <class NT, class Support>
void fill_quality(QualityResult& r, Epa<NT>& e, Support& support, bool refine = true);

}  // namespace tgq::detail
