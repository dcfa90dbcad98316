// Object-set simplification: the vertex budget, convexity, containment of
// the conservative variant (exact and float), and the identity cases.
#include <catch2/catch.hpp>

#include "geometry/hull3.hpp"
#include "stages/stages.hpp"
#include "tgq/errors.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/object_force_set.hpp"
#include "tgq/quality.hpp"
#include "tgq/simplify.hpp"

namespace {

using tgq::detail::Exact;
using tgq::detail::Hull3;
using tgq::detail::V3;

std::string paper_file(const std::string& name) { return std::string(TGQ_DATA_DIR) + "/grasps/paper/" + name; }

// A lattice ball: integer points with |p|^2 <= r2, so the float and exact
// sets are the same set; its hull has many vertices and round faces that a
// budget of a few vertices cannot keep.
template <class NT>
Hull3<NT> lattice_ball(int r2) {
    std::vector<V3<NT>> pts;
    for (int x = -6; x <= 6; ++x)
        for (int y = -6; y <= 6; ++y)
            for (int z = -6; z <= 6; ++z)
                if (x * x + y * y + z * z <= r2) pts.push_back({NT(x), NT(y), NT(z)});
    return tgq::detail::hull3(pts);
}

// Volume of a solid hull: tetrahedra from its first vertex to face fans.
template <class NT>
double volume(const Hull3<NT>& h) {
    using tgq::detail::to_double;
    double v = 0;
    const auto o = to_double(h.vertices[0]);
    for (const auto& f : h.faces)
        for (std::size_t i = 1; i + 1 < f.size(); ++i) {
            const auto a = to_double(h.vertices[f[0]]), b = to_double(h.vertices[f[i]]), c = to_double(h.vertices[f[i + 1]]);
            const V3<double> da{a[0] - o[0], a[1] - o[1], a[2] - o[2]}, db{b[0] - o[0], b[1] - o[1], b[2] - o[2]},
                dc{c[0] - o[0], c[1] - o[1], c[2] - o[2]};
            v += tgq::detail::dot(da, tgq::detail::cross(db, dc)) / 6;
        }
    return v;
}

template <class NT>
bool all_inside(const Hull3<NT>& outer, const Hull3<NT>& inner) {
    for (const auto& v : inner.vertices)
        if (!tgq::detail::contains(outer, v)) return false;
    return true;
}

template <class NT>
Hull3<NT> paper_object_set(const std::string& file, int contact) {
    return tgq::detail::contact_sets<NT>(tgq::read_grasp(paper_file(file)))[contact].object;
}

}  // namespace

TEMPLATE_TEST_CASE("simplified sets respect the vertex budget and are convex polytopes", "[simplify]", double, Exact) {
    const Hull3<TestType> ball = lattice_ball<TestType>(30);
    REQUIRE(ball.dimension == 3);
    REQUIRE(ball.vertices.size() > 40);
    for (int k : {4, 5, 8, 12, 20}) {
        for (bool conservative : {false, true}) {
            INFO("k = " << k << ", conservative = " << conservative);
            const Hull3<TestType> s = tgq::detail::simplify_set(ball, k, conservative);
            CHECK(s.dimension == 3);
            CHECK(s.vertices.size() <= static_cast<std::size_t>(k));
            // Convex position: re-hulling keeps every vertex, and every
            // vertex satisfies every facet.
            CHECK(tgq::detail::hull3(s.vertices).vertices.size() == s.vertices.size());
            CHECK(all_inside(s, s));
            CHECK(s.faces.size() == s.facets.size());
        }
    }
}

TEST_CASE("the simplified set approximates the original", "[simplify]") {
    const Hull3<double> ball = lattice_ball<double>(30);
    const double v0 = volume(ball);
    const double v12 = volume(tgq::detail::simplify_set(ball, 12, false));
    const double v20 = volume(tgq::detail::simplify_set(ball, 20, false));
    // An inscribed icosahedron keeps 61 % of a ball's volume; quadric
    // collapse places points near the surface, so it does at least that well.
    CHECK(v12 / v0 > 0.6);
    CHECK(v12 / v0 < 1.2);
    CHECK(v20 / v0 > 0.75);
    CHECK(v20 / v0 < 1.15);
}

