// Grasp files: structure errors name the field, syntax errors say which
// parser complained, and to_json round-trips every double bit for bit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "tgq/errors.hpp"
#include "tgq/grasp.hpp"
#include "tgq/grasp_io.hpp"

namespace {

using json = nlohmann::json;

const std::string kDir = std::string(TGQ_DATA_DIR) + "/grasps/";

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    REQUIRE(in.good());
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

json valid_tree() { return json::parse(slurp(kDir + "valid_two_finger.json")); }

std::string error_of(const std::string& text, const std::string& format, std::string* field = nullptr) {
    try {
        tgq::parse_grasp(text, format);
    } catch (const tgq::InvalidInput& e) {
        if (field) *field = e.field();
        return e.what();
    }
    FAIL("parse_grasp accepted:\n" << text);
    return "";
}

// The error for the valid JSON grasp after `edit`.
std::string error_after(const std::function<void(json&)>& edit, std::string* field = nullptr) {
    json j = valid_tree();
    edit(j);
    return error_of(j.dump(), "json", field);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
    for (Eigen::Index i = 0; i < a.size(); ++i)
        if (!same_bits(a.data()[i], b.data()[i])) return false;
    return true;
}

void require_same(const tgq::Grasp& a, const tgq::Grasp& b) {
    REQUIRE(same_bits(a.torque_scale, b.torque_scale));
    REQUIRE(same_bits(a.torque_origin, b.torque_origin));
    REQUIRE(a.fingers.size() == b.fingers.size());
    for (std::size_t i = 0; i < a.fingers.size(); ++i) {
        const tgq::Finger &f = a.fingers[i], &h = b.fingers[i];
        CHECK(f.name == h.name);
        CHECK(same_bits(f.base, h.base));
        CHECK(same_bits(f.dh, h.dh));
        CHECK(same_bits(f.posture, h.posture));
        CHECK(same_bits(f.moment_arms, h.moment_arms));
        CHECK(same_bits(f.max_tensions, h.max_tensions));
        CHECK(same_bits(f.min_tensions, h.min_tensions));
        CHECK(same_bits(f.coupling, h.coupling));
    }
    REQUIRE(a.contacts.size() == b.contacts.size());
    for (std::size_t i = 0; i < a.contacts.size(); ++i) {
        const tgq::Contact &c = a.contacts[i], &d = b.contacts[i];
        CHECK(c.finger == d.finger);
        CHECK(same_bits(c.normal, d.normal));
        CHECK(same_bits(c.friction, d.friction));
        CHECK(c.cone_edges == d.cone_edges);
        CHECK(c.has_cone_reference == d.has_cone_reference);
        if (c.has_cone_reference) CHECK(same_bits(c.cone_reference, d.cone_reference));
        CHECK(same_bits(c.torsional_friction, d.torsional_friction));
    }
}

}  // namespace

TEST_CASE("the example files read and agree", "[grasp_io]") {
    const tgq::Grasp j = tgq::read_grasp(kDir + "valid_two_finger.json");
    const tgq::Grasp t = tgq::read_grasp(kDir + "valid_two_finger.toml");
    require_same(j, t);
    REQUIRE(j.fingers.size() == 2);
    CHECK(j.fingers[1].name == "thumb");
    CHECK(j.fingers[0].dh(0, 1) == M_PI / 2);
    CHECK(j.fingers[0].base(0, 3) == -0.08);
    CHECK(j.fingers[0].moment_arms(1, 3) == -0.008);  // row i is joint i, column j is tendon j
    CHECK(j.fingers[1].coupling(2, 1) == 0.7);
    CHECK(j.fingers[1].min_tensions.size() == 0);
    CHECK(j.contacts[0].cone_edges == 6);
    CHECK(j.contacts[0].torsional_friction == 0.005);
    CHECK_FALSE(j.contacts[0].has_cone_reference);
    CHECK(j.contacts[1].has_cone_reference);
    CHECK(j.torque_scale == 12.5);
    CHECK(j.torque_origin.z() == 0.01);
}

