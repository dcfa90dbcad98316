// Exact 3-D hulls: the triple test (sets of up to 150 points) against an
// independent oracle, CGAL's extreme points on a rational kernel, on random
// rationals, many-coplanar sets and clusters of points 1e-31 apart; and
// the structure every exact hull must have (supporting facets, exactly
// coplanar face loops, Euler's relation).
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <set>

#include "geometry/hull3.hpp"
#include "hull_oracles.hpp"

namespace {

using tgq::detail::Exact;
using tgq::detail::Hull3;
using tgq::detail::V3;
using tgq::detail::hull3;

Exact ratio(long p, long q) { return Exact(p) / Exact(q); }

using tgq_test::extreme_oracle;

// Checks the hull's vertices against the oracle and its faces for exact
// consistency: every point beneath every facet, every face loop on its
// plane, and V - E + F = 2.
void check_exact_hull(const std::vector<V3<Exact>>& pts) {
    const Hull3<Exact> h = hull3(pts);
    REQUIRE(h.dimension == 3);
    const std::set<V3<Exact>> mine(h.vertices.begin(), h.vertices.end());
    CHECK(mine.size() == h.vertices.size());
    CHECK(mine == extreme_oracle(pts));
    REQUIRE(h.faces.size() == h.facets.size());
    for (std::size_t f = 0; f < h.faces.size(); ++f) {
        const auto& pl = h.facets[f];
        CHECK(h.faces[f].size() >= 3);
        for (int v : h.faces[f]) CHECK(tgq::detail::dot(pl.a, h.vertices[v]) == pl.b);
        for (const auto& p : pts) CHECK(tgq::detail::dot(pl.a, p) <= pl.b);
        // Counter-clockwise about the outward normal: every triangle of the
        // fan from the loop's first vertex turns positively (in Gmpq
        // operators, not the hull's planar integer test).
        const auto& loop = h.faces[f];
        for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
            const V3<Exact>& o = h.vertices[loop[0]];
            const V3<Exact> a = tgq::detail::sub(h.vertices[loop[k]], o), b = tgq::detail::sub(h.vertices[loop[k + 1]], o);
            const V3<Exact> c{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
            CHECK(pl.a[0] * c[0] + pl.a[1] * c[1] + pl.a[2] * c[2] > 0);
        }
    }
    const long v = static_cast<long>(h.vertices.size()), e = static_cast<long>(h.edges.size()),
               f = static_cast<long>(h.faces.size());
    CHECK(v - e + f == 2);
}

}  // namespace

TEST_CASE("exact hull: random rationals match CGAL's exact extreme points", "[hull3][exact]") {
    std::mt19937 rng(7);
    std::uniform_int_distribution<long> num(-1000, 1000), den(1, 97);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<V3<Exact>> pts;
        const int n = 5 + trial * 7;  // 5 .. 138: the triple test's range
        for (int i = 0; i < n; ++i) pts.push_back({ratio(num(rng), den(rng)), ratio(num(rng), den(rng)), ratio(num(rng), den(rng))});
        check_exact_hull(pts);
    }
}

TEST_CASE("exact hull: points on the faces and edges of a box are not vertices", "[hull3][exact][degenerate]") {
    // A box with rational corners and rational points on its faces and
    // edges: six faces of many coplanar points, 8 vertices.
    std::mt19937 rng(11);
    std::uniform_int_distribution<long> t(0, 60);
    const Exact lo[3] = {ratio(-1, 3), ratio(-2, 7), ratio(1, 5)}, hi[3] = {ratio(5, 3), ratio(9, 7), ratio(11, 5)};
    auto lerp = [&](int k, long s) { return lo[k] + (hi[k] - lo[k]) * ratio(s, 60); };
    std::vector<V3<Exact>> pts;
    for (int c = 0; c < 8; ++c) pts.push_back({c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]});
    for (int i = 0; i < 80; ++i) {
        V3<Exact> p{lerp(0, t(rng)), lerp(1, t(rng)), lerp(2, t(rng))};
        const int k = i % 3;
        p[k] = i % 2 ? hi[k] : lo[k];               // on a face
        if (i % 5 == 0) p[(k + 1) % 3] = lo[(k + 1) % 3];  // on an edge
        pts.push_back(p);
    }
    check_exact_hull(pts);
    CHECK(hull3(pts).vertices.size() == 8);
    CHECK(hull3(pts).faces.size() == 6);
}

TEST_CASE("exact hull: clusters of points 1e-31 apart stay distinct vertices", "[hull3][exact][degenerate]") {
    // Doubles cannot tell these points apart; the exact hull must keep
    // every extreme one and the tiny faces between them.
    std::mt19937 rng(3);
    std::uniform_int_distribution<long> num(-500, 500), off(-9, 9);
    const Exact tiny = Exact(1) / Exact(CGAL::Gmpz("10000000000000000000000000000000"));
    for (int trial = 0; trial < 10; ++trial) {
        std::vector<V3<Exact>> pts;
        for (int i = 0; i < 12; ++i) {
            const V3<Exact> p{ratio(num(rng), 7), ratio(num(rng), 11), ratio(num(rng), 13)};
            pts.push_back(p);
            for (int c = 0; c < 2; ++c)
                pts.push_back({p[0] + tiny * Exact(off(rng)), p[1] + tiny * Exact(off(rng)), p[2] + tiny * Exact(off(rng))});
        }
        check_exact_hull(pts);
    }
}

