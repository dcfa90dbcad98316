#include "tgq/grasp_wrench_set.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include "geometry/hull6.hpp"
#include "stages/stages.hpp"
#include "tgq/errors.hpp"

namespace tgq::detail {
namespace {

template <class NT>
NT det6(const std::array<V6<NT>, 6>& rows) {
    if constexpr (Num<NT>::exact) {
        // Fraction-free: rational elimination was the largest cost of the
        // exact enumeration (one determinant per boundary simplex).
        std::array<std::array<CGAL::Gmpz, 6>, 6> m;
        CGAL::Gmpz scale(1), l;
        for (int i = 0; i < 6; ++i) {
            m[i] = integral_row(rows[i], l);
            scale *= l;
        }
        return Exact(bareiss_det(m)) / Exact(scale);
    } else {
        Matrix<NT> m(6, 6);
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) m(i, j) = rows[i][j];
        // Gaussian elimination with the same pivoting rule as the solvers.
        NT det(1);
        for (int c = 0; c < 6; ++c) {
            int best = -1;
            double mag = 0;
            for (int i = c; i < 6; ++i)
                if (m(i, c) != NT(0) && (best < 0 || Num<NT>::magnitude(m(i, c)) > mag)) { best = i; mag = Num<NT>::magnitude(m(i, c)); }
            if (best < 0) return NT(0);
            if (best != c) { for (int j = 0; j < 6; ++j) std::swap(m(c, j), m(best, j)); det = -det; }
            det *= m(c, c);
            for (int i = c + 1; i < 6; ++i) {
                if (m(i, c) == NT(0)) continue;
                const NT f = m(i, c) / m(c, c);
                for (int j = c; j < 6; ++j) m(i, j) -= f * m(c, j);
            }
        }
        return det;
    }
}

template <class NT>
GraspWrenchSet enumerate(const std::vector<std::vector<V6<NT>>>& sets) {
    GraspWrenchSet out;
    SupportFunction<NT> support(sets);
    Hull6<NT> hull;
    if (start_hull(hull, support, sets) != Start::Ok) return out;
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
    out.dimension = 6;
    // Merge the boundary simplices into true facets by region growing from
    // the best-shaped simplex still unassigned: a neighbour joins when all
    // six of its vertices lie on the seed's plane. On the float path a thin
    // simplex (six points nearly in a 4-flat, common on these degenerate
    // sets) has a normal that can tilt far off its facet; pairwise tests
    // between neighbours then merge two true facets or split one, and a thin
    // seed would report a wrong normal. Shape = |det| / (height * edge^5),
    // the simplex's 5-volume against its longest edge.
    const int nf = static_cast<int>(hull.facets.size());
    std::vector<NT> dets(nf, NT(0));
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
    out.vertices.resize(hull.points.size(), 6);
    for (std::size_t i = 0; i < hull.points.size(); ++i) {
        const auto p = to_double(hull.points[i].p);
        for (int j = 0; j < 6; ++j) out.vertices(i, j) = p[j];
    }
    out.normals.resize(seeds.size(), 6);
    out.offsets.resize(seeds.size());
    NT min_key(0);
    bool first = true, closure = true;
    int row = 0;
    for (std::size_t gi = 0; gi < seeds.size(); ++gi) {
        const auto& members = group_members[gi];
        const auto& F = hull.facets[seeds[gi]];
        const auto u = to_double(F.u);
        double un = 0;
        for (double x : u) un += x * x;
        un = std::sqrt(un);
        for (int j = 0; j < 6; ++j) out.normals(row, j) = u[j] / un;
        NT key;
        if constexpr (Num<NT>::exact) {
            key = (F.b < 0 ? NT(-1) : NT(1)) * F.b * F.b / dot(F.u, F.u);
            const double q = sqrt_correctly_rounded(F.b < 0 ? NT(-key) : key);
            out.offsets(row) = F.b < 0 ? -q : q;
        } else {
            key = F.b / un;
            out.offsets(row) = key;
        }
        if (Num<NT>::sign_within(F.b, un * hull.scale * Hull6<NT>::tol()) <= 0) closure = false;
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
GraspWrenchSet run(const Grasp& grasp) {
    std::vector<std::vector<V6<NT>>> w;
    for (const auto& s : contact_sets<NT>(grasp)) w.push_back(s.wrenches);
    return enumerate(w);
}

}  // namespace
}  // namespace tgq::detail

namespace tgq {

GraspWrenchSet grasp_wrench_set(const Grasp& grasp, Arithmetic arithmetic) {
    if (arithmetic == Arithmetic::Exact) return detail::run<detail::Exact>(grasp);
    return detail::run<double>(grasp);
}

}  // namespace tgq