TEST_CASE("to_json round-trips every double bit for bit", "[grasp_io]") {
    tgq::Grasp g = tgq::read_grasp(kDir + "valid_two_finger.json");
    // Doubles whose shortest decimal form is long, tiny, huge or signed zero.
    g.fingers[0].dh(0, 3) = -0.0;
    g.fingers[0].dh(1, 2) = 1.0 / 3.0;
    g.fingers[0].dh(2, 2) = 5e-324;
    g.fingers[1].dh(1, 2) = std::numeric_limits<double>::max();
    g.fingers[1].dh(2, 2) = std::nextafter(0.1, 1.0);
    g.fingers[0].posture[0] = M_PI;
    g.fingers[0].posture[1] = 2.2250738585072014e-308;
    g.fingers[1].posture[2] = 36028797018963968.0;  // 2^55, printed without exponent
    g.torque_scale = std::nextafter(12.5, 0.0);
    g.contacts[1].friction = std::exp(-1.0);
    g.contacts[1].cone_reference = Eigen::Vector3d(std::sqrt(2.0), -1e-17, 1);
    const std::string text = tgq::to_json(g);
    const tgq::Grasp back = tgq::parse_grasp(text, "json");
    require_same(g, back);
    CHECK(std::signbit(back.fingers[0].dh(0, 3)));
    CHECK(tgq::to_json(back) == text);
}

TEST_CASE("to_json refuses an invalid grasp", "[grasp_io]") {
    tgq::Grasp g = tgq::read_grasp(kDir + "valid_two_finger.json");
    g.fingers[0].posture[0] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH(tgq::to_json(g), "fingers[0].posture[0]: expected a finite number, got nan");
}

TEST_CASE("syntax errors come from the parser, in one line", "[grasp_io]") {
    std::string field;
    std::string msg = error_of("{\"format\": tru}", "json", &field);
    CHECK(field == "file");
    CHECK(msg.rfind("file: expected valid JSON, got parse error at line 1, column ", 0) == 0);
    CHECK(msg.find('\n') == std::string::npos);
    CHECK(msg.find("json.exception") == std::string::npos);
    CHECK(error_of("", "json").rfind("file: expected valid JSON, got ", 0) == 0);

    msg = error_of("format = \"tgq-grasp/1\"\n[grasp]\ntorque_scale = \n", "toml", &field);
    CHECK(field == "file");
    CHECK(msg.rfind("file: expected valid TOML, got ", 0) == 0);
    CHECK(msg.find("(line 3") != std::string::npos);
    CHECK(msg.find('\n') == std::string::npos);
    msg = error_of("a = 1\na = 2\n", "toml");
    CHECK(msg.rfind("file: expected valid TOML, got ", 0) == 0);
    CHECK(msg.find("(line 2") != std::string::npos);
}

