#include "geometry/enumeration_certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "geometry/certificate.hpp"
#include "geometry/exact_plane.hpp"
#include "geometry/facet_distance.hpp"
#include "geometry/linalg.hpp"

namespace tgq::detail {
namespace {

// A facet plane of the proof: the simplex whose points define it, and the
// boundary simplices assigned to it.
struct FacetPlane {
    ExactPlane plane;
    int seed = -1;
    std::vector<int> simplices;
};

class Prover {
public:
    Prover(const Hull6<double>& hull, const std::vector<std::vector<V6<Exact>>>& sets,
           const std::vector<std::vector<int>>& to_exact)
        : hull_(hull), sets_(sets), to_exact_(to_exact), nc_(sets.size()), np_(hull.points.size()) {}

    EnumerationCertificate run(const std::vector<std::vector<int>>& groups);

private:
    bool fail(const char* why) {
        cert_.ok = false;
        cert_.failure = why;
        return false;
    }
    bool map_points();
    bool assign_planes(const std::vector<std::vector<int>>& groups);
    int side(ExactPlane& P, int v);
    bool cycle();
    bool winding();
    void volume();

    const V6<Exact>& point(int v) { return exact_[v]; }

    const Hull6<double>& hull_;
    const std::vector<std::vector<V6<Exact>>>& sets_;
    const std::vector<std::vector<int>>& to_exact_;
    std::size_t nc_, np_;
    EnumerationCertificate cert_;
    std::vector<int> alive_;
    std::vector<std::vector<int>> idx_;  // per point: exact wrench index per contact
    std::vector<V6<Exact>> exact_;       // per point (used ones only)
    std::vector<Box6> pi_;               // per point, as intervals
    std::vector<std::vector<Box6>> wi_;  // exact sets as intervals
    std::vector<FacetPlane> planes_;
    std::vector<int> plane_of_;          // per simplex id
};

bool Prover::map_points() {
    if (const char* why = exact_support_indices(hull_, sets_, to_exact_, alive_, idx_)) return fail(why);
    if (alive_.empty()) return fail("no boundary simplices");
    wi_ = boxes_of(sets_);
    pi_ = point_boxes(idx_, wi_);
    exact_.resize(np_);
    for (std::size_t v = 0; v < np_; ++v) {
        if (idx_[v].empty()) continue;
        cert_.points.push_back(static_cast<int>(v));
        V6<Exact> s = sets_[0][idx_[v][0]];
        for (std::size_t c = 1; c < nc_; ++c) s = add(s, sets_[c][idx_[v][c]]);
        exact_[v] = std::move(s);
    }
    return true;
}

int Prover::side(ExactPlane& P, int v) {
    return P.side(v, pi_[v], [&]() -> const V6<Exact>& { return point(v); }, cert_.exact_tests);
}

bool Prover::assign_planes(const std::vector<std::vector<int>>& groups) {
    plane_of_.assign(hull_.facets.size(), -1);
    // A new plane through simplex f, oriented as f's float normal, or the
    // existing plane equal to it; -1 when f's exact points are affinely
    // dependent.
    auto plane_through = [&](int f) -> int {
        const auto& F = hull_.facets[f];
        V6<Exact> u;
        try {
            u = exact_normal({&point(F.v[0]), &point(F.v[1]), &point(F.v[2]), &point(F.v[3]), &point(F.v[4]), &point(F.v[5])});
        } catch (const NumericalFailure&) {
            return -1;
        }
        Exact b = dot(u, point(F.v[0]));
        ExactPlane P(std::move(u), std::move(b), np_);
        double along = 0;
        for (int j = 0; j < 6; ++j) along += P.dir[j] * F.u[j];
        if (along < 0) P.flip();
        for (std::size_t k = 0; k < planes_.size(); ++k) {
            const ExactPlane& Q = planes_[k].plane;
            double c = 0;
            for (int j = 0; j < 6; ++j) c += Q.dir[j] * P.dir[j];
            // (the cosine only skips most exact comparisons; equality is exact)
            if (c > 1 - 1e-6 && Q.u == P.u && Q.b == P.b) return static_cast<int>(k);
        }
        planes_.push_back({std::move(P), f, {}});
        return static_cast<int>(planes_.size()) - 1;
    };
    auto on = [&](int p, int f) {
        for (int v : hull_.facets[f].v)
            if (side(planes_[p].plane, v) != 0) return false;
        return true;
    };
    std::vector<int> loose;
    for (const auto& g : groups) {
        if (g.empty()) continue;
        const int p = plane_through(g[0]);
        if (p < 0) return fail("a candidate facet's seed simplex is degenerate in exact arithmetic");
        for (int f : g) {
            if (on(p, f)) plane_of_[f] = p;
            else loose.push_back(f);
        }
    }
    // Simplices off their group's plane (float merged two nearly coplanar
    // facets): their own plane, or any plane found that holds them.
    for (int f : loose) {
        int p = plane_through(f);
        if (p >= 0 && !on(p, f)) p = -1;  // cannot happen: the plane is through its points
        if (p < 0)
            for (std::size_t k = 0; k < planes_.size() && p < 0; ++k)
                if (on(static_cast<int>(k), f)) p = static_cast<int>(k);
        if (p < 0) return fail("a degenerate boundary simplex lies on no facet plane");
        plane_of_[f] = p;
    }
    for (int f : alive_) {
        if (plane_of_[f] < 0) return fail("a boundary simplex belongs to no candidate facet");
        planes_[plane_of_[f]].simplices.push_back(f);
    }
    for (const auto& P : planes_)
        if (!supports_k(P.plane, idx_[hull_.facets[P.seed].v[0]], sets_, wi_, cert_.exact_tests))
            return fail("a facet plane does not support the grasp wrench set");
    return true;
}

bool Prover::cycle() {
    std::vector<const std::array<int, 6>*> simplices;
    std::vector<int> signs;
    for (int f : alive_) {
        simplices.push_back(&hull_.facets[f].v);
        signs.push_back(hull_.facets[f].orient);
    }
    return ridges_cancel(simplices, signs) || fail("the boundary simplices do not close up");
}

bool Prover::winding() {
    // The facet with the fewest simplices: fewest containment tests.
    int best = -1;
    for (std::size_t k = 0; k < planes_.size(); ++k)
        if (best < 0 || planes_[k].simplices.size() < planes_[best].simplices.size()) best = static_cast<int>(k);
    FacetPlane& P = planes_[best];
    const auto& S = hull_.facets[P.seed].v;
    int q = -1;
    for (int v : cert_.points)
        if (side(P.plane, v) < 0) { q = v; break; }
    if (q < 0) return fail("every point lies on one facet plane");
    V6<Exact> y = point(S[0]);
    for (int k = 1; k < 6; ++k) y = add(y, point(S[k]));
    V6<Exact> c = add(y, point(q));
    y = scale_v(y, Exact(1, 6));
    c = scale_v(c, Exact(1, 7));  // interior: the centroid of 7 affinely independent points of K
    const auto yd = to_double(y);
    double scale = 0;
    for (int v : cert_.points) scale = std::max(scale, magnitude(to_double(point(v))));
    // to_double rounds each coordinate to within 2^-53 of itself, so the box
    // test errs by at most 2^-52 scale: 1e-12 is 4500 times that.
    const double margin = 1e-12 * scale;
    int w = 0;
    for (int f : P.simplices) {
        const auto& v = hull_.facets[f].v;
        bool outside = false;
        for (int j = 0; j < 6 && !outside; ++j) {
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            for (int k = 0; k < 6; ++k) {
                const double x = CGAL::to_double(point(v[k])[j]);
                lo = std::min(lo, x);
                hi = std::max(hi, x);
            }
            outside = yd[j] < lo - margin || yd[j] > hi + margin;
        }
        if (outside) continue;
        ++cert_.exact_tests;
        Matrix<Exact> m(6, 6);
        std::array<V6<Exact>, 6> rows;
        for (int k = 0; k < 6; ++k) {
            rows[k] = sub(point(v[k]), c);
            for (int j = 0; j < 6; ++j) m(j, k) = rows[k][j];
        }
        const Exact det = det6(rows);
        if (CGAL::sign(det) == 0) return fail("a boundary simplex near the winding ray is degenerate");
        const V6<Exact> rhs = sub(y, c);
        std::vector<Exact> lambda(rhs.begin(), rhs.end());
        if (!solve(m, lambda)) return fail("a boundary simplex near the winding ray is degenerate");
        bool neg = false, zero = false;
        for (const auto& l : lambda) {
            neg = neg || CGAL::sign(l) < 0;
            zero = zero || CGAL::sign(l) == 0;
        }
        if (neg) continue;
        if (zero) return fail("the winding ray meets a ridge");
        w += hull_.facets[f].orient * CGAL::sign(det);
    }
    cert_.winding = w;
    if (w == 0) return fail("the boundary simplices do not wind around the interior");
    return true;
}

void Prover::volume() {
    Exact sum(0);
    for (int f : alive_) {
        const auto& v = hull_.facets[f].v;
        std::array<V6<Exact>, 6> rows;
        for (int k = 0; k < 6; ++k) rows[k] = point(v[k]);
        const Exact d = det6(rows);
        if (hull_.facets[f].orient > 0) sum += d;
        else sum -= d;
    }
    cert_.volume = sum / Exact(720 * cert_.winding);
}

EnumerationCertificate Prover::run(const std::vector<std::vector<int>>& groups) {
    if (!map_points() || !assign_planes(groups) || !cycle() || !winding()) return cert_;
    volume();
    if (CGAL::sign(cert_.volume) <= 0) {
        fail("the certified volume is not positive");
        return cert_;
    }
    bool closure = true, first = true;
    Exact q2(0);
    for (std::size_t k = 0; k < planes_.size(); ++k) {
        const ExactPlane& P = planes_[k].plane;
        const FacetDistance<Exact> fd = facet_distance(P.u, P.b, 0.0);
        if (!fd.inside) closure = false;
        const Exact& key = fd.key;  // its sign is b's: negative keys occur only without closure
        if (first || key < q2) { q2 = key; first = false; }
        EnumerationCertificate::Facet F{P.u, P.b, {}};
        for (int f : planes_[k].simplices)
            for (int v : hull_.facets[f].v) F.points.push_back(v);
        std::sort(F.points.begin(), F.points.end());
        F.points.erase(std::unique(F.points.begin(), F.points.end()), F.points.end());
        cert_.facets.push_back(std::move(F));
    }
    cert_.force_closure = closure;
    cert_.quality_squared = closure ? q2 : Exact(0);
    for (int v : cert_.points) cert_.exact_points.push_back(exact_[v]);
    cert_.ok = true;
    return cert_;
}

}  // namespace

EnumerationCertificate certify_enumeration(const Hull6<double>& hull, const std::vector<std::vector<int>>& groups,
                                           const std::vector<std::vector<V6<Exact>>>& exact_sets,
                                           const std::vector<std::vector<int>>& to_exact) {
    return Prover(hull, exact_sets, to_exact).run(groups);
}

}  // namespace tgq::detail
