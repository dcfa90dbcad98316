// Batch evaluation against the one-grasp path: each row of quality_many must
// be what tgq::quality gives for the same grasp edited by hand (the oracle is
// the field-by-field edit below, not the template's own resolution of paths).
#include <catch2/catch.hpp>

#include <cmath>

#include "tgq/batch.hpp"
#include "tgq/errors.hpp"
#include "tgq/grasp_io.hpp"
#include "tgq/quality.hpp"

namespace {
std::string paper_file(const std::string& name) { return std::string(TGQ_DATA_DIR) + "/grasps/paper/" + name; }
}  // namespace

TEST_CASE("quality_many rows equal the per-grasp quality of hand-edited grasps", "[batch]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    // Slot 0 scales tendon 0 of both fingers; slot 1 is the link of joint 2 of
    // finger 1; slot 2 a negated moment arm; slot 3 the friction of contact 1.
    const tgq::DesignTemplate t(g, {{{"fingers[0].max_tensions[0]", 1.0}, {"fingers[1].max_tensions[0]", 1.0}},
                                    {{"fingers[1].dh[2][0]", 1.0}},
                                    {{"fingers[0].moment_arms[1][2]", -1.0}},
                                    {{"contacts[1].friction", 1.0}}});
    REQUIRE(t.parameters() == 4);
    const double P[3][4] = {{250.0, 0.021, 0.004, 0.5}, {180.0, 0.018, 0.0055, 0.7}, {300.0, 0.02, 0.005, 0.45}};
    tgq::BatchOptions o;
    o.threads = 2;
    const tgq::BatchResult r = tgq::quality_many(t, &P[0][0], 3, 4, o);
    for (int i = 0; i < 3; ++i) {
        tgq::Grasp h = g;
        h.fingers[0].max_tensions[0] = P[i][0];
        h.fingers[1].max_tensions[0] = P[i][0];
        h.fingers[1].dh(2, 0) = P[i][1];
        h.fingers[0].moment_arms(1, 2) = -P[i][2];
        h.contacts[1].friction = P[i][3];
        const tgq::QualityResult q = tgq::quality(h);
        CHECK(r.status[i] == tgq::RowStatus::Ok);
        CHECK(r.value[i] == q.value);  // the same computation, so the same bits
        CHECK(static_cast<bool>(r.force_closure[i]) == q.force_closure);
    }
    // The rows differ, so a batch that evaluated one row thrice would fail here.
    CHECK(r.value[0] != r.value[1]);
}

TEST_CASE("a row whose grasp is invalid is reported, the others still evaluate", "[batch]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("2N_2finger.json"));
    const tgq::DesignTemplate t(g, {{{"fingers[0].max_tensions[3]", 1.0}}});
    const double P[] = {120.0, -1.0, std::nan("")};
    tgq::BatchOptions o;
    o.threads = 3;
    const tgq::BatchResult r = tgq::quality_many(t, P, 3, 1, o);
    CHECK(r.status[0] == tgq::RowStatus::Ok);
    CHECK(r.value[0] > 0);
    for (int i = 1; i < 3; ++i) {
        CHECK(r.status[i] == tgq::RowStatus::InvalidInput);
        CHECK(std::isnan(r.value[i]));
        CHECK(r.message[i].find("fingers[0].max_tensions") != std::string::npos);
    }
}

TEST_CASE("thread count does not change any row", "[batch]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_3finger.json"));
    const tgq::DesignTemplate t(g, {{{"fingers[0].max_tensions[4]", 1.0}}, {{"fingers[2].posture[1]", 1.0}}});
    std::vector<double> P;
    for (int i = 0; i < 8; ++i) P.insert(P.end(), {150.0 + 10 * i, 0.7 + 0.02 * i});
    tgq::BatchOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const auto a = tgq::quality_many(t, P.data(), 8, 2, one);
    const auto b = tgq::quality_many(t, P.data(), 8, 2, two);
    CHECK(a.value == b.value);
}

TEST_CASE("a slot into absent min_tensions makes them explicit zeros", "[batch]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    REQUIRE(g.fingers[0].min_tensions.size() == 0);
    const tgq::DesignTemplate t(g, {{{"fingers[0].min_tensions[1]", 1.0}}});
    const double p = 20.0;
    const tgq::Grasp h = t.instantiate(&p);
    REQUIRE(h.fingers[0].min_tensions.size() == h.fingers[0].tendons());
    CHECK(h.fingers[0].min_tensions[0] == 0.0);
    CHECK(h.fingers[0].min_tensions[1] == 20.0);
}

TEST_CASE("bad templates and matrices are typed errors naming the slot", "[batch][errors]") {
    const tgq::Grasp g = tgq::read_grasp(paper_file("N+1_2finger.json"));
    auto field_of = [&](std::vector<std::vector<tgq::SlotTarget>> slots) -> std::string {
        try {
            tgq::DesignTemplate t(g, std::move(slots));
        } catch (const tgq::InvalidInput& e) {
            return e.field();
        }
        return "no error";
    };
    CHECK(field_of({{{"fingers[0].max_tensions[9]", 1.0}}}) == "slots[0][0].path");
    CHECK(field_of({{{"fingers[5].dh[0][0]", 1.0}}}) == "slots[0][0].path");
    CHECK(field_of({{{"fingers[0].name", 1.0}}}) == "slots[0][0].path");
    CHECK(field_of({{{"contacts[0].cone_edges", 1.0}}}) == "slots[0][0].path");
    CHECK(field_of({{{"grasp.torque_scale", 1.0}}, {{"fingers[0].posture[0]", 1.0}, {"grasp.torque_scale", 2.0}}}) ==
          "slots[1][1].path");
    CHECK(field_of({{{"fingers[0].posture[0]", std::nan("")}}}) == "slots[0][0].coefficient");
    CHECK(field_of({{{"fingers[0].posture[0]", 1.0}}}) == "no error");

    const tgq::DesignTemplate t(g, {{{"grasp.torque_scale", 1.0}}});
    const double P[] = {1.0, 2.0};
    CHECK_THROWS_AS(tgq::quality_many(t, P, 1, 2), tgq::InvalidInput);
}
