#include "tgq/quality.hpp"

#include <gmp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>

#include "geometry/certificate.hpp"
#include "geometry/expanding_polytope.hpp"
#include "geometry/facet_distance.hpp"
#include "geometry/facet_plane.hpp"
#include "geometry/hull6.hpp"
#include "geometry/hand_quality.hpp"
#include "geometry/hand_support.hpp"
#include "stages/stages.hpp"
#include "tgq/errors.hpp"
#include "stages/unit_scale.hpp"

namespace tgq::detail {
namespace {

// Signed squared distance (exact) or signed distance (float) of the origin
// to the facet's hyperplane: the priority of the expanding iteration.
template <class NT>
NT key_of(const typename Hull6<NT>::Facet& f) {
    if constexpr (Num<NT>::exact) {
        const NT uu = dot(f.u, f.u);
        return (f.b < 0 ? NT(-1) : NT(1)) * f.b * f.b / uu;
    } else {
        return f.b / std::sqrt(dot(f.u, f.u));
    }
}

template <class NT>
struct Entry {
    NT key;
    int id;
    unsigned gen;
    bool operator<(const Entry& o) const { return o.key < key; }  // min-heap
};

// Expanding-polytope iteration: refine the facet nearest the origin until it
// supports K. If its offset is positive it is then the nearest facet of K
// (Q is inside K, so no facet of K is nearer); if not, K misses the origin's
// neighbourhood and there is no force closure. Each refinement adds a new
// vertex of K, so the loop ends.
template <class NT, class Support>
void expand(Epa<NT>& e, Support& support, int max_iter, bool collect_ties) {
    auto& hull = e.hull;
    // Ties: facets whose distance is within this fraction of the set's size
    // of the binding one. Float facet distances carry errors of order
    // 1e-13 of the size on these sets; 1e-10 leaves room for that and is
    // still far below any one-sided difference quotient's resolution.
    constexpr double kTieTol = 1e-10;
    NT tie_limit(0);
    // Room up front for the facets of a paper-sized hull (about 1200 are
    // made on the three-finger baselines): growing the heap and the facet
    // array by doubling cost 1.7-1.8 % of those qualities' instructions.
    std::vector<Entry<NT>> heap;
    heap.reserve(4096);
    std::priority_queue<Entry<NT>> queue(std::less<Entry<NT>>(), std::move(heap));
    for (std::size_t f = 0; f < hull.facets.size(); ++f)
        if (hull.facets[f].alive) queue.push({key_of<NT>(hull.facets[f]), static_cast<int>(f), hull.facets[f].gen});
    while (!queue.empty()) {
        const Entry<NT> top = queue.top();
        queue.pop();
        const auto& F = hull.facets[top.id];
        if (!F.alive || F.gen != top.gen) continue;
        // A facet queued while pending (float) holds a lower bound of its key,
        // also when a side test has finalized it since: back into the queue
        // with its own key, so that facets are taken in the order of their keys.
        if constexpr (!Num<NT>::exact) {
            hull.finalize(top.id);
            const NT k = key_of<NT>(F);
            if (top.key < k) {
                queue.push({k, top.id, F.gen});
                continue;
            }
        }
        SupportPoint<NT> sp = support(F.u);
        // (A lost-convexity failure here is caught by certified mode, which
        // then corrects through the exact path.)
        if (hull.supports(top.id, sp, "grasp quality")) {
            if (!e.has_binding) {
                e.has_binding = true;
                e.binding = top.id;
                e.force_closure = facet_distance(F.u, F.b, hull.scale).inside;
                if (!collect_ties) return;
                e.ties.push_back(top.id);
                if constexpr (Num<NT>::exact)
                    tie_limit = top.key;  // exact keys: a tie is an equal distance
                else
                    tie_limit = top.key + kTieTol * hull.scale;
            } else {
                e.ties.push_back(top.id);
            }
            // Facets come off the heap nearest first: once the next one is
            // beyond the tie band, no later one can be a tie.
            while (!queue.empty() && !(hull.facets[queue.top().id].alive && hull.facets[queue.top().id].gen == queue.top().gen))
                queue.pop();
            if (queue.empty() || queue.top().key > tie_limit) return;
            continue;
        }
        if (++e.iterations > max_iter)
            throw NumericalFailure("grasp quality did not converge within " + std::to_string(max_iter) + " refinements");
        for (int nf : hull.insert(hull.add_point(std::move(sp)), top.id))
            queue.push({key_of<NT>(hull.facets[nf]), nf, hull.facets[nf].gen});
    }
    throw NumericalFailure("grasp quality: the hull lost all its facets (internal error)");
}

template <class NT>
std::vector<std::vector<V6<NT>>> wrench_sets(const std::vector<ContactSets<NT>>& sets) {
    std::vector<std::vector<V6<NT>>> w;
    for (const auto& s : sets) w.push_back(s.wrenches);
    return w;
}

// Float: where the binding simplex is thin, its own normal is not accurate
// enough for the distance (facet_plane.hpp); the distance is then read off
// the whole facet's fitted plane, or NumericalFailure says float cannot
// tell. Thin: the simplex's tolerance, widened for its condition number
// (Hull6::new_facet), exceeds 1e-9 of the distance, so the normal's error
// could reach the 1e-12 the float answer promises.
template <class Support>
void refine_thin_binding(QualityResult& r, Epa<double>& e, Support& support) {
    const auto& hull = e.hull;
    const auto& F = hull.facets[e.binding];
    const double un = std::sqrt(dot(F.u, F.u));
    const double key = F.b / un, t = F.tol / un;
    if (!(t > 10 * Hull6<double>::tol() * hull.scale && t > 1e-9 * std::fabs(key))) return;
    // Coplanarity of a true facet's float points: their rounding (eps times
    // the set's size, a few sums deep) with room to spare.
    const double tight = 1e-12 * hull.scale;
    const FittedPlane p = fit_facet_plane(hull, e.binding, support, tight);
    if (!p.ok)
        throw NumericalFailure("grasp quality: the binding facet is too thin to place in float arithmetic on these near-degenerate sets; use certified=True or exact arithmetic");
    // Lower bound: Q lies in K, and every point of a boundary simplex G of Q
    // is at least min_k u_G . p_k / |u_G| from the origin along G's own
    // normal, whatever its tilt; the binding simplex and its neighbours on
    // the same facet are at least min_k u . p_k along the fitted normal.
    // Both are dot products with rounding of order eps times the set's
    // size, not amplified by any condition number. If some simplex could be
    // nearer than the fitted plane by more than `tight`, float cannot tell.
    for (std::size_t g = 0; g < hull.facets.size(); ++g) {
        const auto& G = hull.facets[g];
        if (!G.alive) continue;
        const double gn = std::sqrt(dot(G.u, G.u));
        double own = std::numeric_limits<double>::infinity(), fitted = own;
        for (int v : G.v) {
            own = std::min(own, dot(G.u, hull.points[v].p) / gn);
            fitted = std::min(fitted, dot(p.u, hull.points[v].p));
        }
        if (std::max(own, fitted) < p.b - tight)
            throw NumericalFailure("grasp quality: a simplex within float error of the thin binding facet may be nearer on these near-degenerate sets; use certified=True or exact arithmetic");
    }
    e.force_closure = facet_distance(p.u, p.b, hull.scale).inside;
    r.force_closure = e.force_closure;
    for (int j = 0; j < 6; ++j) r.binding.normal(j) = p.u[j];
    r.binding.offset = p.b;
    r.value = e.force_closure ? p.b : 0.0;
}

// `refine`: the float answer stands as it is (not about to be replaced by
// a certificate's exact one), so a thin binding facet is fitted again.
template <class NT, class Support>
void fill_result(QualityResult& r, Epa<NT>& e, Support& support, bool refine = true) {
    r.force_closure = e.force_closure;
    r.iterations += e.iterations;
    r.support_queries += static_cast<int>(support.queries());
    r.hull_vertices = static_cast<int>(e.hull.points.size());
    if (!e.has_binding) return;
    const auto& F = e.hull.facets[e.binding];
    r.has_binding = true;
    // Scaled by a power of two before the norm (number.hpp): an exact
    // normal may lie far outside double range.
    long ex = 0;
    double un = 0;
    const auto u = unit_of(F.u, ex, un);
    for (int j = 0; j < 6; ++j) r.binding.normal(j) = u[j];
    r.binding.support.clear();
    for (int id : F.v) r.binding.support.push_back(e.hull.points[id].parts);
    r.ties.clear();
    for (int t : e.ties) {
        const auto& T = e.hull.facets[t];
        if (!T.alive) continue;  // cannot happen for a supporting facet, but never report a dead one
        BindingFacet b;
        long te = 0;
        double tn = 0;
        const auto tu = unit_of(T.u, te, tn);
        for (int j = 0; j < 6; ++j) b.normal(j) = tu[j];
        b.offset = to_double_scaled(T.b, te) / tn;
        for (int id : T.v) b.support.push_back(e.hull.points[id].parts);
        r.ties.push_back(std::move(b));
    }
    if constexpr (Num<NT>::exact) {
        const NT q2 = F.b * F.b / dot(F.u, F.u);
        const double q = sqrt_correctly_rounded(q2);
        r.binding.offset = F.b < 0 ? -q : q;
        r.value_squared = e.force_closure ? to_string(q2) : "0";
        r.value = e.force_closure ? q : 0.0;
    } else {
        r.binding.offset = to_double_scaled(F.b, ex) / un;
        r.value = e.force_closure ? r.binding.offset : 0.0;
        if (refine) refine_thin_binding(r, e, support);
    }
}

}  // namespace

template <class NT, class Support>
Epa<NT> run(const std::vector<std::vector<V6<NT>>>& sets, Support& support, int max_iter, bool collect_ties) {
    Epa<NT> e;
    e.hull.lazy = true;  // float: most facets made are never nearest nor tested
    if (start_hull(e.hull, support, sets) != Start::Ok) return e;
    expand(e, support, max_iter, collect_ties);
    return e;
}

template <class NT, class Support>
void fill_quality(QualityResult& r, Epa<NT>& e, Support& support, bool refine) {
    fill_result(r, e, support, refine);
}

template Epa<double> run(const std::vector<std::vector<V6<double>>>&, SupportFunction<double>&, int, bool);
template Epa<Exact> run(const std::vector<std::vector<V6<Exact>>>&, SupportFunction<Exact>&, int, bool);
template Epa<double> run(const std::vector<std::vector<V6<double>>>&, HandSupport<double>&, int, bool);
template Epa<Exact> run(const std::vector<std::vector<V6<Exact>>>&, HandSupport<Exact>&, int, bool);
template void fill_quality(QualityResult&, Epa<double>&, HandSupport<double>&, bool);
template void fill_quality(QualityResult&, Epa<Exact>&, HandSupport<Exact>&, bool);

}  // namespace tgq::detail