TEST_CASE("a number beyond the double range is refused where it stands", "[grasp_io][hostile]") {
    // The parsers read such a literal as infinity, or (TOML integers) as the 64-bit bound;
    // the message names the field, the line and the column, and cuts a long literal short.
    std::string field;
    CHECK(error_of("{\"format\": \"tgq-grasp/1\",\n \"contacts\": [{\"friction\": 1e309}]}", "json", &field) ==
          "contacts[0].friction: expected a finite number, got 1e309 (line 2, column 28)");
    CHECK(field == "contacts[0].friction");
    const std::string digits = "1" + std::string(399, '0');
    CHECK(error_of("{\"fingers\": [{\"name\": \"a\", \"max_tensions\": [1, 2, " + digits + "]}]}", "json", &field) ==
          "fingers[0].max_tensions[2]: expected a finite number, got 1000000000000000... (400 characters) "
          "(line 1, column 51)");
    CHECK(field == "fingers[0].max_tensions[2]");
    CHECK(error_of("[-1e999]", "json") == "[0]: expected a finite number, got -1e999 (line 1, column 2)");
    // The largest double is a number like any other.
    json largest = valid_tree();
    largest["contacts"][0]["friction"] = std::numeric_limits<double>::max();
    CHECK_NOTHROW(tgq::parse_grasp(largest.dump(), "json"));

    const std::string toml = slurp(kDir + "valid_two_finger.toml");
    auto replaced = [&](const std::string& from, const std::string& to) {
        std::string t = toml;
        const auto at = t.find(from);
        REQUIRE(at != std::string::npos);
        t.replace(at, from.size(), to);
        return t;
    };
    auto line_of = [&](const std::string& from) {
        return std::to_string(1 + std::count(toml.begin(), toml.begin() + toml.find(from), '\n'));
    };
    CHECK(error_of(replaced("friction = 0.6", "friction = 1e309"), "toml", &field) ==
          "contacts[0].friction: expected a finite number, got 1e309 (line " + line_of("friction = 0.6") +
              ", column 12)");
    CHECK(field == "contacts[0].friction");
    CHECK(error_of(replaced("torque_scale = 12.5", "torque_scale = 99_999_999_999_999_999_999"), "toml", &field) ==
          "grasp.torque_scale: expected a finite number, got 99999999999999999999 (line " +
              line_of("torque_scale = 12.5") + ", column 16)");
    // The 64-bit bound itself and an explicit inf are not overflows (inf is refused by
    // validation as not finite, with its own message).
    CHECK_NOTHROW(tgq::parse_grasp(replaced("torque_scale = 12.5", "torque_scale = 9223372036854775807"), "toml"));
    CHECK(error_of(replaced("friction = 0.6", "friction = inf"), "toml") ==
          "contacts[0].friction: expected a finite number > 0, got inf");
}

TEST_CASE("a repeated JSON key is rejected", "[grasp_io]") {
    std::string text = valid_tree().dump(1);
    const std::string from = "\"friction\": 0.6,";
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), from + " \"friction\": 0.7,");
    CHECK(error_of(text, "json") ==
          "file: expected valid JSON without repeated keys, got the key \"friction\" twice in one object");
}

TEST_CASE("format key", "[grasp_io]") {
    CHECK(error_after([](json& j) { j["format"] = "tgq-grasp/2"; }) ==
          "format: expected \"tgq-grasp/1\", got \"tgq-grasp/2\"");
    CHECK(error_after([](json& j) { j["format"] = 1; }) == "format: expected \"tgq-grasp/1\", got 1");
    CHECK(error_after([](json& j) { j.erase("format"); }) ==
          "format: expected \"tgq-grasp/1\", got nothing (missing key)");
    CHECK(error_of("[1, 2]", "json") == "file: expected a table (JSON object) at the top level, got [1,2]");
}

