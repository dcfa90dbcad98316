// Exact certificate of a float full enumeration of the grasp wrench set
// (private): the counterpart, for facets and volume, of certificate.hpp for
// the quality.
//
// The float enumeration ends with a closed simplicial complex C (Hull6's
// boundary simplices, each with a combinatorial orientation, every ridge
// shared by two of them) whose vertices are support points of K, grouped
// into candidate facets. Its output is proved, not trusted, on the exact
// contact sets (every point made exact from the wrenches it sums):
//
//  on the boundary: every simplex of C has its six exact points on an exact
//    hyperplane that supports K (in every contact, the wrench its first
//    point uses maximises the normal over that contact's exact set); the
//    planes are those of the candidate facets' seeds, or a simplex's own
//    where it is off its group's plane. So C lies in the boundary of K.
//  a cycle: with their orientations, C's simplices cancel on every ridge.
//  winding: the winding number w(x) of C is then 0 outside K (the outside is
//    connected, unbounded and misses C) and one constant w0 inside (the
//    interior is connected and misses C). w0 is counted on a ray from an
//    interior point through the centroid y of one simplex: y lies in the
//    relative interior of its facet, so only simplices of that facet's plane
//    can contain it, and each that does (y in its relative interior) adds
//    its orientation seen from the interior point. w0 != 0 proves that C
//    covers the boundary of K.
//
// Then, exactly: vol K = (sum over C of orientation x det[p_0..p_5]) /
// (720 w0) (the signed cones from the origin integrate w; nothing assumes
// the float complex unfolded), the facets of K are exactly the distinct
// planes found (a covered facet's relative interior meets only simplices of
// its own plane), the origin is interior iff every offset is positive, and
// q^2 = min b^2 / |u|^2. Every vertex of K is one of C's points (an extreme
// point of K in a simplex of points of K is one of them); a point of C that
// is not extreme (float misjudged a tie) is not dropped and can be listed.
// A failed check is not an error: the caller enumerates otherwise.
#pragma once

#include <string>
#include <vector>

#include "geometry/hull6.hpp"
#include "geometry/number.hpp"

namespace tgq::detail {

struct EnumerationCertificate {
    bool ok = false;
    std::string failure;  ///< which check failed, when !ok
    struct Facet {
        V6<Exact> u;              ///< outward normal, a primitive integer vector
        Exact b;                  ///< u . x <= b on K, with equality on the facet
        std::vector<int> points;  ///< ids (into Hull6::points) of C's points on it
    };
    std::vector<Facet> facets;               ///< every facet of K, once
    std::vector<int> points;                 ///< ids of the points C uses, ascending
    std::vector<V6<Exact>> exact_points;     ///< per id in `points`
    Exact volume;
    bool force_closure = false;
    Exact quality_squared;  ///< 0 without force closure
    int winding = 0;        ///< w0
    int exact_tests = 0;    ///< on-plane and support decisions taken in rationals
};

/// Proves (or refutes) `hull`'s enumeration, whose candidate facets are the
/// groups `groups` (simplex ids, the seed first), against the exact contact
/// sets; `to_exact` maps float wrench indices to exact ones as in
/// certify() (certificate.hpp).
EnumerationCertificate certify_enumeration(const Hull6<double>& hull, const std::vector<std::vector<int>>& groups,
                                           const std::vector<std::vector<V6<Exact>>>& exact_sets,
                                           const std::vector<std::vector<int>>& to_exact);

}  // namespace tgq::detail