namespace tgq {

namespace {
detail::StageOptions stage_options(const QualityOptions& o) {
    detail::StageOptions s;
    s.simplify = o.simplify;
    s.conservative = o.conservative;
    return s;
}

template <class NT>
void summarize(QualityResult& r, const std::vector<detail::ContactSets<NT>>& sets) {
    r.contacts.clear();
    for (const auto& s : sets)
        r.contacts.push_back({static_cast<int>(s.fingertip.vertices.size()), static_cast<int>(s.object.vertices.size()),
                              static_cast<int>(s.wrenches.size())});
}

// Replaces a float result's value by a certificate's exact one; the
// binding facet's support is re-indexed into the exact sets.
void apply(QualityResult& r, const detail::Certificate& c, const std::vector<std::vector<int>>& to_exact) {
    r.force_closure = c.force_closure;
    r.value_squared = c.force_closure ? detail::to_string(c.quality_squared) : "0";
    r.value = c.force_closure ? detail::sqrt_correctly_rounded(c.quality_squared) : 0.0;
    r.binding.offset = c.force_closure ? r.value : std::min(r.binding.offset, 0.0);
    for (auto& parts : r.binding.support)
        for (std::size_t k = 0; k < parts.size(); ++k) parts[k] = to_exact[k][parts[k]];
    r.exact_route = "certificate";
}

std::vector<std::vector<int>> identity(const std::vector<std::vector<detail::V6<detail::Exact>>>& sets) {
    std::vector<std::vector<int>> id(sets.size());
    for (std::size_t c = 0; c < sets.size(); ++c)
        for (std::size_t k = 0; k < sets[c].size(); ++k) id[c].push_back(static_cast<int>(k));
    return id;
}

double wrench_scale(const std::vector<std::vector<detail::V6<double>>>& sets) {
    double s = 0;
    for (const auto& set : sets)
        for (const auto& w : set) s = std::max(s, detail::magnitude(w));
    return s > 0 ? s : 1.0;
}
}  // namespace

namespace {
QualityResult quality_at_unit_scale(const Grasp& grasp, const QualityOptions& options) {
    using namespace detail;
    if (options.ties && (options.arithmetic != Arithmetic::Float || options.certified))
        throw InvalidInput("ties", "float arithmetic without certified mode",
                           options.certified ? "certified mode" : "exact arithmetic");
    if (options.exact_search && (options.arithmetic != Arithmetic::Exact || options.certified))
        throw InvalidInput("exact_search", "exact arithmetic without certified mode",
                           options.certified ? "certified mode" : "float arithmetic");
    const bool minkowski = grasp.is_minkowski();
    if (options.route == Route::Sum && !minkowski)
        throw InvalidInput("route", "\"auto\" or \"lp\" for a grasp that is not a Minkowski sum of per-contact sets "
                                    "(several contacts on a finger, a contact off a fingertip, parents or shared tendons)",
                           "\"sum\"");
    if (options.route == Route::LP || !minkowski) return hand_quality(grasp, options);
    if (options.route == Route::Auto && grasp.format_version == 2) {
        // A /2 grasp of the sum's shape that the sum route cannot take (a
        // fingertip Jacobian of rank < 3 has no strong-sense force set) is
        // still the image of a polytope, which the LP route computes.
        QualityOptions sum = options;
        sum.route = Route::Sum;
        try {
            return quality_at_unit_scale(grasp, sum);
        } catch (const DegenerateInput&) {
            return hand_quality(grasp, options);
        }
    }
    QualityResult r;
    r.route = "sum";
    const bool exact = options.certified || options.arithmetic == Arithmetic::Exact;
    r.arithmetic = options.certified ? "certified" : (exact ? "exact" : "float");
    // The float path's run: the answer in float mode, the answer to check in
    // certified mode, one more candidate for a certificate in exact mode.
    std::vector<std::vector<V6<double>>> float_sets;
    std::optional<Epa<double>> float_run;
    QualityResult float_result = r;
    auto run_float = [&] {
        const auto sets = contact_sets<double>(grasp, stage_options(options));
        summarize(float_result, sets);
        float_sets = wrench_sets(sets);
        SupportFunction<double> support(float_sets);
        Epa<double> e = run(float_sets, support, options.max_iterations, options.ties);
        fill_result(float_result, e, support);
        float_run = std::move(e);
    };
    if (!exact) {
        run_float();
        return float_result;
    }
    if (options.certified) {
        try {
            run_float();
            r = float_result;
            r.float_value = r.value;
        } catch (const NumericalFailure&) {
            r.float_value = std::numeric_limits<double>::quiet_NaN();  // nothing to verify: corrected below
        }
    }
    const auto sets = contact_sets<Exact>(grasp, stage_options(options));
    const auto exact_sets = wrench_sets(sets);
    const auto id = identity(exact_sets);
    summarize(r, sets);

    // A certificate from the float path's own run (mapped onto the exact
    // sets) or from a float run over the exact sets rounded once (whose
    // support points index the exact sets directly). Near-degenerate sets
    // can defeat either; certified mode tries its own answer first.
    auto certify_float_path = [&]() -> bool {
        if (!float_run) {
            try {
                run_float();
            } catch (const NumericalFailure&) {
                return false;
            }
        }
        if (!float_run->has_binding) return false;
        const auto to_exact = match_wrenches(float_sets, exact_sets, kMatchRelTol * wrench_scale(float_sets));
        const Certificate c = certify(float_run->hull, float_run->binding, exact_sets, to_exact);
        if (!c.ok) return false;
        const double float_value = r.float_value;  // the only field r has that float_result lacks
        r = float_result;
        r.float_value = float_value;
        summarize(r, sets);
        apply(r, c, to_exact);
        return true;
    };
    auto certify_rounded = [&]() -> bool {
        std::vector<std::vector<V6<double>>> rounded(exact_sets.size());
        for (std::size_t c = 0; c < exact_sets.size(); ++c)
            for (const auto& w : exact_sets[c]) rounded[c].push_back(to_double(w));
        try {
            SupportFunction<double> support(rounded);
            Epa<double> e = run(rounded, support, options.max_iterations);
            if (!e.has_binding) return false;
            const Certificate c = certify(e.hull, e.binding, exact_sets, id);
            if (!c.ok) return false;
            fill_result(r, e, support, false);
            apply(r, c, id);
            return true;
        } catch (const NumericalFailure&) {
            return false;  // the float iteration gave up on these sets
        }
    };
    if (options.certified) {
        if (certify_float_path()) {
            r.certificate = "verified";
            return r;
        }
        r.certificate = "corrected";
        if (certify_rounded()) return r;
    } else if (!options.exact_search) {
        if (certify_rounded() || certify_float_path()) return r;
    }

    // The expanding iteration itself in rationals.
    SupportFunction<Exact> support(exact_sets);
    Epa<Exact> e = run(exact_sets, support, options.max_iterations);
    r.value = 0;  // a float run's answer must not survive a flat or empty exact set
    r.value_squared = "0";
    r.has_binding = false;
    r.binding = BindingFacet{};
    fill_result(r, e, support);
    r.exact_route = "search";
    return r;
}

// "p/q" times 2^e, exactly.
std::string times_power_of_two(const std::string& pq, long e) {
    detail::Exact q(pq);
    mpq_ptr m = q.mpq();
    if (e >= 0) mpq_mul_2exp(m, m, static_cast<mp_bitcnt_t>(e));
    else mpq_div_2exp(m, m, static_cast<mp_bitcnt_t>(-e));
    return detail::to_string(q);
}
}  // namespace

// Every arithmetic runs on the tensions normalised by 2^-k (unit_scale.hpp)
// and the answer is scaled back: the float 6-D stage cannot form its facet
// normals at forces of 1e+-100, and for the exact path the scaling is exact
// anyway (q^2 scales by exactly 4^k) while its float helpers then work too.
QualityResult quality(const Grasp& grasp, const QualityOptions& options) {
    // A Grasp built field by field in C++ (or changed after construction)
    // has not met validate(); its size limits are what keeps this bounded.
    validate(grasp);
    const int k = detail::tension_exponent(grasp);
    if (k == 0) return quality_at_unit_scale(grasp, options);
    QualityResult r = quality_at_unit_scale(detail::scale_tensions(grasp, -k), options);
    r.value = std::ldexp(r.value, k);
    r.float_value = std::ldexp(r.float_value, k);  // NaN stays NaN
    r.binding.offset = std::ldexp(r.binding.offset, k);
    for (auto& t : r.ties) t.offset = std::ldexp(t.offset, k);  // normals are unit, supports indices
    if (!r.value_squared.empty() && r.value_squared != "0" && r.value_squared != "inf") {
        r.value_squared = times_power_of_two(r.value_squared, 2L * k);
        // Correctly rounded from the scaled rational itself, so a result
        // that lands among the subnormals is still rounded once.
        r.value = detail::sqrt_correctly_rounded(detail::Exact(r.value_squared));
    }
    return r;
}

}  // namespace tgq