TEST_CASE("exact hull: face loops whose vertices doubles cannot order", "[hull3][exact][degenerate]") {
    // A prism over points of the parabola y = x^2, three of them 1e-30
    // apart: seen from the loop's first vertex they lie in directions that
    // differ by about 1e-30, below what intervals resolve, so the loop's
    // order is decided exactly.
    const Exact tiny = Exact(1) / Exact(CGAL::Gmpz("1000000000000000000000000000000"));
    std::vector<Exact> xs{Exact(0), Exact(1), Exact(1) + tiny, Exact(1) + 2 * tiny, ratio(3, 2), Exact(2)};
    for (const Exact& z : {Exact(0), ratio(5, 7)}) {
        std::vector<V3<Exact>> pts;
        for (const Exact& x : xs)
            for (const Exact& h : {z, z + 1}) pts.push_back({x, x * x, h});
        check_exact_hull(pts);
        // Rotated so that no face lies in a coordinate plane.
        std::vector<V3<Exact>> turned;
        for (const auto& p : pts)
            turned.push_back({ratio(3, 5) * p[0] - ratio(4, 5) * p[2], p[1] + ratio(1, 3) * p[0], ratio(4, 5) * p[0] + ratio(3, 5) * p[2]});
        check_exact_hull(turned);
        CHECK(hull3(turned).vertices.size() == 12);
    }
}

TEST_CASE("exact hull: over 150 points (CGAL's hull) and its vertices (the triple test) agree", "[hull3][exact]") {
    // Two implementations behind one function: a large set goes to CGAL's
    // quickhull, the hull of its vertices (fewer than 150) to the triple
    // test; both must find the same polytope.
    std::mt19937 rng(5);
    std::uniform_int_distribution<long> num(-1000, 1000);
    std::vector<V3<Exact>> pts;
    for (int i = 0; i < 400; ++i) {
        // A rational lattice cube with random interior points: few vertices.
        const int k = i % 3;
        V3<Exact> p{ratio(num(rng), 1000), ratio(num(rng), 1000), ratio(num(rng), 1000)};
        if (i % 4 == 0) p[k] = i % 8 == 0 ? Exact(1) : Exact(-1);
        pts.push_back(p);
    }
    const Hull3<Exact> big = hull3(pts);
    REQUIRE(big.vertices.size() < 150);
    const Hull3<Exact> again = hull3(big.vertices);
    CHECK(std::set<V3<Exact>>(again.vertices.begin(), again.vertices.end()) ==
          std::set<V3<Exact>>(big.vertices.begin(), big.vertices.end()));
    CHECK(again.faces.size() == big.faces.size());
    CHECK(again.edges.size() == big.edges.size());
    check_exact_hull(pts);
}

// Pins Num<double>::eps = 1e-10, the float 3-D stages' relative tolerance:
// a point within eps of the set's size off a face is on it. The apex over
// the unit cube's top face is a vertex at 3e-10 and on the face at 3e-11,
// so moving eps 10x either way breaks one of the two (exact: always a vertex).
TEST_CASE("float hull: a point within eps of the size off a face lies on it", "[hull3][float][tolerance]") {
    auto with_apex = [](double h) {
        std::vector<V3<double>> pts;
        for (int i = 0; i < 8; ++i) pts.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
        pts.push_back({0.5, 0.5, 1 + h});
        return hull3(pts);
    };
    const Hull3<double> out = with_apex(3e-10), on = with_apex(3e-11);
    CHECK(out.vertices.size() == 9);
    CHECK(out.faces.size() == 9);  // five cube faces and four triangles
    CHECK(on.vertices.size() == 8);
    CHECK(on.faces.size() == 6);
    std::vector<V3<Exact>> pts;
    for (int i = 0; i < 8; ++i) pts.push_back({Exact(i & 1), Exact((i >> 1) & 1), Exact((i >> 2) & 1)});
    pts.push_back({ratio(1, 2), ratio(1, 2), Exact(1) + ratio(3, 100000000000)});
    CHECK(hull3(pts).vertices.size() == 9);
}

// The triple test's collinearity cut: a third point counts as on the line
// of the other two when it is within the side tolerance (eps times the
// size) of it, as side() would count it, and not at any looser distance.
// A tetrahedron with a fifth point just beyond its slanted face, delta off
// the midpoint of edge BC: the thin face (B, C, E) is a face for every delta
// above eps (exact: 5 vertices and 6 faces always), and E merges into edge
// BC below it. 5e-9 and 5e-10 were lost by a cut at 1e-8 of the size, and
// a cut 10x looser than eps loses 3e-10 (measured). A tighter cut changes
// no hull here: a point within eps of the line BC is within eps of every
// plane through BC, so side() puts it on the faces found there first.
TEST_CASE("float hull: a face whose apex is just off its base edge is kept", "[hull3][float][tolerance][degenerate]") {
    auto with = [](double delta) {
        const double s = delta / std::sqrt(3.0);
        return hull3(std::vector<V3<double>>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5 + s, 0.5 + s, s}});
    };
    for (double delta : {1e-3, 1e-6, 5e-9, 5e-10, 3e-10}) {
        INFO("delta = " << delta);
        const Hull3<double> h = with(delta);
        CHECK(h.vertices.size() == 5);
        CHECK(h.faces.size() == 6);
        CHECK(h.edges.size() == 9);
    }
    const Hull3<double> merged = with(3e-11);
    CHECK(merged.vertices.size() == 4);
    CHECK(merged.faces.size() == 4);
}