TEST_CASE("conservative simplification is contained in the original, exactly", "[simplify][exact]") {
    for (const char* file : {"N+1_2finger.json", "2N_3finger.json"}) {
        INFO(file);
        const Hull3<Exact> obj = paper_object_set<Exact>(file, 0);
        REQUIRE(obj.dimension == 3);
        REQUIRE(obj.vertices.size() > 10);
        const Hull3<Exact> c = tgq::detail::simplify_set(obj, 10, true);
        CHECK(c.vertices.size() <= 10);
        CHECK(all_inside(obj, c));  // exact predicates: no tolerance
    }
    const Hull3<Exact> ball = lattice_ball<Exact>(30);
    const Hull3<Exact> plain = tgq::detail::simplify_set(ball, 12, false);
    const Hull3<Exact> cons = tgq::detail::simplify_set(ball, 12, true);
    // The plain placement overshoots the round set, so the conservative
    // pull-back has work to do here.
    CHECK_FALSE(all_inside(ball, plain));
    CHECK(all_inside(ball, cons));
    CHECK(volume(cons) < volume(ball));
}

TEST_CASE("conservative simplification is contained in the original, float", "[simplify]") {
    const Hull3<double> ball = lattice_ball<double>(30);
    CHECK_FALSE(all_inside(ball, tgq::detail::simplify_set(ball, 12, false)));
    CHECK(all_inside(ball, tgq::detail::simplify_set(ball, 12, true)));
    for (const char* file : {"2N_2finger.json", "N+1_2finger.json", "2N_3finger.json", "N+1_3finger.json"}) {
        INFO(file);
        const Hull3<double> obj = paper_object_set<double>(file, 0);
        CHECK(all_inside(obj, tgq::detail::simplify_set(obj, 10, true)));
    }
}

TEMPLATE_TEST_CASE("small and flat sets come back unchanged", "[simplify]", double, Exact) {
    using NT = TestType;
    const Hull3<NT> cube = tgq::detail::hull3<NT>({{NT(0), NT(0), NT(0)}, {NT(1), NT(0), NT(0)}, {NT(0), NT(1), NT(0)},
                                                   {NT(1), NT(1), NT(0)}, {NT(0), NT(0), NT(1)}, {NT(1), NT(0), NT(1)},
                                                   {NT(0), NT(1), NT(1)}, {NT(1), NT(1), NT(1)}});
    for (bool conservative : {false, true}) {
        CHECK(tgq::detail::simplify_set(cube, 8, conservative).vertices == cube.vertices);
        CHECK(tgq::detail::simplify_set(cube, 100, conservative).vertices == cube.vertices);
    }
    CHECK(tgq::detail::simplify_set(cube, 7, false).vertices.size() <= 7);
    // A 12-gon in a plane: no volume to simplify, kept as it is.
    std::vector<V3<NT>> gon;
    const int xs[] = {5, 4, 2, 0, -2, -4, -5, -4, -2, 0, 2, 4}, ys[] = {0, 2, 4, 5, 4, 2, 0, -2, -4, -5, -4, -2};
    for (int i = 0; i < 12; ++i) gon.push_back({NT(xs[i]), NT(ys[i]), NT(0)});
    const Hull3<NT> flat = tgq::detail::hull3(gon);
    REQUIRE(flat.dimension == 2);
    CHECK(tgq::detail::simplify_set(flat, 4, false).vertices == flat.vertices);
}

TEST_CASE("a budget below a tetrahedron is an input error", "[simplify]") {
    const Hull3<double> ball = lattice_ball<double>(30);
    CHECK_THROWS_AS(tgq::detail::simplify_set(ball, 3, false), tgq::InvalidInput);
    CHECK_THROWS_AS(tgq::detail::simplify_set(ball, -1, false), tgq::InvalidInput);
    tgq::QualityOptions o;
    o.simplify = 2;
    CHECK_THROWS_AS(tgq::quality(tgq::read_grasp(paper_file("N+1_2finger.json")), o), tgq::InvalidInput);
}

TEST_CASE("quality and the public API use the simplified sets", "[simplify][quality]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    tgq::QualityOptions o;
    o.simplify = 10;
    const auto r = tgq::quality(g, o);
    const auto full = tgq::quality(g);
    REQUIRE(r.contacts.size() == full.contacts.size());
    for (std::size_t c = 0; c < r.contacts.size(); ++c) {
        CHECK(r.contacts[c].object_vertices <= 10);
        CHECK(full.contacts[c].object_vertices > 10);
    }
    o.conservative = true;
    CHECK(tgq::quality(g, o).value <= full.value * (1 + 1e-12));

    const tgq::Polytope3 p = tgq::simplified_object_force_set(g, 0, 10, true, tgq::Arithmetic::Exact);
    CHECK(p.vertices.rows() <= 10);
    CHECK(p.exact_vertices.size() == static_cast<std::size_t>(p.vertices.rows()));
    const tgq::Polytope3 q = tgq::simplify_force_set(tgq::object_force_set(g, 0), 10, true);
    CHECK(q.vertices.rows() <= 10);
    CHECK(q.dimension == 3);
    CHECK_THROWS_AS(tgq::simplified_object_force_set(g, 0, 0), tgq::InvalidInput);
}