TEST_CASE("missing keys", "[grasp_io]") {
    const std::string missing = ", got nothing (missing key)";
    CHECK(error_after([](json& j) { j["fingers"][0].erase("dh"); }) ==
          "fingers[0].dh: expected n rows of [a, alpha, d, theta_offset]" + missing);
    CHECK(error_after([](json& j) { j["fingers"][1].erase("name"); }) ==
          "fingers[1].name: expected a string (the finger's unique name)" + missing);
    CHECK(error_after([](json& j) { j["fingers"][1].erase("base"); }) ==
          "fingers[1].base: expected 4 rows of 4 numbers (a homogeneous pose)" + missing);
    CHECK(error_after([](json& j) { j["fingers"][0].erase("posture"); }) ==
          "fingers[0].posture: expected n numbers (joint angles, one per dh row)" + missing);
    CHECK(error_after([](json& j) { j["fingers"][0].erase("moment_arms"); }) ==
          "fingers[0].moment_arms: expected n rows of l numbers (moment arms, one row per joint)" + missing);
    CHECK(error_after([](json& j) { j["fingers"][0].erase("max_tensions"); }) ==
          "fingers[0].max_tensions: expected l numbers >= 0 (one per tendon)" + missing);
    CHECK(error_after([](json& j) { j["contacts"][1].erase("normal"); }) ==
          "contacts[1].normal: expected 3 numbers" + missing);
    CHECK(error_after([](json& j) { j["contacts"][1].erase("finger"); }) ==
          "contacts[1].finger: expected a string (the name of a finger)" + missing);
    CHECK(error_after([](json& j) { j["contacts"][0].erase("friction"); }) ==
          "contacts[0].friction: expected a number > 0" + missing);
    CHECK(error_after([](json& j) { j.erase("grasp"); }) ==
          "grasp: expected a table with torque_scale or characteristic_length" + missing);
    CHECK(error_after([](json& j) { j.erase("fingers"); }) == "fingers: expected an array of finger tables" + missing);
    CHECK(error_after([](json& j) { j.erase("contacts"); }) ==
          "contacts: expected an array of contact tables" + missing);
    // Optional keys take their documented defaults.
    json j = valid_tree();
    j["contacts"][0].erase("cone_edges");
    j["contacts"][0].erase("torsional_friction");
    j["fingers"][0].erase("min_tensions");
    j["fingers"][1].erase("coupling");
    j["grasp"].erase("torque_origin");
    const tgq::Grasp g = tgq::parse_grasp(j.dump(), "json");
    CHECK(g.contacts[0].cone_edges == 8);
    CHECK(g.contacts[0].torsional_friction == 0);
    CHECK(g.fingers[0].min_tensions.size() == 0);
    CHECK(g.fingers[1].coupling.size() == 0);
    CHECK(g.torque_origin == Eigen::Vector3d::Zero());
}

TEST_CASE("wrong types", "[grasp_io]") {
    CHECK(error_after([](json& j) { j["grasp"]["torque_scale"] = "abc"; }) ==
          "grasp.torque_scale: expected a number, got \"abc\"");
    CHECK(error_after([](json& j) { j["grasp"]["torque_scale"] = true; }) ==
          "grasp.torque_scale: expected a number, got true");
    CHECK(error_after([](json& j) { j["fingers"][0]["posture"][1] = "x"; }) ==
          "fingers[0].posture[1]: expected a number, got \"x\"");
    CHECK(error_after([](json& j) { j["fingers"][0]["posture"] = 0.5; }) ==
          "fingers[0].posture: expected n numbers (joint angles, one per dh row), got 0.5");
    CHECK(error_after([](json& j) { j["fingers"][1]["name"] = 7; }) ==
          "fingers[1].name: expected a string (the finger's unique name), got 7");
    CHECK(error_after([](json& j) { j["contacts"][0]["finger"] = json::array({"index"}); }) ==
          "contacts[0].finger: expected a string (the name of a finger), got [\"index\"]");
    CHECK(error_after([](json& j) { j["contacts"][0]["friction"] = nullptr; }) ==
          "contacts[0].friction: expected a number, got null");
    CHECK(error_after([](json& j) { j["fingers"][0]["moment_arms"][2][0] = json::object(); }) ==
          "fingers[0].moment_arms[2][0]: expected a number, got {}");
    CHECK(error_after([](json& j) { j["fingers"] = json::object(); }) ==
          "fingers: expected an array of finger tables, got {}");
    CHECK(error_after([](json& j) { j["contacts"][1] = 3; }) == "contacts[1]: expected a contact table, got 3");
    CHECK(error_after([](json& j) { j["fingers"][0] = "index"; }) ==
          "fingers[0]: expected a finger table, got \"index\"");
    CHECK(error_after([](json& j) { j["grasp"] = 12.5; }) ==
          "grasp: expected a table with torque_scale or characteristic_length, got 12.5");
}

