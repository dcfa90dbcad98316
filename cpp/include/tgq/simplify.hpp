// Stage 3c (optional): simplification of an object force set to a few
// vertices by quadric-error edge collapse (Garland & Heckbert, the QSlim
// algorithm the paper uses, section II-A-4), for speed in large studies.
#pragma once

#include "tgq/grasp.hpp"
#include "tgq/polytope.hpp"

namespace tgq {

/// A convex polytope with at most `max_vertices` vertices approximating
/// `set`: the convex hull of the vertices left after collapsing edges of
/// its triangulated boundary in order of least quadric error, each
/// collapsed pair replaced by the point minimising the error.
///
/// With `conservative`, every such point that falls outside `set` is moved
/// back along the ray from the centroid of `set`'s vertices to its
/// boundary, so the result is contained in `set` (exactly, with
/// Arithmetic::Exact) and any quality computed from it is a lower bound.
/// Without it the result may poke slightly outside `set`.
///
/// The collapse itself always runs on doubles; with Arithmetic::Exact the
/// chosen points are converted exactly and the result is an exact hull
/// (the input's `exact_vertices` are used when present). Sets of dimension
/// below 3, or with at most `max_vertices` vertices, are returned
/// unchanged. Throws tgq::InvalidInput when `max_vertices` < 4.
Polytope3 simplify_force_set(const Polytope3& set, int max_vertices, bool conservative = false,
                             Arithmetic arithmetic = Arithmetic::Float);

/// object_force_set() of grasp.contacts[contact], simplified to at most
/// `max_vertices` vertices as simplify_force_set() does (the set that
/// quality() uses with QualityOptions::simplify).
Polytope3 simplified_object_force_set(const Grasp& grasp, int contact, int max_vertices, bool conservative = false,
                                      Arithmetic arithmetic = Arithmetic::Float);

}  // namespace tgq
