// 3-D convex hulls of any dimension over both number types (private).
// Full-dimensional sets of up to 150 points (all the paper's sets) take a
// triple test shared by both types: float with one tolerance per plane,
// exact decided in intervals and on integers where those cannot tell.
// Larger sets take CGAL's convex_hull_3 (Epick on doubles, a Lazy rational
// kernel on rationals). Points that are coplanar, collinear or coincident
// (normal cases here: a finger that can only push in a plane, a contact
// reduced to the zero force) are handled directly.
#pragma once

#include <vector>

#include "geometry/number.hpp"

namespace tgq::detail {

/// A halfspace a.x <= b.
template <class NT>
struct Halfspace3 {
    V3<NT> a;
    NT b;
};

template <class NT>
struct Hull3 {
    int dimension = -1;                        ///< -1 empty, 0 point, 1 segment, 2 polygon, 3 solid
    std::vector<V3<NT>> vertices;              ///< extreme points only
    std::vector<std::vector<int>> faces;       ///< merged faces, CCW from outside (dimension 3)
    std::vector<Halfspace3<NT>> facets;        ///< one per face (dimension 3)
    /// Halfspaces whose intersection is the set, for every dimension (for a
    /// flat set: both sides of its affine hull plus side planes).
    std::vector<Halfspace3<NT>> halfspaces;
    std::vector<std::pair<int, int>> edges;    ///< vertex index pairs
};

/// Convex hull of `points` (duplicates allowed; on the float path points
/// closer than eps * scale are merged first).
template <class NT>
Hull3<NT> hull3(const std::vector<V3<NT>>& points);

/// Sign of a.p - b: exact for Exact (interval filter, rationals only when
/// the interval straddles zero), with |x| <= tol counting as zero for double.
int sign_affine(const V3<double>& a, const V3<double>& p, double b, double tol);
int sign_affine(const V3<Exact>& a, const V3<Exact>& p, const Exact& b, double tol);

/// True when p satisfies every halfspace (float path: within eps * scale).
template <class NT>
bool contains(const Hull3<NT>& h, const V3<NT>& p);

/// Removes duplicate points (exactly equal, or within eps * scale on the float path).
template <class NT>
std::vector<V3<NT>> unique_points(const std::vector<V3<NT>>& points);

}  // namespace tgq::detail