TEST_CASE("wrong shapes", "[grasp_io]") {
    CHECK(error_after([](json& j) { j["contacts"][1]["normal"] = {1, 0}; }) ==
          "contacts[1].normal: expected 3 numbers, got 2");
    CHECK(error_after([](json& j) { j["contacts"][1]["cone_reference"] = {1, 0, 0, 0}; }) ==
          "contacts[1].cone_reference: expected 3 numbers, got 4");
    CHECK(error_after([](json& j) { j["grasp"]["torque_origin"] = {0, 0}; }) ==
          "grasp.torque_origin: expected 3 numbers, got 2");
    CHECK(error_after([](json& j) { j["fingers"][0]["dh"][1] = {0.05, 0, 0}; }) ==
          "fingers[0].dh[1]: expected 4 numbers [a, alpha, d, theta_offset], got 3");
    CHECK(error_after([](json& j) { j["fingers"][0]["dh"][0] = 0.05; }) ==
          "fingers[0].dh[0]: expected 4 numbers [a, alpha, d, theta_offset], got 0.05");
    CHECK(error_after([](json& j) { j["fingers"][0]["moment_arms"][1] = {0.01, 0.01, 0.01}; }) ==
          "fingers[0].moment_arms[1]: expected 4 numbers (as many as row 0), got 3");
    CHECK(error_after([](json& j) { j["fingers"][0]["moment_arms"] = {0.01, 0.01, 0.01}; }) ==
          "fingers[0].moment_arms[0]: expected an array of numbers (a matrix row), got 0.01");
    CHECK(error_after([](json& j) { j["fingers"][1]["base"].erase(3); }) ==
          "fingers[1].base: expected 4 rows of 4 numbers (a homogeneous pose), got 3 rows");
    CHECK(error_after([](json& j) { j["fingers"][1]["base"][2] = {0, 0, 1}; }) ==
          "fingers[1].base[2]: expected 4 numbers (a row of the pose), got 3");
    // Shapes that depend on other fields are validate()'s, with the same paths.
    CHECK(error_after([](json& j) { j["fingers"][1]["posture"] = {0.1, 0.2}; }) ==
          "fingers[1].posture: expected 3 numbers (one per dh row), got 2");
    CHECK(error_after([](json& j) { j["fingers"][0]["dh"] = json::array(); }) ==
          "fingers[0].dh: expected n >= 1 rows of [a, alpha, d, theta_offset], got 0 rows of 4 numbers");
    CHECK(error_after([](json& j) { j["contacts"] = json::array(); }) ==
          "contacts: expected at least one contact, got none");
}

TEST_CASE("values out of range are reported by validate", "[grasp_io]") {
    CHECK(error_after([](json& j) { j["fingers"][0]["max_tensions"][2] = -1; }) ==
          "fingers[0].max_tensions[2]: expected a finite number >= 0, got -1");
    CHECK(error_after([](json& j) { j["contacts"][1]["normal"] = {0, 0, 0}; }) ==
          "contacts[1].normal: expected a nonzero vector, got [0, 0, 0]");
    CHECK(error_after([](json& j) { j["contacts"][0]["finger"] = "pinky"; }) ==
          "contacts[0].finger: expected the name of a finger (one of \"index\", \"thumb\"), got \"pinky\"");
    CHECK(error_after([](json& j) { j["contacts"][0]["cone_edges"] = 2; }) ==
          "contacts[0].cone_edges: expected an integer >= 3, got 2");
    CHECK(error_after([](json& j) { j["grasp"]["torque_scale"] = 0; }) ==
          "grasp.torque_scale: expected a finite number > 0, got 0");
}

TEST_CASE("cone_edges must be an integer, other numbers may be integers", "[grasp_io]") {
    CHECK(error_after([](json& j) { j["contacts"][0]["cone_edges"] = 6.0; }) ==
          "contacts[0].cone_edges: expected an integer >= 3, got 6.0");
    CHECK(error_after([](json& j) { j["contacts"][0]["cone_edges"] = "6"; }) ==
          "contacts[0].cone_edges: expected an integer >= 3, got \"6\"");
    CHECK(error_after([](json& j) { j["contacts"][0]["cone_edges"] = 1LL << 40; }) ==
          "contacts[0].cone_edges: expected an integer >= 3, got 1099511627776");
    json j = valid_tree();
    j["contacts"][0]["friction"] = 1;
    j["grasp"]["torque_scale"] = 12;
    const tgq::Grasp g = tgq::parse_grasp(j.dump(), "json");
    CHECK(g.contacts[0].friction == 1.0);
    CHECK(g.torque_scale == 12.0);
}

