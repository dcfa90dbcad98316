#include "tgq/quality.hpp"

#include <queue>

#include "hull6.hpp"
#include "stages.hpp"

namespace tgq::detail {
namespace {

template <class NT>
struct Epa {
    bool force_closure = false;
    bool has_binding = false;
    int binding = -1;
    int iterations = 0;
    Hull6<NT> hull;
};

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
template <class NT>
void expand(Epa<NT>& e, SupportFunction<NT>& support, const std::vector<V6<double>>& seeds, int max_iter) {
    auto& hull = e.hull;
    // Seeding: support points along given directions (certified mode hands
    // in the float polytope's facet normals) enlarge Q before the loop.
    for (const auto& sd : seeds) {
        V6<NT> u;
        for (int j = 0; j < 6; ++j) u[j] = Num<NT>::from(sd[j]);
        SupportPoint<NT> sp = support(u);
        for (std::size_t f = 0; f < hull.facets.size(); ++f) {
            if (hull.holds(sp)) break;
            if (!hull.facets[f].alive || hull.side(static_cast<int>(f), sp.p) <= 0) continue;
            hull.insert(hull.add_point(std::move(sp)), static_cast<int>(f));
            break;
        }
    }
    std::priority_queue<Entry<NT>> queue;
    for (std::size_t f = 0; f < hull.facets.size(); ++f)
        if (hull.facets[f].alive) queue.push({key_of<NT>(hull.facets[f]), static_cast<int>(f), hull.facets[f].gen});
    while (!queue.empty()) {
        const Entry<NT> top = queue.top();
        queue.pop();
        const auto& F = hull.facets[top.id];
        if (!F.alive || F.gen != top.gen) continue;
        SupportPoint<NT> sp = support(F.u);
        if (hull.side(top.id, sp.p) <= 0 || hull.holds(sp)) {
            e.has_binding = true;
            e.binding = top.id;
            e.force_closure = Num<NT>::sign_within(F.b, std::sqrt(Num<NT>::magnitude(dot(F.u, F.u))) * hull.scale * Hull6<NT>::tol()) > 0;
            return;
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

template <class NT>
void fill_result(QualityResult& r, Epa<NT>& e, const SupportFunction<NT>& support) {
    r.force_closure = e.force_closure;
    r.iterations += e.iterations;
    r.support_queries += static_cast<int>(support.queries());
    r.hull_vertices = static_cast<int>(e.hull.points.size());
    if (!e.has_binding) return;
    const auto& F = e.hull.facets[e.binding];
    r.has_binding = true;
    const auto u = to_double(F.u);
    double un = 0;
    for (double x : u) un += x * x;
    un = std::sqrt(un);
    for (int j = 0; j < 6; ++j) r.binding.normal(j) = u[j] / un;
    r.binding.support.clear();
    for (int id : F.v) r.binding.support.push_back(e.hull.points[id].parts);
    if constexpr (Num<NT>::exact) {
        const NT q2 = F.b * F.b / dot(F.u, F.u);
        const double q = sqrt_correctly_rounded(q2);
        r.binding.offset = F.b < 0 ? -q : q;
        r.value_squared = e.force_closure ? to_string(q2) : "0";
        r.value = e.force_closure ? q : 0.0;
    } else {
        r.binding.offset = F.b / un;
        r.value = e.force_closure ? F.b / un : 0.0;
    }
}

template <class NT>
Epa<NT> run(const std::vector<std::vector<V6<NT>>>& sets, SupportFunction<NT>& support,
            const std::vector<V6<double>>& seeds, int max_iter) {
    Epa<NT> e;
    if (start_hull(e.hull, support, sets) != Start::Ok) return e;
    expand(e, support, seeds, max_iter);
    return e;
}

}  // namespace
}  // namespace tgq::detail

namespace tgq {

namespace {
detail::StageOptions stage_options(const QualityOptions& o) {
    detail::StageOptions s;
    s.simplify = o.simplify;
    s.conservative = o.conservative;
    return s;
}
}  // namespace

QualityResult quality(const Grasp& grasp, const QualityOptions& options) {
    using namespace detail;
    QualityResult r;
    const bool exact = options.certified || options.arithmetic == Arithmetic::Exact;
    r.arithmetic = options.certified ? "certified" : (exact ? "exact" : "float");
    std::vector<V6<double>> seeds;
    if (!exact || options.certified) {
        const auto sets = contact_sets<double>(grasp, stage_options(options));
        for (const auto& s : sets)
            r.contacts.push_back({static_cast<int>(s.fingertip.vertices.size()), static_cast<int>(s.object.vertices.size()),
                                  static_cast<int>(s.wrenches.size())});
        const auto w = wrench_sets(sets);
        SupportFunction<double> support(w);
        Epa<double> e = run(w, support, {}, options.max_iterations);
        fill_result(r, e, support);
        if (!options.certified) return r;
        r.float_value = r.value;
        for (const auto& f : e.hull.facets)
            if (f.alive) seeds.push_back(f.u);
        r.iterations = 0;
    }
    const auto sets = contact_sets<Exact>(grasp, stage_options(options));
    r.contacts.clear();
    for (const auto& s : sets)
        r.contacts.push_back({static_cast<int>(s.fingertip.vertices.size()), static_cast<int>(s.object.vertices.size()),
                              static_cast<int>(s.wrenches.size())});
    const auto w = wrench_sets(sets);
    SupportFunction<Exact> support(w);
    Epa<Exact> e = run(w, support, seeds, options.max_iterations);
    fill_result(r, e, support);
    if (options.certified) r.certificate = e.iterations == 0 ? "verified" : "corrected";
    return r;
}

}  // namespace tgq
