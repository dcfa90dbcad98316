#include "tgq/grasp_wrench_set.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>

#include <gmp.h>

#include "geometry/certificate.hpp"
#include "geometry/enumeration_certificate.hpp"
#include "geometry/facet_distance.hpp"
#include "geometry/hull6.hpp"
#include "stages/stages.hpp"
#include "stages/unit_scale.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {
namespace {

// The enumerated boundary complex: Hull6's simplices, grouped into
// candidate facets (each group's seed first), with each simplex's
// determinant over the interior point.
template <class NT>
struct Enumerated {
    bool full = false;  ///< false: K is flat or empty
    Hull6<NT> hull;
    std::vector<std::vector<int>> groups;
    std::vector<NT> dets;
};

template <class NT>
Enumerated<NT> build(const std::vector<std::vector<V6<NT>>>& sets) {
    Enumerated<NT> e;
    SupportFunction<NT> support(sets);
    Hull6<NT>& hull = e.hull;
    if (start_hull(hull, support, sets) != Start::Ok) return e;
    e.full = true;
    std::deque<std::pair<int, unsigned>> todo;
    for (std::size_t f = 0; f < hull.facets.size(); ++f) todo.emplace_back(static_cast<int>(f), hull.facets[f].gen);
    while (!todo.empty()) {
        const auto [id, gen] = todo.front();
        todo.pop_front();
        auto& F = hull.facets[id];
        if (!F.alive || F.gen != gen || F.verified) continue;
        SupportPoint<NT> sp = support(F.u);
        if (hull.supports(id, sp, "grasp wrench set")) {
            F.verified = true;
            continue;
        }
        for (int nf : hull.insert(hull.add_point(std::move(sp)), id)) todo.emplace_back(nf, hull.facets[nf].gen);
    }
    // Merge the boundary simplices into true facets by region growing from
    // the best-shaped simplex still unassigned: a neighbour joins when all
    // six of its vertices lie on the seed's plane. On the float path a thin
    // simplex (six points nearly in a 4-flat, common on these degenerate
    // sets) has a normal that can tilt far off its facet; pairwise tests
    // between neighbours then merge two true facets or split one, and a thin
    // seed would report a wrong normal. Shape = |det| / (height * edge^5),
    // the simplex's 5-volume against its longest edge.
    const int nf = static_cast<int>(hull.facets.size());
    std::vector<NT>& dets = e.dets;
    dets.assign(nf, NT(0));
    std::vector<double> shape(nf, -1);
    std::vector<int> order;
    for (int f = 0; f < nf; ++f) {
        const auto& F = hull.facets[f];
        if (!F.alive) continue;
        std::array<V6<NT>, 6> rows;
        for (int k = 0; k < 6; ++k) rows[k] = sub(hull.points[F.v[k]].p, hull.interior);
        dets[f] = det6(rows);
        if constexpr (!Num<NT>::exact) {
            double edge = 0;
            for (int i = 0; i < 6; ++i)
                for (int j = i + 1; j < 6; ++j) {
                    const auto d = sub(hull.points[F.v[i]].p, hull.points[F.v[j]].p);
                    edge = std::max(edge, std::sqrt(dot(d, d)));
                }
            const double height = (F.b - dot(F.u, hull.interior)) / std::sqrt(dot(F.u, F.u));
            shape[f] = edge > 0 && height > 0 ? std::fabs(dets[f]) / (height * std::pow(edge, 5)) : 0.0;
        }
        order.push_back(f);
    }
    // Exact planes are exact: any seed will do, so keep the index order.
    if constexpr (!Num<NT>::exact)
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return shape[a] > shape[b]; });
    std::vector<int> group_of(nf, -1);
    std::vector<std::vector<int>> group_members;
    std::vector<int> seeds;
    for (int seed : order) {
        if (group_of[seed] >= 0) continue;
        const int id = static_cast<int>(seeds.size());
        seeds.push_back(seed);
        group_members.emplace_back();
        std::vector<int> stack{seed};
        group_of[seed] = id;
        while (!stack.empty()) {
            const int f = stack.back();
            stack.pop_back();
            group_members[id].push_back(f);
            for (int g : hull.facets[f].nb) {
                if (group_of[g] >= 0) continue;
                bool on = true;
                for (int v : hull.facets[g].v) on = on && hull.side(seed, hull.points[v].p) == 0;
                if (!on) continue;
                group_of[g] = id;
                stack.push_back(g);
            }
        }
    }
    hull.require_beneath(seeds, "grasp wrench set");  // the facets reported below
    e.groups = std::move(group_members);
    return e;
}

