// The exact 6-D hull's integer kernels. Differential test; oracle: the
// cofactor vector taken minor by minor (six Bareiss determinants).
#include <catch2/catch.hpp>

#include <random>

#include "geometry/hull6.hpp"

namespace {

using Gz = CGAL::Gmpz;
using Rows = std::array<std::array<Gz, 6>, 5>;

// Entries of up to ~200 bits, so that Bareiss' intermediate products are
// multi-limb, as they are on the grasp wrench sets.
Gz big(std::mt19937_64& rng, int zero_percent) {
    if (static_cast<int>(rng() % 100) < zero_percent) return Gz(0);
    Gz x(static_cast<long>(rng() % 2000001) - 1000000);
    for (int k = 0; k < 3; ++k) x = x * Gz(static_cast<long>(rng() >> 12)) + Gz(static_cast<long>(rng() % 1000));
    return x;
}

// The oracle: w_j = (-1)^j times the minor without column j, six Bareiss
// determinants.
std::array<Gz, 6> cofactors_by_minors(const Rows& m) {
    std::array<Gz, 6> w;
    for (int j = 0; j < 6; ++j) {
        std::array<std::array<Gz, 5>, 5> minor;
        for (int i = 0; i < 5; ++i)
            for (int c = 0, k = 0; c < 6; ++c)
                if (c != j) minor[i][k++] = m[i][c];
        w[j] = tgq::detail::bareiss_det(minor);
        if (j % 2) w[j] = -w[j];
    }
    return w;
}

}  // namespace

TEST_CASE("cofactors by one elimination equal the six minors", "[hull6][exact]") {
    std::mt19937_64 rng(17);
    int eliminated = 0, free_before_last = 0;
    for (int trial = 0; trial < 300; ++trial) {
        Rows m;
        // Sparse draws put zeros on the pivots (row swaps) and make some
        // 5x5 blocks singular now and then.
        const int zeros = trial % 3 == 0 ? 60 : (trial % 3 == 1 ? 20 : 0);
        for (auto& row : m)
            for (auto& x : row) x = big(rng, zeros);
        // A zero column j leaves one nonzero cofactor, w_j: the free column
        // is then j, at every position (the symmetric baselines' w_5 = 0 is
        // the case j < 5).
        if (trial % 5 == 1)
            for (auto& row : m) row[(trial / 5) % 6] = 0;
        if (trial % 10 == 0) m[4] = m[1];  // rank 4: every minor is zero
        const std::array<Gz, 6> oracle = cofactors_by_minors(m);
        std::array<Gz, 6> w;
        if (tgq::detail::cofactors_by_elimination(m, w)) {
            ++eliminated;
            free_before_last += oracle[5] == 0;
            for (int j = 0; j < 6; ++j) CHECK(w[j] == oracle[j]);
        } else {
            // only when m has rank below 5
            for (int j = 0; j < 6; ++j) CHECK(oracle[j] == 0);
        }
    }
    CHECK(eliminated > 200);
    CHECK(free_before_last > 40);
}

#include "geometry/expanding_polytope.hpp"

// Float, lazy facets: a pending facet's plane (from its two neighbours at
// the horizon ridge) is checked against the QR plane of its own vertices
// (the oracle, an independent computation): its distance key must not
// exceed the QR one (the iteration's order relies on that) and its normal
// must be within the error band that side tests grant it (64 err).
TEST_CASE("pending facet planes bound the QR keys and stay within their error estimate", "[hull6][float]") {
    using tgq::detail::V6;
    std::mt19937_64 rng(14);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int pending = 0;
    for (int trial = 0; trial < 6; ++trial) {
        std::vector<std::vector<V6<double>>> sets(3);
        for (auto& s : sets)
            for (int k = 0; k < 12 + 4 * trial; ++k) {
                V6<double> w;
                for (auto& x : w) x = unit(rng) * (trial % 2 ? 1e3 : 1.0);
                s.push_back(w);
            }
        tgq::detail::SupportFunction<double> support(sets);
        auto e = tgq::detail::run(sets, support, 100000);
        REQUIRE(e.has_binding);
        auto& hull = e.hull;
        for (std::size_t f = 0; f < hull.facets.size(); ++f) {
            auto& F = hull.facets[f];
            if (!F.alive || !F.pending) continue;
            ++pending;
            const V6<double> u = F.u;
            const double b = F.b, err = F.err;
            REQUIRE(hull.finalize(static_cast<int>(f)));
            REQUIRE_FALSE(F.pending);
            double du = 0;
            for (int j = 0; j < 6; ++j) du = std::max(du, std::fabs(u[j] - F.u[j]));
            CHECK(du <= 64 * err);
            CHECK(b <= F.b);  // both normals are unit
        }
    }
    CHECK(pending > 100);
}

