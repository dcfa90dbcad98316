// The templated stages of the pipeline (private), one implementation for
// both number types; each is defined and explicitly instantiated in the
// source file of its concept.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/hull3.hpp"
#include "geometry/number.hpp"
#include "tgq/grasp.hpp"
#include "tgq/kinematics.hpp"
#include "tgq/polytope.hpp"

namespace tgq::detail {

/// fingertip_force_set.cpp: the strong-sense fingertip force set of a finger:
/// by enumeration for few tendons, else grown from support queries.
template <class NT>
Hull3<NT> fingertip_set(const Finger& finger, const FingerKinematics& kin, const std::string& field);

/// The same set by enumerating every basic solution of the tension slice
/// (exponential in the tendon count; also the reference of the tests).
template <class NT>
Hull3<NT> fingertip_set_enumerated(const Finger& finger, const FingerKinematics& kin, const std::string& field);

/// The same set grown from support queries, a linear program per query
/// (cost follows the output, not 2^l), for any tendon count.
template <class NT>
Hull3<NT> fingertip_set_support(const Finger& finger, const FingerKinematics& kin, const std::string& field);

/// The exact set from the float enumeration's vertices, each formed in
/// rationals from its basis and every facet proved by an exact LP dual
/// bound (so the vertex set is the exact enumeration's); nothing when the
/// proof fails (float merged or missed a vertex), and the caller enumerates
/// exactly. fingertip_set<Exact> takes this route first where it enumerates.
std::optional<Hull3<Exact>> fingertip_set_proved(const Finger& finger, const FingerKinematics& kin,
                                                 const std::string& field);

/// The float fingertip set of `finger` built at the unit scale
/// (unit_scale.hpp: tensions and lengths normalised by powers of two, so the
/// float geometry stays in range at any scale): `tip` receives the set at
/// tensions x 2^-k, `kin` the kinematics with the fingertip position in the
/// finger's own units; returns k (unscale(tip, k) gives the set itself).
int unit_scaled_fingertip_set(const Finger& finger, const std::string& field, FingerKinematics& kin,
                              Hull3<double>& tip);

/// True when the fingers differ at most in name and base pose: joints,
/// posture, routing, coupling and tension limits all equal.
bool same_design_but_base(const Finger& a, const Finger& b);

/// unit_scaled_fingertip_set for a finger of `like`'s design (same_design_but_base)
/// from like's unit-scaled set `like_tip`, by the linear map between their
/// bases: a force set is the base-frame set mapped by the base (the paper's
/// hands repeat one finger design, so 2 of 3 fingertip sets cost a 3 x 3
/// map instead of a hull). Same contract and exponent as
/// unit_scaled_fingertip_set; the vertices differ from a direct build by
/// the rounding of the map.
int rebased_fingertip_set(const Finger& finger, const std::string& field, const Finger& like,
                          const Hull3<double>& like_tip, FingerKinematics& kin, Hull3<double>& tip);

/// friction_cone.cpp: unit normal and the k edge directions (doubles: they
/// need a square root and trigonometry, so they are rounded once).
struct Cone {
    V3<double> normal;
    std::vector<V3<double>> edges;
};
Cone friction_cone_of(const Contact& contact);

/// Throws NumericalFailure naming `field` where the rounded pyramid has
/// fewer than 3 edge directions, and on the float path also where it is
/// thinner than the float 3-D stages resolve (adjacent unit edges closer
/// than 1e-7): the cut would come out flat, a silent quality 0.
void require_resolved(const Cone& cone, const std::string& field, bool float_path);

/// object_force_set.cpp: fingertip set cut by the friction pyramid.
template <class NT>
Hull3<NT> object_set(const Hull3<NT>& fingertip, const Cone& cone);

/// simplify.cpp: at most k vertices approximating a solid set by
/// Garland-Heckbert edge collapse (run on doubles), re-hulled; with
/// `conservative` the result lies inside `set` (exactly for Exact). Sets of
/// dimension < 3 or with <= k vertices come back unchanged; k < 4 throws
/// InvalidInput.
template <class NT>
Hull3<NT> simplify_set(const Hull3<NT>& set, int k, bool conservative);

/// contact_wrenches.cpp: w = [f; lambda d x f] (+/- lambda gamma (f.n) n).
template <class NT>
std::vector<V6<NT>> wrenches_of(const Hull3<NT>& object, const Contact& contact, const Cone& cone,
                                const Eigen::Vector3d& contact_point, const Grasp& grasp);

/// Every contact's sets, fingers computed once each.
template <class NT>
struct ContactSets {
    int finger = -1;
    Hull3<NT> fingertip;
    Hull3<NT> object;
    std::vector<V6<NT>> wrenches;
};

/// Options of stages 1-4 that change the sets (not the arithmetic).
struct StageOptions {
    int simplify = 0;           ///< max object-set vertices after simplification (0: none)
    bool conservative = false;  ///< simplified set contained in the original
};

/// contact_wrenches.cpp: runs stages 1-4 for every contact (the Grasp is
/// valid by construction), each finger's force set computed once. With
/// `only` >= 0, for that contact alone (the others stay empty): asking for
/// one contact's set must not cost every contact's.
template <class NT>
std::vector<ContactSets<NT>> contact_sets(const Grasp& grasp, const StageOptions& options = {}, int only = -1);

/// contact_wrenches.cpp: throws InvalidInput unless grasp.is_minkowski():
/// the per-contact stages exist only for such grasps.
void require_minkowski(const Grasp& grasp);

/// Converts an internal hull to the public result type.
template <class NT>
Polytope3 to_public(const Hull3<NT>& h);

}  // namespace tgq::detail