template <class NT>
GraspWrenchSet report(const Enumerated<NT>& e) {
    GraspWrenchSet out;
    if (!e.full) return out;
    out.dimension = 6;
    const Hull6<NT>& hull = e.hull;
    const int nf = static_cast<int>(hull.facets.size());
    const auto& dets = e.dets;
    out.vertices.resize(hull.points.size(), 6);
    for (std::size_t i = 0; i < hull.points.size(); ++i) {
        const auto p = to_double(hull.points[i].p);
        for (int j = 0; j < 6; ++j) out.vertices(i, j) = p[j];
    }
    out.normals.resize(e.groups.size(), 6);
    out.offsets.resize(e.groups.size());
    NT min_key(0);
    bool first = true, closure = true;
    int row = 0;
    for (std::size_t gi = 0; gi < e.groups.size(); ++gi) {
        const auto& members = e.groups[gi];
        const auto& F = hull.facets[members[0]];
        const auto u = to_double(F.u);
        double un = 0;
        for (double x : u) un += x * x;
        un = std::sqrt(un);
        for (int j = 0; j < 6; ++j) out.normals(row, j) = u[j] / un;
        const FacetDistance<NT> fd = facet_distance(F.u, F.b, hull.scale);
        const NT& key = fd.key;
        if constexpr (Num<NT>::exact) {
            const double q = sqrt_correctly_rounded(F.b < 0 ? NT(-key) : key);
            out.offsets(row) = F.b < 0 ? -q : q;
        } else {
            out.offsets(row) = key;
        }
        if (!fd.inside) closure = false;
        if (first || key < min_key) { min_key = key; first = false; }
        std::vector<int> vs;
        for (int f : members)
            for (int v : hull.facets[f].v) vs.push_back(v);
        std::sort(vs.begin(), vs.end());
        vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
        out.facet_vertices.push_back(vs);
        ++row;
    }
    // Volume: cones from the interior point over the boundary simplices,
    // each signed by its orientation in the complex. Where rounding has
    // folded the complex (a sliver flipped over its neighbours), the fold's
    // cones cancel instead of counting twice as a sum of |det| would.
    NT vol(0);
    for (int f = 0; f < nf; ++f) {
        if (!hull.facets[f].alive) continue;
        ++out.simplices;
        vol += hull.facets[f].orient > 0 ? dets[f] : NT(-dets[f]);
    }
    if (vol < NT(0)) vol = -vol;
    vol = vol / NT(720);
    out.force_closure = closure;
    if constexpr (Num<NT>::exact) {
        out.volume = to_double_correctly_rounded(vol);
        out.volume_exact = to_string(vol);
        out.quality = closure ? sqrt_correctly_rounded(min_key) : 0.0;
        out.quality_squared_exact = closure ? to_string(min_key) : "0";
    } else {
        out.volume = vol;
        out.quality = closure ? min_key : 0.0;
    }
    return out;
}

template <class NT>
std::vector<std::vector<V6<NT>>> wrench_sets_of(const Grasp& grasp) {
    std::vector<std::vector<V6<NT>>> w;
    for (const auto& s : contact_sets<NT>(grasp)) w.push_back(s.wrenches);
    return w;
}

