// Quality of the paper's baselines from their grasp files, float and exact,
// and the degenerate cases (no force closure, a finger that cannot push).
#include <catch2/catch.hpp>

#include <cmath>

#include "tgq/grasp_io.hpp"
#include "tgq/quality.hpp"

namespace {
std::string paper_file(const std::string& name) { return std::string(TGQ_DATA_DIR) + "/grasps/paper/" + name; }
}  // namespace

TEST_CASE("paper baselines reproduce the independent oracle", "[quality]") {
    // Oracle values: scipy Qhull over the explicit Minkowski sum (tests/oracle.py).
    const std::pair<const char*, double> cases[] = {{"2N_2finger.json", 2.60191}, {"N+1_2finger.json", 1.72141},
                                                    {"2N_3finger.json", 8.65940}, {"N+1_3finger.json", 5.60239}};
    for (const auto& [file, q] : cases) {
        const tgq::Grasp g = tgq::read_grasp(paper_file(file));
        const tgq::QualityResult r = tgq::quality(g);
        CHECK(r.force_closure);
        CHECK(r.value == Approx(q).epsilon(1e-5));
        CHECK(r.has_binding);
        CHECK(r.binding.offset == Approx(r.value).epsilon(1e-12));
    }
}

TEST_CASE("exact quality agrees with float and is a rational square", "[quality][exact]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    tgq::QualityOptions o;
    o.arithmetic = tgq::Arithmetic::Exact;
    const auto e = tgq::quality(g, o);
    const auto f = tgq::quality(g);
    CHECK(e.value == Approx(f.value).epsilon(1e-12));
    CHECK(e.value_squared.find('/') != std::string::npos);
    CHECK(e.arithmetic == "exact");
}

TEST_CASE("two hard antipodal contacts have no force closure", "[quality][degenerate]") {
    tgq::Grasp g = tgq::read_grasp(paper_file("2N_2finger.json"));
    for (auto& c : g.contacts) c.torsional_friction = 0.0;
    const auto r = tgq::quality(g);
    CHECK_FALSE(r.force_closure);
    CHECK(r.value == 0.0);
    tgq::QualityOptions o;
    o.arithmetic = tgq::Arithmetic::Exact;
    const auto e = tgq::quality(g, o);
    CHECK_FALSE(e.force_closure);
    CHECK(e.value == 0.0);
}

TEST_CASE("a finger with no tension contributes only the zero force", "[quality][degenerate]") {
    tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    g.fingers[0].max_tensions.setZero();
    const auto r = tgq::quality(g);
    CHECK(r.contacts[0].fingertip_vertices == 1);
    CHECK(r.contacts[0].object_vertices == 1);
    CHECK_FALSE(r.force_closure);
    CHECK(r.value == 0.0);
}

// Grasps hypothesis found (tests/test_quality.py): soft contacts whose
// Minkowski sums are so degenerate that the float hull once joined points to
// ridges whose affine hull they lie in. The zero-volume simplices had noise
// normals, the hull lost convexity, and float quality came out 0.148 and 0
// with no error. Oracle: scipy Qhull over the explicit sum (tests/oracle.py)
// gives 0.21246795122867532 for both; the exact path agrees.
TEST_CASE("near-degenerate soft contacts keep the float hull convex", "[quality][degenerate]") {
    for (const char* name : {"sliver_soft_a.json", "sliver_soft_b.json"}) {
        const tgq::Grasp g = tgq::read_grasp(std::string(TGQ_DATA_DIR) + "/grasps/regression/" + name);
        const tgq::QualityResult r = tgq::quality(g);
        CHECK(r.force_closure);
        CHECK(r.value == Approx(0.21246795122867532).epsilon(1e-9));
    }
}

TEST_CASE("quality validates the grasp it is given", "[quality][hostile]") {
    // A Grasp assembled in C++ never met validate(); a cone of 2^31 - 1 edges would run for
    // hours instead of failing.
    tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    g.contacts[0].cone_edges = 2147483647;
    CHECK_THROWS_WITH(tgq::quality(g), "contacts[0].cone_edges: expected an integer <= 128, got 2147483647");
}

TEST_CASE("float quality scales with the tensions from 1e-300 to 1e300", "[quality][scale]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    const tgq::QualityResult base = tgq::quality(g);
    tgq::QualityOptions exact;
    exact.arithmetic = tgq::Arithmetic::Exact;
    for (int e : {-300, -150, -100, 100, 150, 300}) {
        tgq::Grasp s = g;
        for (auto& f : s.fingers) f.max_tensions *= std::pow(10.0, e);
        const tgq::QualityResult r = tgq::quality(s);
        CAPTURE(e);
        CHECK(r.force_closure);
        CHECK(r.value == Approx(base.value * std::pow(10.0, e)).epsilon(1e-12));
        CHECK(r.value == Approx(tgq::quality(s, exact).value).epsilon(1e-12));
    }
    // A power of two is exact: bit for bit the answer at the natural scale.
    tgq::Grasp s = g;
    for (auto& f : s.fingers) f.max_tensions *= std::ldexp(1.0, -700);
    CHECK(tgq::quality(s).value == std::ldexp(base.value, -700));
}