// The ridge pairing keys a ridge by its four ids other than the new point in
// one word while ids fit in 16 bits, else in two. Hulls that large take
// minutes, so the two-word keys are forced on small ones (wide_ridge_keys)
// and must give the same complex, facet for facet and neighbour for
// neighbour (oracle: the other key width; the pairing promises not to depend
// on it). Full hulls of random Minkowski sums: every facet refined until it
// supports K, float and exact.
template <class NT>
void grow_full_hull(tgq::detail::Hull6<NT>& hull, const std::vector<std::vector<tgq::detail::V6<NT>>>& sets) {
    tgq::detail::SupportFunction<NT> support(sets);
    REQUIRE(tgq::detail::start_hull(hull, support, sets) == tgq::detail::Start::Ok);
    for (bool grew = true; grew;) {
        grew = false;
        for (std::size_t f = 0; f < hull.facets.size(); ++f) {
            if (!hull.facets[f].alive || hull.facets[f].verified) continue;
            auto sp = support(hull.facets[f].u);
            if (hull.supports(static_cast<int>(f), sp, "test")) {
                hull.facets[f].verified = true;
                continue;
            }
            hull.insert(hull.add_point(std::move(sp)), static_cast<int>(f));
            grew = true;
            break;
        }
    }
}

TEST_CASE("ridge keys of one word and of two pair the same facets", "[hull6]") {
    using tgq::detail::Exact;
    using tgq::detail::V6;
    std::mt19937_64 rng(23);
    std::uniform_int_distribution<int> num(-40, 40);
    int facets = 0;
    for (int trial = 0; trial < 4; ++trial) {
        std::vector<std::vector<V6<double>>> sets(2);
        for (auto& s : sets)
            for (int k = 0; k < 6 + 2 * trial; ++k) {
                V6<double> w;
                for (auto& x : w) x = num(rng) / 8.0;  // dyadic: the exact sets are the same points
                s.push_back(w);
            }
        std::vector<std::vector<V6<Exact>>> exact(sets.size());
        for (std::size_t c = 0; c < sets.size(); ++c)
            for (const auto& w : sets[c]) exact[c].push_back({Exact(w[0]), Exact(w[1]), Exact(w[2]), Exact(w[3]), Exact(w[4]), Exact(w[5])});
        auto same = [&](auto& narrow, auto& wide) {
            REQUIRE(narrow.facets.size() == wide.facets.size());
            for (std::size_t f = 0; f < narrow.facets.size(); ++f) {
                CHECK(narrow.facets[f].alive == wide.facets[f].alive);
                if (!narrow.facets[f].alive) continue;
                ++facets;
                CHECK(narrow.facets[f].v == wide.facets[f].v);
                CHECK(narrow.facets[f].nb == wide.facets[f].nb);
            }
        };
        tgq::detail::Hull6<double> narrow, wide;
        wide.wide_ridge_keys = true;
        grow_full_hull(narrow, sets);
        grow_full_hull(wide, sets);
        same(narrow, wide);
        tgq::detail::Hull6<Exact> narrow_x, wide_x;
        wide_x.wide_ridge_keys = true;
        grow_full_hull(narrow_x, exact);
        grow_full_hull(wide_x, exact);
        same(narrow_x, wide_x);
    }
    CHECK(facets > 1000);
}

// Pins Hull6<double>::tol() (1e-13): the float force-closure rule
// (facet_distance.hpp) counts the origin within tol() of K's size from a
// facet plane as on it. K is a 6-simplex of size 1 whose facet x_0 = -d is
// d from the origin: force closure at d = 3e-13, none at d = 3e-14, so a
// tolerance 10x larger or smaller fails one of them. Exact: closure for both.
TEST_CASE("float force closure: the origin within tol() of the size from a facet is on it", "[hull6][float][tolerance]") {
    using tgq::detail::Exact;
    using tgq::detail::V6;
    auto simplex = [](auto d) {
        using T = decltype(d);
        std::vector<V6<T>> w;
        for (int j = 1; j < 6; ++j) {
            V6<T> p;
            p.fill(T(0));
            p[0] = -d;
            p[j] = T(1);
            w.push_back(p);
        }
        w.push_back({-d, T(-1), T(-1), T(-1), T(-1), T(-1)});
        w.push_back({T(1), T(0), T(0), T(0), T(0), T(0)});
        return std::vector<std::vector<V6<T>>>{w};
    };
    for (const auto& [d, closure] : {std::pair{3e-13, true}, std::pair{3e-14, false}}) {
        const auto sets = simplex(d);
        tgq::detail::SupportFunction<double> support(sets);
        const auto e = tgq::detail::run(sets, support, 100);
        REQUIRE(e.has_binding);
        const auto& F = e.hull.facets[e.binding];
        CHECK(F.b / std::sqrt(tgq::detail::dot(F.u, F.u)) == Approx(d).epsilon(1e-6));
        CHECK(e.force_closure == closure);
        const auto exact_sets = simplex(Exact(d));
        tgq::detail::SupportFunction<Exact> exact_support(exact_sets);
        CHECK(tgq::detail::run(exact_sets, exact_support, 100).force_closure);
    }
}