// A unit vector along an exact (integral, possibly multi-thousand-bit) normal.
V6<double> unit_of(const V6<Exact>& u) {
    long bits = 0;
    for (const auto& x : u) bits = std::max<long>(bits, static_cast<long>(x.numerator().bit_size()));
    V6<double> d;
    double n = 0;
    for (int j = 0; j < 6; ++j) {
        Exact y;
        mpq_set(y.mpq(), u[j].mpq());
        if (bits > 64) mpq_div_2exp(y.mpq(), y.mpq(), static_cast<unsigned long>(bits - 64));
        d[j] = CGAL::to_double(y);
        n += d[j] * d[j];
    }
    n = std::sqrt(n);
    for (double& x : d) x /= n;
    return d;
}

// The result read off a certificate: everything from its exact planes,
// points and volume.
GraspWrenchSet from_certificate(const EnumerationCertificate& c, int simplices) {
    GraspWrenchSet out;
    out.dimension = 6;
    out.simplices = simplices;
    std::vector<int> row_of;
    out.vertices.resize(c.points.size(), 6);
    for (std::size_t i = 0; i < c.points.size(); ++i) {
        if (static_cast<int>(row_of.size()) <= c.points[i]) row_of.resize(c.points[i] + 1, -1);
        row_of[c.points[i]] = static_cast<int>(i);
        for (int j = 0; j < 6; ++j) out.vertices(i, j) = to_double_correctly_rounded(c.exact_points[i][j]);
    }
    out.normals.resize(c.facets.size(), 6);
    out.offsets.resize(c.facets.size());
    for (std::size_t f = 0; f < c.facets.size(); ++f) {
        const auto& F = c.facets[f];
        const auto u = unit_of(F.u);
        for (int j = 0; j < 6; ++j) out.normals(f, j) = u[j];
        const double q = sqrt_correctly_rounded(F.b * F.b / dot(F.u, F.u));
        out.offsets(f) = CGAL::sign(F.b) < 0 ? -q : q;
        std::vector<int> vs;
        for (int v : F.points) vs.push_back(row_of[v]);
        out.facet_vertices.push_back(std::move(vs));
    }
    out.force_closure = c.force_closure;
    out.volume = to_double_correctly_rounded(c.volume);
    out.volume_exact = to_string(c.volume);
    out.quality = c.force_closure ? sqrt_correctly_rounded(c.quality_squared) : 0.0;
    out.quality_squared_exact = c.force_closure ? to_string(c.quality_squared) : "0";
    return out;
}

int alive_count(const Hull6<double>& h) {
    int n = 0;
    for (const auto& f : h.facets) n += f.alive;
    return n;
}

// Certified mode: the float enumeration, then its proof on the exact sets
// (enumeration_certificate.hpp). When that fails, a float enumeration of
// the exact sets rounded once (its points index the exact sets directly)
// is proved instead, and when that fails too the enumeration runs in
// rationals.
GraspWrenchSet certified(const Grasp& grasp) {
    const auto float_sets = wrench_sets_of<double>(grasp);
    const auto exact_sets = wrench_sets_of<Exact>(grasp);
    double float_volume = std::numeric_limits<double>::quiet_NaN();
    auto attempt = [&](const std::vector<std::vector<V6<double>>>& sets, const std::vector<std::vector<int>>& to_exact,
                       bool own, GraspWrenchSet& out) {
        std::optional<Enumerated<double>> e;
        try {
            e = build(sets);
        } catch (const NumericalFailure&) {
            return false;
        }
        if (own) float_volume = report(*e).volume;
        if (!e->full) return false;  // flat or empty: decided exactly below
        const EnumerationCertificate c = certify_enumeration(e->hull, e->groups, exact_sets, to_exact);
        if (!c.ok) return false;
        out = from_certificate(c, alive_count(e->hull));
        return true;
    };
    GraspWrenchSet out;
    double scale = 0;
    for (const auto& s : float_sets)
        for (const auto& w : s) scale = std::max(scale, magnitude(w));
    if (attempt(float_sets, match_wrenches(float_sets, exact_sets, kMatchRelTol * (scale > 0 ? scale : 1.0)), true, out)) {
        out.certificate = "verified";
    } else {
        std::vector<std::vector<V6<double>>> rounded(exact_sets.size());
        std::vector<std::vector<int>> id(exact_sets.size());
        for (std::size_t c = 0; c < exact_sets.size(); ++c)
            for (const auto& w : exact_sets[c]) {
                id[c].push_back(static_cast<int>(rounded[c].size()));
                rounded[c].push_back(to_double(w));
            }
        if (!attempt(rounded, id, false, out)) {
            const Enumerated<Exact> e = build(exact_sets);
            out = report(e);
            if (!e.full) {  // flat or empty, decided exactly: no interior, no volume
                out.volume_exact = "0";
                out.quality_squared_exact = "0";
            }
            // A flat or empty set, decided exactly, confirms a float run that found it so.
            const bool agrees = !e.full && std::isfinite(float_volume) && float_volume == 0;
            out.certificate = agrees ? "verified" : "corrected";
        } else {
            out.certificate = "corrected";
        }
    }
    out.float_volume = float_volume;
    return out;
}