TEST_CASE("unknown keys are named", "[grasp_io]") {
    std::string field;
    CHECK(error_after([](json& j) { j["contacts"][1]["frction"] = 0.5; }, &field) ==
          "contacts[1].frction: expected one of the keys \"finger\", \"normal\", \"friction\", \"cone_edges\", "
          "\"cone_reference\", \"torsional_friction\", got an unknown key");
    CHECK(field == "contacts[1].frction");
    // A misspelt required key is reported as the typo, not as missing.
    CHECK(error_after([](json& j) {
              j["fingers"][0]["postur"] = j["fingers"][0]["posture"];
              j["fingers"][0].erase("posture");
          }).rfind("fingers[0].postur: expected one of the keys \"name\", ", 0) == 0);
    CHECK(error_after([](json& j) { j["grasp"]["torque_scal"] = 1; }).rfind("grasp.torque_scal: expected one of", 0) ==
          0);
    CHECK(error_after([](json& j) { j["comment"] = "hi"; }) ==
          "comment: expected one of the keys \"format\", \"grasp\", \"fingers\", \"contacts\", got an unknown key");
}

TEST_CASE("torque_scale and characteristic_length", "[grasp_io]") {
    json j = valid_tree();
    j["grasp"].erase("torque_scale");
    j["grasp"]["characteristic_length"] = 0.08;
    CHECK(tgq::parse_grasp(j.dump(), "json").torque_scale == 1.0 / 0.08);
    // Both, agreeing: the stated torque_scale is used exactly.
    j["grasp"]["torque_scale"] = 12.500000000000002;
    CHECK(tgq::parse_grasp(j.dump(), "json").torque_scale == 12.500000000000002);
    j["grasp"]["torque_scale"] = 12.6;
    CHECK(error_of(j.dump(), "json").rfind("grasp.characteristic_length: expected 1/torque_scale = ", 0) == 0);
    CHECK(error_of(j.dump(), "json").find(" (within 1e-12 relative) when both are given, got 0.08") !=
          std::string::npos);
    j["grasp"].erase("torque_scale");
    j["grasp"]["characteristic_length"] = 0;
    CHECK(error_of(j.dump(), "json") ==
          "grasp.characteristic_length: expected a finite number > 0 whose inverse is finite and > 0, got 0");
    j["grasp"]["characteristic_length"] = 1e-320;  // 1/r overflows
    CHECK(error_of(j.dump(), "json").rfind("grasp.characteristic_length: expected a finite number > 0", 0) == 0);
    j["grasp"].erase("characteristic_length");
    CHECK(error_of(j.dump(), "json") ==
          "grasp.torque_scale: expected a number > 0 (or grasp.characteristic_length), got nothing (missing key)");
}

TEST_CASE("TOML specifics", "[grasp_io]") {
    const std::string valid = slurp(kDir + "valid_two_finger.toml");
    auto replaced = [&](const std::string& from, const std::string& to) {
        std::string t = valid;
        const auto at = t.find(from);
        REQUIRE(at != std::string::npos);
        t.replace(at, from.size(), to);
        return t;
    };
    CHECK(error_of(replaced("friction = 0.6", "friction = 1979-05-27"), "toml") ==
          "contacts[0].friction: expected a number, string, array or table, got a TOML date/time 1979-05-27");
    CHECK(error_of(replaced("friction = 0.6", "friction = nan"), "toml") ==
          "contacts[0].friction: expected a finite number > 0, got nan");
    CHECK(error_of(replaced("cone_edges = 6", "cone_edges = 6.0"), "toml") ==
          "contacts[0].cone_edges: expected an integer >= 3, got 6.0");
    CHECK(error_of(replaced("normal = [1, 0, 0.1]", "normal = [1, 0]"), "toml") ==
          "contacts[0].normal: expected 3 numbers, got 2");
    CHECK(error_of(replaced("torque_scale = 12.5", "torque_scale = \"abc\""), "toml") ==
          "grasp.torque_scale: expected a number, got \"abc\"");
    CHECK(error_of(replaced("posture = [0.2, 0.6, 0.5]", "postures = [0.2, 0.6, 0.5]"), "toml")
              .rfind("fingers[0].postures: expected one of the keys", 0) == 0);
    CHECK(error_of(replaced("[grasp]", "[grasp]\nlength = 1"), "toml").rfind("grasp.length: expected one of", 0) == 0);
    CHECK(error_of("", "toml") == "format: expected \"tgq-grasp/1\", got nothing (missing key)");
}

