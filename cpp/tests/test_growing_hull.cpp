// grown_hull (the incremental 3-D hull of the support hull and the cone cut)
// against two oracles: CGAL's extreme points on a plain rational kernel
// (exact runs: the same vertex set) and hull3's triple test (the same faces;
// float runs: the same vertices on generic sets, and each hull within the
// other's halfspaces to the tolerance on near-degenerate ones). Sets: random
// rationals, points on a coarse grid (many exactly coplanar, collinear and
// face-interior points), and the grid nudged by 1e-9..1e-5 of its step.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "geometry/growing_hull.hpp"
#include "geometry/hull3.hpp"
#include "hull_oracles.hpp"

namespace {

using tgq::detail::Exact;
using tgq::detail::Hull3;
using tgq::detail::V3;

using tgq_test::extreme_oracle;
using tgq_test::worst_beyond;

template <class NT>
double size_of(const std::vector<V3<NT>>& pts) {
    double s = 0;
    for (const auto& p : pts) s = std::max(s, tgq::detail::magnitude(p));
    return s > 0 ? s : 1.0;
}

// kind 0: random; 1: a grid of step 1/4 in [-1, 1]^3 (exact ties); 2: the grid nudged.
std::vector<V3<double>> point_set(std::mt19937& rng, int kind) {
    std::uniform_real_distribution<double> u(-1, 1);
    const int n = 6 + static_cast<int>(rng() % 40u);
    std::vector<V3<double>> pts;
    for (int i = 0; i < n; ++i) {
        if (kind == 0) {
            pts.push_back({u(rng), u(rng), 0.3 * u(rng)});
        } else {
            V3<double> p;
            for (auto& x : p) x = 0.25 * static_cast<double>(static_cast<int>(rng() % 9u) - 4);
            pts.push_back(p);
        }
    }
    if (kind == 2) {
        const double rel = std::pow(10.0, -5.0 - static_cast<double>(rng() % 5u));
        pts[rng() % pts.size()][rng() % 3u] += (rng() % 2 ? 1 : -1) * 0.25 * rel;
    }
    return pts;
}

}  // namespace

TEST_CASE("grown hull: the extreme points and hull3's faces, exact", "[growing_hull]") {
    std::mt19937 rng(2026121718);
    int grown = 0, coplanar_faces = 0;
    for (int index = 0; index < 150; ++index) {
        const int kind = index % 3;
        std::vector<V3<Exact>> pts;
        for (const auto& p : point_set(rng, kind)) pts.push_back({Exact(p[0]), Exact(p[1]), Exact(p[2])});
        pts = tgq::detail::unique_points(pts);
        const Hull3<Exact> ref = tgq::detail::hull3(pts);
        const auto h = tgq::detail::grown_hull(pts, size_of(pts));
        INFO("case " << index << " (kind " << kind << "), " << pts.size() << " points");
        if (!h) {
            CHECK(ref.dimension <= 3);  // flat, or too thin to tell in doubles: hull3 decides
            continue;
        }
        ++grown;
        REQUIRE(h->dimension == 3);
        REQUIRE(ref.dimension == 3);
        const auto oracle = extreme_oracle(pts);
        CHECK(std::set<V3<Exact>>(h->vertices.begin(), h->vertices.end()) == oracle);
        CHECK(h->vertices == ref.vertices);  // both sorted
        CHECK(h->faces.size() == ref.faces.size());
        CHECK(h->edges == ref.edges);
        bool beneath = true;  // every point beneath every facet, exactly
        for (const auto& f : h->facets)
            for (const auto& p : pts) beneath = beneath && tgq::detail::sign_affine(f.a, p, f.b, 0.0) <= 0;
        CHECK(beneath);
        for (const auto& f : h->faces) coplanar_faces += f.size() > 3;
    }
    CHECK(grown >= 120);
    CHECK(coplanar_faces >= 100);
}

TEST_CASE("grown hull: hull3's vertices in float, and within its tolerance near ties", "[growing_hull]") {
    std::mt19937 rng(2026121719);
    int grown = 0;
    for (int index = 0; index < 150; ++index) {
        const int kind = index % 3;
        const std::vector<V3<double>> pts = tgq::detail::unique_points(point_set(rng, kind));
        const double size = size_of(pts);
        const Hull3<double> ref = tgq::detail::hull3(pts);
        const auto h = tgq::detail::grown_hull(pts, size);
        INFO("case " << index << " (kind " << kind << "), " << pts.size() << " points");
        if (!h) continue;
        ++grown;
        REQUIRE(ref.dimension == 3);
        if (kind < 2) {
            CHECK(h->vertices == ref.vertices);
            CHECK(h->faces.size() == ref.faces.size());
        }
        CHECK(worst_beyond(*h, ref.vertices) <= 1e-9 * size);
        CHECK(worst_beyond(ref, h->vertices) <= 1e-9 * size);
    }
    CHECK(grown >= 120);
}