GraspWrenchSet at_unit_scale(const Grasp& grasp, Arithmetic arithmetic, bool certified_mode) {
    GraspWrenchSet out;
    if (certified_mode) out = certified(grasp);
    else if (arithmetic == Arithmetic::Exact) out = report(build(wrench_sets_of<Exact>(grasp)));
    else out = report(build(wrench_sets_of<double>(grasp)));
    out.arithmetic = certified_mode ? "certified" : (arithmetic == Arithmetic::Exact ? "exact" : "float");
    return out;
}

// "p/q" times 2^e, exactly.
std::string times_power_of_two(const std::string& pq, long e) {
    Exact q(pq);
    mpq_ptr m = q.mpq();
    if (e >= 0) mpq_mul_2exp(m, m, static_cast<mp_bitcnt_t>(e));
    else mpq_div_2exp(m, m, static_cast<mp_bitcnt_t>(-e));
    return to_string(q);
}

}  // namespace
}  // namespace tgq::detail

namespace tgq {

// As quality(): every arithmetic runs on the tensions normalised by 2^-k
// (unit_scale.hpp) and the answer is scaled back, points, offsets and the
// quality by 2^k and the volume by 2^6k (exactly, as rationals too). At
// tensions x 1e80 the float hull's normals (degree 5 in the forces)
// overflowed and the enumeration gave up or folded.
GraspWrenchSet grasp_wrench_set(const Grasp& grasp, Arithmetic arithmetic, bool certified) {
    validate(grasp);
    const int k = detail::tension_exponent(grasp);
    if (k == 0) return detail::at_unit_scale(grasp, arithmetic, certified);
    GraspWrenchSet r = detail::at_unit_scale(detail::scale_tensions(grasp, -k), arithmetic, certified);
    const double unit_volume = r.volume;
    r.vertices = r.vertices.unaryExpr([k](double x) { return std::ldexp(x, k); });
    r.offsets = r.offsets.unaryExpr([k](double x) { return std::ldexp(x, k); });
    r.quality = std::ldexp(r.quality, k);
    r.volume = std::ldexp(r.volume, 6 * k);
    r.float_volume = std::ldexp(r.float_volume, 6 * k);  // NaN stays NaN
    if (!r.volume_exact.empty()) {
        r.volume_exact = detail::times_power_of_two(r.volume_exact, 6L * k);
        r.volume = detail::to_double_correctly_rounded(detail::Exact(r.volume_exact));
    } else if (unit_volume > 0 && !(std::isnormal(r.volume))) {
        // A float volume of 1e+-600 has no double; 0 or inf would be a wrong number.
        throw NumericalFailure("grasp wrench set: the volume (" + std::to_string(6 * k) +
                               " binary orders from the unit scale) is outside the double range; use exact arithmetic");
    }
    if (!r.quality_squared_exact.empty() && r.quality_squared_exact != "0") {
        r.quality_squared_exact = detail::times_power_of_two(r.quality_squared_exact, 2L * k);
        r.quality = detail::sqrt_correctly_rounded(detail::Exact(r.quality_squared_exact));
    }
    return r;
}

}  // namespace tgq