TEST_CASE("read_grasp: extensions and unreadable files", "[grasp_io]") {
    CHECK_THROWS_WITH(tgq::read_grasp(kDir + "valid_two_finger.yaml"),
                      "file: expected a .json or .toml file, got " + kDir + "valid_two_finger.yaml");
    CHECK_THROWS_WITH(tgq::read_grasp(kDir + "no_such_file.json"),
                      "file: expected a readable file, got " + kDir + "no_such_file.json");
    const auto dir = std::filesystem::temp_directory_path() / "tgq_test_grasp_io_dir.json";
    std::filesystem::create_directories(dir);
    CHECK_THROWS_WITH(tgq::read_grasp(dir.string()), "file: expected a readable file, got " + dir.string());
    std::filesystem::remove(dir);
    CHECK_THROWS_WITH(tgq::parse_grasp("{}", "yaml"), "parse_grasp(format): expected \"json\" or \"toml\", got \"yaml\"");
}

TEST_CASE("nesting deeper than 64 levels is refused before parsing, not a stack overflow", "[grasp_io][hostile]") {
    const std::string deep = std::string(200000, '[') + std::string(200000, ']');
    std::string field;
    CHECK_THAT(error_of(deep, "json", &field), Catch::Contains("nested at most 64 deep"));
    CHECK(field == "file");
    CHECK_THAT(error_of("a = " + deep + "\n", "toml", &field), Catch::Contains("nested at most 64 deep"));
    CHECK(field == "file");
    std::string tables;
    for (int i = 0; i < 100000; ++i) tables += "{b = ";
    CHECK_THAT(error_of("a = " + tables + "1" + std::string(100000, '}') + "\n", "toml"),
               Catch::Contains("nested at most 64 deep"));
    // 64 levels (the top-level table counts in both formats) pass this check.
    const std::string inner = std::string(63, '[') + std::string(63, ']');
    CHECK_THAT(error_of("{\"x\": " + inner + "}", "json"), Catch::StartsWith("x: expected one of the keys"));
    CHECK_THAT(error_of("x = " + inner + "\n", "toml"), Catch::StartsWith("x: expected one of the keys"));
    CHECK_THAT(error_of("x = [" + inner + "]\n", "toml"), Catch::Contains("nested at most 64 deep"));
}

TEST_CASE("TOML dotted keys are bounded like brackets", "[grasp_io][hostile]") {
    std::string key = "a";
    for (int i = 0; i < 200000; ++i) key += ".a";
    CHECK_THAT(error_of(key + " = 1\n", "toml"), Catch::Contains("dotted keys of at most 64 parts"));
    CHECK_THAT(error_of("[" + key + "]\n", "toml"), Catch::Contains("dotted keys of at most 64 parts"));
    // Decimal points and dots inside strings and comments are no keys.
    CHECK_THAT(error_of("x = [1.5, 2.5, 3.5]  # a.b.c.d\ny = \"" + key + "\"\n", "toml"),
               Catch::StartsWith("x: expected one of the keys"));
}

