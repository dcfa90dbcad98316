// The quality of a whole hand's grasp wrench set W (the LP route): the
// expanding-polytope iteration of quality.cpp on HandSupport's support
// points, with unbounded sets handled as below.
//
// Unbounded sets. W = conv(P) + C, with C its recession cone. The quality is
// the radius of the largest origin-centred ball in W. For the box
// B_T = {|w_i| <= T}, the largest origin-centred ball in W n B_T has radius
// min(q_W, T) exactly: a ball lies in an intersection iff it lies in both
// sets, and B_T's largest is T. So the iteration runs on the bounded set
// W n B_T (the same program with six more rows and bounded wrench
// variables), and where it finds q_T < T, that is q_W, and its binding
// facet is a facet of W (a box facet is at distance T). Where q_T = T, q_W
// >= T: if C is all of wrench space (tested exactly: C holds the seven
// vertices of a simplex around the origin), q_W = +inf; otherwise q_W is
// finite and T grows until it exceeds q_W. Every step is an exact statement
// about W, so the same code is right in rationals, and in float it is as
// accurate as the bounded iteration on W n B_T. (This is the sound scheme
// the design's homogeneous hull would also give, without a 7-D hull.) The
// first box is T = 1, the tensions' scale after unit_scale's normalisation,
// growing by 2^4, so T stays within a factor 16 of what the set needs and
// the float tolerances, relative to T, stay near those of a bounded set.
#include "geometry/hand_quality.hpp"

#include <cmath>
#include <limits>

#include "geometry/expanding_polytope.hpp"
#include "geometry/hand_support.hpp"
#include "tgq/errors.hpp"
#include "tgq/kinematics.hpp"

namespace tgq::detail {

namespace {

constexpr int kBoxGrowth = 4;   // T *= 2^4 per retry
constexpr int kMaxBoxes = 17;   // up to T = 2^64

// Per contact, its generators (the LP route forms no per-contact sets, so
// their vertex counts stay 0).
void summarize_lp(QualityResult& r, const Grasp& g) {
    r.contacts.assign(g.contacts.size(), ContactSummary{});
    for (std::size_t c = 0; c < g.contacts.size(); ++c)
        r.contacts[c].wrenches = g.contacts[c].cone_edges * (g.contacts[c].torsional_friction > 0 ? 2 : 1);
}

// One iteration on W (no box) or W n B_T. `box_binds`: the binding facet is
// at distance T (so q_W >= T). Throws UnboundedSupport without a box.
template <class NT>
QualityResult iterate(const Grasp& g, const HandKinematics& kin, const ProgramBox& box, const QualityOptions& o,
                      bool& box_binds) {
    HandSupport<NT> support(g, kin, box);
    QualityResult r;
    box_binds = false;
    if (!support.feasible()) {
        // No tensions in their bounds balance any contact forces: W is empty.
        r.value = 0;
        r.force_closure = false;
        if constexpr (Num<NT>::exact) r.value_squared = "0";
        return r;
    }
    Epa<NT> e = run(std::vector<std::vector<V6<NT>>>{}, support, o.max_iterations, o.ties);
    fill_quality(r, e, support);
    // Support points carry bases, not per-contact wrench indices.
    r.binding.support.clear();
    for (auto& t : r.ties) t.support.clear();
    if (box.box && r.has_binding && r.force_closure) {
        if constexpr (Num<NT>::exact) {
            box_binds = !(Exact(r.value_squared) < Num<NT>::from(box.half) * Num<NT>::from(box.half));
        } else {
            box_binds = !(r.value < box.half * (1 - 1e-9));
        }
    }
    return r;
}

template <class NT>
QualityResult hand_quality_as(const Grasp& g, const QualityOptions& o) {
    const HandKinematics kin = hand_kinematics(g);
    std::vector<V6<double>> rays;
    bool box_binds = false;
    try {
        return iterate<NT>(g, kin, ProgramBox{}, o, box_binds);
    } catch (const UnboundedSupport& u) {
        rays.push_back(u.ray);
    }
    QualityResult r;
    auto directions = [&](QualityResult& out) {
        out.bounded = false;
        for (const auto& ray : rays) out.recession_directions.push_back(Eigen::Map<const Eigen::Matrix<double, 6, 1>>(ray.data()));
    };
    if (recession_spans<NT>(g, kin)) {
        r.value = std::numeric_limits<double>::infinity();
        r.force_closure = true;
        if constexpr (Num<NT>::exact) r.value_squared = "inf";
        directions(r);
        return r;
    }
    double half = 1;
    for (int k = 0; k < kMaxBoxes; ++k, half = std::ldexp(half, kBoxGrowth)) {
        ProgramBox box;
        box.box = true;
        box.half = half;
        try {
            r = iterate<NT>(g, kin, box, o, box_binds);
        } catch (const UnboundedSupport&) {
            // W n B_T is bounded; a program that says otherwise lost its
            // feasibility to rounding (inputs far apart in scale).
            throw NumericalFailure("grasp quality: a support program inside the bounding box came out unbounded in "
                                   "float arithmetic; use certified=True or exact arithmetic");
        }
        if (!box_binds) {
            directions(r);
            return r;
        }
    }
    throw NumericalFailure("grasp quality: the unbounded set's nearest facet lies beyond 2^64 times the tension scale");
}

}  // namespace

QualityResult hand_quality(const Grasp& grasp, const QualityOptions& o) {
    if (o.simplify != 0) throw InvalidInput("simplify", "0 on the LP route (it has no per-contact sets to simplify)", std::to_string(o.simplify));
    const bool exact = o.certified || o.arithmetic == Arithmetic::Exact;
    QualityResult r;
    if (!exact) {
        r = hand_quality_as<double>(grasp, o);
        r.arithmetic = "float";
    } else if (!o.certified) {
        r = hand_quality_as<Exact>(grasp, o);
        r.arithmetic = "exact";
        r.exact_route = "search";
    } else {
        // Certified: the float answer, checked against the iteration run in
        // rationals on exact support programs (always right; no float
        // basis is trusted).
        double float_value = std::numeric_limits<double>::quiet_NaN();
        try {
            float_value = hand_quality_as<double>(grasp, o).value;
        } catch (const NumericalFailure&) {
        }
        r = hand_quality_as<Exact>(grasp, o);
        r.arithmetic = "certified";
        r.exact_route = "search";
        r.float_value = float_value;
        const bool same = float_value == r.value ||
                          std::fabs(float_value - r.value) <= 1e-9 * std::max(1.0, std::fabs(r.value));
        r.certificate = same ? "verified" : "corrected";
    }
    r.route = "lp";
    summarize_lp(r, grasp);
    return r;
}

}  // namespace tgq::detail
