#include "geometry/enumeration_certificate.hpp"

#include <CGAL/FPU.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "geometry/certificate.hpp"
#include "geometry/linalg.hpp"

namespace tgq::detail {
namespace {

using I = CGAL::Interval_nt_advanced;
using IV6 = std::array<I, 6>;
using Guard = CGAL::Protect_FPU_rounding<true>;

IV6 to_interval6(const V6<Exact>& v) {
    IV6 r;
    for (int j = 0; j < 6; ++j) r[j] = I(CGAL::to_interval(v[j]));
    return r;
}

/// An exact hyperplane u.x = b with interval copies of u / 2^s and b / 2^s
/// (exact normals are integers beyond double range) and a per-point cache
/// of sides: -1 beneath, 0 on, 1 beyond, 2 untested.
struct Plane {
    V6<Exact> u;
    Exact b;
    IV6 ui;
    I bi;
    std::array<double, 6> dir{};
    std::vector<signed char> side;
    int seed = -1;  ///< the simplex whose points define it
    std::vector<int> simplices;

    Plane(V6<Exact> u_, Exact b_, std::size_t points, int seed_) : u(std::move(u_)), b(std::move(b_)), side(points, 2), seed(seed_) {
        long bits = 0;
        for (const auto& x : u) bits = std::max<long>(bits, static_cast<long>(x.numerator().bit_size()));
        const long shift = std::max<long>(bits - 64, 0);
        double norm = 0;
        for (int j = 0; j < 6; ++j) {
            ui[j] = scaled_interval(u[j], shift);
            dir[j] = ui[j].inf() / 2 + ui[j].sup() / 2;
            norm += dir[j] * dir[j];
        }
        norm = std::sqrt(norm);
        for (double& x : dir) x /= norm;
        bi = scaled_interval(b, shift);
    }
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
    bool supports(Plane& P);
    int side(Plane& P, int v);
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
    std::vector<IV6> pi_;                // per point, as intervals
    std::vector<std::vector<IV6>> wi_;   // exact sets as intervals
    std::vector<Plane> planes_;
    std::vector<int> plane_of_;          // per simplex id
};

bool Prover::map_points() {
    if (const char* why = exact_support_indices(hull_, sets_, to_exact_, alive_, idx_)) return fail(why);
    if (alive_.empty()) return fail("no boundary simplices");
    wi_.resize(nc_);
    for (std::size_t c = 0; c < nc_; ++c)
        for (const auto& w : sets_[c]) wi_[c].push_back(to_interval6(w));
    exact_.resize(np_);
    pi_.resize(np_);
    for (std::size_t v = 0; v < np_; ++v) {
        if (idx_[v].empty()) continue;
        cert_.points.push_back(static_cast<int>(v));
        V6<Exact> s = sets_[0][idx_[v][0]];
        for (std::size_t c = 1; c < nc_; ++c) s = add(s, sets_[c][idx_[v][c]]);
        exact_[v] = std::move(s);
    }
    Guard guard;
    for (int v : cert_.points) {
        pi_[v] = wi_[0][idx_[v][0]];
        for (std::size_t c = 1; c < nc_; ++c)
            for (int j = 0; j < 6; ++j) pi_[v][j] += wi_[c][idx_[v][c]][j];
    }
    return true;
}

int Prover::side(Plane& P, int v) {
    if (P.side[v] != 2) return P.side[v];
    int s;
    {
        Guard guard;
        I d = -P.bi;
        for (int j = 0; j < 6; ++j) d += P.ui[j] * pi_[v][j];
        s = interval_sign(d);
    }
    if (s == 0) {
        ++cert_.exact_tests;
        s = CGAL::compare(dot(P.u, point(v)), P.b);
    }
    P.side[v] = static_cast<signed char>(s);
    return s;
}

bool Prover::supports(Plane& P) {
    const auto& v0 = idx_[hull_.facets[P.seed].v[0]];
    std::vector<std::pair<std::size_t, int>> ties;
    {
        Guard guard;
        for (std::size_t c = 0; c < nc_; ++c) {
            const int j0 = v0[c];
            for (int k = 0; k < static_cast<int>(wi_[c].size()); ++k) {
                if (k == j0) continue;
                I d(0);
                for (int j = 0; j < 6; ++j) d += P.ui[j] * (wi_[c][k][j] - wi_[c][j0][j]);
                if (d.sup() < 0) continue;
                if (d.inf() > 0) return false;
                ties.emplace_back(c, k);
            }
        }
    }
    for (const auto& [c, k] : ties) {
        ++cert_.exact_tests;
        if (dot(P.u, sub(sets_[c][k], sets_[c][v0[c]])) > 0) return false;
    }
    return true;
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
        Plane P(u, b, np_, f);
        double along = 0;
        for (int j = 0; j < 6; ++j) along += P.dir[j] * F.u[j];
        if (along < 0) {
            for (auto& x : P.u) x = -x;
            P.b = -P.b;
            for (auto& x : P.ui) x = -x;
            P.bi = -P.bi;
            for (auto& x : P.dir) x = -x;
        }
        for (std::size_t k = 0; k < planes_.size(); ++k) {
            const Plane& Q = planes_[k];
            double c = 0;
            for (int j = 0; j < 6; ++j) c += Q.dir[j] * P.dir[j];
            if (c > 1 - 1e-6 && Q.u == P.u && Q.b == P.b) return static_cast<int>(k);
        }
        planes_.push_back(std::move(P));
        return static_cast<int>(planes_.size()) - 1;
    };
    auto on = [&](int p, int f) {
        for (int v : hull_.facets[f].v)
            if (side(planes_[p], v) != 0) return false;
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
    for (auto& P : planes_)
        if (!supports(P)) return fail("a facet plane does not support the grasp wrench set");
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
    Plane& P = planes_[best];
    const auto& S = hull_.facets[P.seed].v;
    int q = -1;
    for (int v : cert_.points)
        if (side(P, v) < 0) { q = v; break; }
    if (q < 0) return fail("every point lies on one facet plane");
    V6<Exact> y = point(S[0]);
    for (int k = 1; k < 6; ++k) y = add(y, point(S[k]));
    V6<Exact> c = add(y, point(q));
    y = scale_v(y, Exact(1, 6));
    c = scale_v(c, Exact(1, 7));  // interior: the centroid of 7 affinely independent points of K
    const auto yd = to_double(y);
    double scale = 0;
    for (int v : cert_.points) scale = std::max(scale, magnitude(to_double(point(v))));
    const double margin = 1e-12 * scale;  // far above the rounding of to_double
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
        const Plane& P = planes_[k];
        if (CGAL::sign(P.b) <= 0) closure = false;
        const Exact key = P.b * P.b / dot(P.u, P.u);
        if (first || key < q2) { q2 = key; first = false; }
        EnumerationCertificate::Facet F{P.u, P.b, {}};
        for (int f : P.simplices)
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