TEST_CASE("text that is not UTF-8 is refused with the byte and its place", "[grasp_io][hostile]") {
    std::string field;
    CHECK(error_of("{\"format\":\n \"tgq\xe9\"}", "json", &field) ==
          "file: expected UTF-8 text, got the byte 0xE9 at line 2, column 6, which is not UTF-8 (a binary file?)");
    CHECK(field == "file");
    CHECK_THAT(error_of("format = \"\xc0\xaf\"", "toml"), Catch::Contains("0xC0 at line 1, column 11"));
    CHECK_THAT(error_of("{\"\xed\xa0\x80\": 1}", "json"), Catch::Contains("0xED"));      // a UTF-16 surrogate
    CHECK_THAT(error_of("{\"\xf4\x90\x80\x80\": 1}", "json"), Catch::Contains("0xF4"));  // past U+10FFFF
    CHECK_THAT(error_of("{\"a\": \"\xe2\x82", "json"), Catch::Contains("0xE2"));        // cut short
    // A syntax error right at a multi-byte character: the parser's quote of what it read
    // stops inside the character, and the message must still be UTF-8 (it was not, and Python
    // raised UnicodeDecodeError instead of tgq.InvalidInputError).
    const std::string cut = error_of("[0\xd2\x9f]", "json");
    CHECK_THAT(cut, Catch::StartsWith("file: expected valid JSON, got "));
    CHECK_THAT(cut, Catch::Contains("\\xd2"));
    // Valid multi-byte text passes this check and fails later for what it says.
    CHECK_THAT(error_of("{\"pr\xc3\xa9" "cis\": 1}", "json"), Catch::StartsWith("pr\xc3\xa9" "cis: expected one of"));
}

TEST_CASE("keys and names with control characters keep the message whole", "[grasp_io][hostile]") {
    const std::string nul("a\0b", 3);
    const std::string msg = error_after([&](json& j) { j[nul] = 1; });
    CHECK(std::strlen(msg.c_str()) == msg.size());
    CHECK_THAT(msg, Catch::StartsWith("\"a\\u0000b\": expected one of the keys"));
    const std::string named = error_after([&](json& j) { j["contacts"][0]["finger"] = nul; });
    CHECK(std::strlen(named.c_str()) == named.size());
    CHECK_THAT(named, Catch::EndsWith("got \"a\\u0000b\""));
}

TEST_CASE("read_grasp shows a file name that is not UTF-8 with \\x escapes", "[grasp_io][hostile]") {
    try {
        tgq::read_grasp("/nonexistent/\xff\xfe.json");
        FAIL("read a file that does not exist");
    } catch (const tgq::InvalidInput& e) {
        CHECK(std::string(e.what()) == "file: expected a readable file, got /nonexistent/\\xff\\xfe.json");
    }
}

TEST_CASE("size fields have limits that name the field", "[grasp_io][hostile]") {
    std::string field;
    CHECK(error_after([](json& j) { j["contacts"][1]["cone_edges"] = 2147483647; }, &field) ==
          "contacts[1].cone_edges: expected an integer <= 128, got 2147483647");
    CHECK(field == "contacts[1].cone_edges");
    CHECK_NOTHROW(tgq::parse_grasp([] { json j = valid_tree(); j["contacts"][1]["cone_edges"] = 128; return j.dump(); }(),
                                   "json"));
    CHECK(error_after([](json& j) {
              json& f = j["fingers"][0];
              const json row = f["dh"][0];
              for (int i = 0; i < 70; ++i) f["dh"].push_back(row);
          }) == "fingers[0].dh: expected at most 64 rows (joints), got " +
                    std::to_string(70 + valid_tree()["fingers"][0]["dh"].size()) + " rows");
    CHECK(error_after([](json& j) {
              const json f = j["fingers"][0];
              j["fingers"] = json::array();
              for (int i = 0; i < 10001; ++i) {
                  json g = f;
                  g["name"] = "f" + std::to_string(i);
                  j["fingers"].push_back(g);
              }
          }) == "fingers: expected at most 10000 fingers, got 10001");
}