TEST_CASE("grown hull: flat and tiny sets are left to hull3", "[growing_hull]") {
    std::vector<V3<double>> flat{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
    CHECK_FALSE(tgq::detail::grown_hull(flat, 1.0));
    flat.push_back({0.5, 0.5, 1e-9});  // thinner than 1e3 eps of the size
    CHECK_FALSE(tgq::detail::grown_hull(flat, 1.0));
    flat.back()[2] = 1e-3;
    const auto h = tgq::detail::grown_hull(flat, 1.0);
    REQUIRE(h);
    CHECK(h->vertices.size() == 5);  // (0.5, 0.5, 0) lies on the base, no corner
    CHECK(h->faces.size() == 5);
    CHECK_FALSE(tgq::detail::grown_hull(std::vector<V3<double>>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 1.0));
}

TEST_CASE("growing hull (float): a fan that would fold is refused and nothing changes", "[growing_hull]") {
    // q lies beneath the face it is inserted through (the folding the guard
    // exists for, forced): each new triangle would have the first
    // tetrahedron's centre above it, so insert() refuses.
    const std::vector<V3<double>> pts{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.05, 0.05, 0.05}};
    tgq::detail::GrowingHull<double> grow(pts, 1.0);
    grow.start(0, 1, 2, 3);
    int far_face = -1;  // the face x + y + z = 1, opposite point 0
    for (std::size_t t = 0; t < grow.tris.size(); ++t) {
        const auto& v = grow.tris[t].v;
        if (std::find(v.begin(), v.end(), 0) == v.end()) far_face = static_cast<int>(t);
    }
    REQUIRE(far_face >= 0);
    REQUIRE(grow.side(far_face, pts[4]) < 0);
    std::vector<int> fresh;
    CHECK_FALSE(grow.insert(4, far_face, fresh));
    CHECK(fresh.empty());
    CHECK(grow.tris.size() == 4);
    for (const auto& t : grow.tris) CHECK(t.alive);
    const Hull3<double> h = grow.merged();
    CHECK(h.vertices.size() == 4);
    CHECK(h.faces.size() == 4);
}

// Points on the six faces of a random parallelepiped (some on its edges),
// each pushed off its face by up to `nudge` of the size, 1e-12..1e-8: the
// big near-flat faces the paper's force sets are full of, at the float
// tolerance's level (1e-10) and around it.
std::vector<V3<double>> near_planes_set(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1, 1), unit(0, 1);
    double e[3][3];
    for (auto& row : e)
        for (double& x : row) x = u(rng);
    const int n = 8 + static_cast<int>(rng() % 30u);
    const double nudge = std::pow(10.0, -12 + 4 * unit(rng));
    std::vector<V3<double>> pts;
    for (int i = 0; i < n; ++i) {
        double c[3] = {u(rng), u(rng), u(rng)};
        const int k = static_cast<int>(rng() % 3u);
        c[k] = rng() & 1u ? 1 : -1;
        if (rng() % 3u == 0) c[(k + 1) % 3] = rng() & 1u ? 1 : -1;
        c[k] += nudge * u(rng);
        V3<double> p{0, 0, 0};
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) p[b] += c[a] * e[a][b];
        pts.push_back(p);
    }
    return tgq::detail::unique_points(pts);
}

TEST_CASE("grown hull (float): no point beyond a face on near-degenerate sets, grown or handed to hull3",
          "[growing_hull]") {
    // Oracle: the defining property of a float hull, every point beneath
    // every face to the tolerance (hull3's triple test never leaves one
    // beyond by more than its eps = 1e-10 of the size; 1e-9 allows for the
    // face planes' own rounding). Grown without the final check, 0.7 % of
    // such sets had a point up to 5e-7 of the size beyond a merged face.
    std::mt19937 rng(2026121721);
    int grown = 0, handed_back = 0;
    for (int index = 0; index < 2000; ++index) {
        const std::vector<V3<double>> pts = near_planes_set(rng);
        const double size = size_of(pts);
        INFO("case " << index << ", " << pts.size() << " points");
        const auto h = tgq::detail::grown_hull(pts, size);
        if (h) {
            ++grown;
            CHECK(worst_beyond(*h, pts) <= 1e-9 * size);
        } else if (tgq::detail::tetrahedron(pts, 1e3 * tgq::detail::Num<double>::eps * size)) {
            ++handed_back;  // spans 3-D clearly, yet refused: hull3_grown re-hulls it
        }
        const Hull3<double> r = tgq::detail::hull3_grown(pts);
        REQUIRE(r.dimension == 3);
        CHECK(worst_beyond(r, pts) <= 1e-9 * size);
    }
    CHECK(grown >= 1500);
    CHECK(handed_back >= 50);  // the hand-back to hull3 is exercised, not only the growth
}
