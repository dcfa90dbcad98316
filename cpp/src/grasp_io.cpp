// Reading and writing `tgq-grasp/1` and `/2` files. TOML is first converted to the
// same JSON value tree, so one structural reader serves both formats and
// both report identical field paths. The reader only checks structure (keys,
// types, array nesting); ranges and shapes that depend on other fields are
// left to tgq::validate, which runs on every parsed grasp.
#include "tgq/grasp_io.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml.hpp>

#include "tgq/errors.hpp"

namespace tgq {

namespace {

using json = nlohmann::json;

constexpr const char* kFormat = "tgq-grasp/1";
constexpr const char* kFormat2 = "tgq-grasp/2";

// When a file gives both torque_scale and characteristic_length they must
// describe the same lambda; this much relative slack admits a value written
// as 1/r with 16-17 digits and nothing a user could mean differently.
constexpr double kScaleAgreement = 1e-12;  // keep the message in parse_scaling in step

const std::string kMissing = "nothing (missing key)";

// Deepest array/table nesting a file may have. A grasp file needs 5 (the
// top-level table, fingers, a finger, its dh, a row); toml11 parses nested
// arrays by recursion and the tree conversion below recurses too, so without
// a limit a file of 200,000 nested brackets overflows the stack (a segfault).
// 64 is far above any real file and far below the stack.
constexpr int kMaxNesting = 64;  // docs/limits.md

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string idx(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// What arrived, as the user would recognise it, cut short so one wrong
// 10,000-element array does not flood the terminal.
std::string describe(const json& v) {
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    constexpr std::size_t kMax = 80;
    if (s.size() > kMax) s = s.substr(0, kMax - 3) + "...";
    return s;
}

// A key as a field path shows it: as written, unless it holds characters a
// one-line message cannot carry (control characters, a NUL that would cut the
// message short) or is very long; then as an escaped, shortened JSON string.
std::string key_text(const std::string& key) {
    const bool plain = key.size() <= 80 && std::none_of(key.begin(), key.end(), [](char ch) {
                           return static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F;
                       });
    return plain ? key : describe(json(key));
}

std::string key_list(std::initializer_list<const char*> keys) {
    std::string s;
    for (const char* k : keys) s += (s.empty() ? "" : ", ") + std::string("\"") + k + "\"";
    return s;
}

// Unknown keys are checked before anything else in a table: a misspelt
// required key is then reported as the typo it is, not as a missing key.
void check_keys(const json& obj, const std::string& path, std::initializer_list<const char*> allowed) {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        const bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return it.key() == k; });
        if (!known) throw InvalidInput(join(path, key_text(it.key())), "one of the keys " + key_list(allowed), "an unknown key");
    }
}

const json* find(const json& obj, const char* key) {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

const json& require(const json& obj, const std::string& path, const char* key, const std::string& expected) {
    const json* v = find(obj, key);
    if (!v) throw InvalidInput(join(path, key), expected, kMissing);
    return *v;
}

const json& table(const json& v, const std::string& path, const std::string& expected) {
    if (!v.is_object()) throw InvalidInput(path, expected, describe(v));
    return v;
}

// Integers are numbers too (JSON writers and people drop the ".0").
double number(const json& v, const std::string& path) {
    if (!v.is_number()) throw InvalidInput(path, "a number", describe(v));
    return v.get<double>();
}

std::string string(const json& v, const std::string& path, const std::string& expected) {
    if (!v.is_string()) throw InvalidInput(path, expected, describe(v));
    return v.get<std::string>();
}

Eigen::VectorXd vector(const json& v, const std::string& path, const std::string& expected) {
    if (!v.is_array()) throw InvalidInput(path, expected, describe(v));
    Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<Eigen::Index>(i)] = number(v[i], idx(path, i));
    return out;
}

Eigen::Vector3d vector3(const json& v, const std::string& path) {
    const Eigen::VectorXd x = vector(v, path, "3 numbers");
    if (x.size() != 3) throw InvalidInput(path, "3 numbers", std::to_string(x.size()));
    return x;
}

// An array of rows. `cols` > 0 fixes the row length (DH rows, the base);
// otherwise every row must be as long as row 0.
Eigen::MatrixXd matrix(const json& v, const std::string& path, const std::string& expected, int cols = -1,
                       const std::string& row_expected = "") {
    if (!v.is_array()) throw InvalidInput(path, expected, describe(v));
    const std::size_t rows = v.size();
    std::size_t width = cols > 0 ? static_cast<std::size_t>(cols) : 0;
    if (cols <= 0 && rows > 0 && v[0].is_array()) width = v[0].size();
    Eigen::MatrixXd out(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(width));
    for (std::size_t i = 0; i < rows; ++i) {
        const std::string rpath = idx(path, i);
        const std::string rexp = cols > 0 ? row_expected
                                 : i == 0 ? "an array of numbers (a matrix row)"
                                          : std::to_string(width) + " numbers (as many as row 0)";
        if (!v[i].is_array()) throw InvalidInput(rpath, rexp, describe(v[i]));
        if (v[i].size() != width) throw InvalidInput(rpath, rexp, std::to_string(v[i].size()));
        for (std::size_t j = 0; j < width; ++j)
            out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = number(v[i][j], idx(rpath, j));
    }
    return out;
}

// A `/2` key in a `/1` file is refused by name: the file would otherwise
// mean something else to a `/1` reader.
void require_version(const json& v, const std::string& path, const char* key, int version) {
    if (version < 2 && find(v, key))
        throw InvalidInput(join(path, key), "no such key in a tgq-grasp/1 file (it needs format tgq-grasp/2)",
                           describe(*find(v, key)));
}

Finger parse_finger(const json& v, const std::string& path, int version) {
    table(v, path, "a finger table");
    check_keys(v, path,
               {"name", "base", "dh", "posture", "moment_arms", "max_tensions", "min_tensions", "coupling", "parent",
                "shared_moment_arms"});
    require_version(v, path, "parent", version);
    require_version(v, path, "shared_moment_arms", version);
    Finger f;
    f.name = string(require(v, path, "name", "a string (the finger's unique name)"), join(path, "name"),
                    "a string (the finger's unique name)");

    // The spec marks only min_tensions and coupling as optional, so a file
    // must state its base pose; Finger's identity default serves C++ and
    // Python callers only.
    const std::string base_exp = "4 rows of 4 numbers (a homogeneous pose)";
    const Eigen::MatrixXd base =
        matrix(require(v, path, "base", base_exp), join(path, "base"), base_exp, 4, "4 numbers (a row of the pose)");
    if (base.rows() != 4) throw InvalidInput(join(path, "base"), base_exp, std::to_string(base.rows()) + " rows");
    f.base = base;

    const std::string dh_exp = "n rows of [a, alpha, d, theta_offset]";
    f.dh = matrix(require(v, path, "dh", dh_exp), join(path, "dh"), dh_exp, 4, "4 numbers [a, alpha, d, theta_offset]");
    const std::string post_exp = "n numbers (joint angles, one per dh row)";
    f.posture = vector(require(v, path, "posture", post_exp), join(path, "posture"), post_exp);
    const std::string arms_exp = "n rows of l numbers (moment arms, one row per joint)";
    f.moment_arms = matrix(require(v, path, "moment_arms", arms_exp), join(path, "moment_arms"), arms_exp);
    const std::string max_exp = "l numbers >= 0 (one per tendon)";
    f.max_tensions = vector(require(v, path, "max_tensions", max_exp), join(path, "max_tensions"), max_exp);
    if (const json* m = find(v, "min_tensions"))
        f.min_tensions = vector(*m, join(path, "min_tensions"), "l numbers >= 0 (one per tendon)");
    if (const json* c = find(v, "coupling"))
        f.coupling = matrix(*c, join(path, "coupling"), "n rows of k numbers (q = C q_independent)");
    if (const json* p = find(v, "parent"))
        f.parent = string(*p, join(path, "parent"), "a string (the name of another finger)");
    if (const json* s = find(v, "shared_moment_arms")) {
        const std::string spath = join(path, "shared_moment_arms");
        table(*s, spath, "a table of tendon name -> n numbers");
        for (auto it = s->begin(); it != s->end(); ++it)
            f.shared_moment_arms[it.key()] =
                vector(it.value(), join(spath, key_text(it.key())), "n numbers (one per dh row)");
    }
    return f;
}

Tendon parse_tendon(const json& v, const std::string& path) {
    table(v, path, "a tendon table");
    check_keys(v, path, {"name", "max_tension", "min_tension"});
    Tendon t;
    const std::string name_exp = "a string (the tendon's unique name)";
    t.name = string(require(v, path, "name", name_exp), join(path, "name"), name_exp);
    t.max_tension = number(require(v, path, "max_tension", "a number >= 0"), join(path, "max_tension"));
    if (const json* m = find(v, "min_tension")) t.min_tension = number(*m, join(path, "min_tension"));
    return t;
}

// An integer that fits an int, else InvalidInput(path, expected).
int integer(const json& k, const std::string& path, const std::string& expected) {
    const bool in_range = (k.is_number_integer() && k.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                           k.get<std::int64_t>() <= std::numeric_limits<int>::max()) ||
                          (k.is_number_unsigned() && k.get<std::uint64_t>() <= std::numeric_limits<int>::max());
    if (!in_range) throw InvalidInput(path, expected, describe(k));
    return k.get<int>();
}

Contact parse_contact(const json& v, const std::string& path, int version) {
    table(v, path, "a contact table");
    check_keys(v, path,
               {"finger", "normal", "friction", "cone_edges", "cone_reference", "torsional_friction", "link", "point"});
    require_version(v, path, "link", version);
    require_version(v, path, "point", version);
    Contact c;
    const std::string finger_exp = "a string (the name of a finger)";
    c.finger = string(require(v, path, "finger", finger_exp), join(path, "finger"), finger_exp);
    c.normal = vector3(require(v, path, "normal", "3 numbers"), join(path, "normal"));
    // Friction has no default in the spec: a silently assumed mu would change
    // the quality of every grasp that forgot it.
    c.friction = number(require(v, path, "friction", "a number > 0"), join(path, "friction"));
    if (const json* k = find(v, "cone_edges")) c.cone_edges = integer(*k, join(path, "cone_edges"), "an integer >= 3");
    if (const json* k = find(v, "link")) {
        c.link = integer(*k, join(path, "link"), "an integer 0 ... n (a frame of the finger)");
        // -1 is the in-memory "fingertip"; a file says n for that.
        if (c.link < 0) throw InvalidInput(join(path, "link"), "an integer 0 ... n (a frame of the finger)", describe(*k));
    }
    if (const json* p = find(v, "point")) c.point = vector3(*p, join(path, "point"));
    if (const json* r = find(v, "cone_reference")) {
        c.cone_reference = vector3(*r, join(path, "cone_reference"));
        c.has_cone_reference = true;
    }
    if (const json* t = find(v, "torsional_friction"))
        c.torsional_friction = number(*t, join(path, "torsional_friction"));
    return c;
}

void parse_scaling(const json& v, Grasp& g) {
    const std::string path = "grasp";
    check_keys(v, path, {"torque_origin", "torque_scale", "characteristic_length"});
    if (const json* o = find(v, "torque_origin")) g.torque_origin = vector3(*o, "grasp.torque_origin");
    const json* ts = find(v, "torque_scale");
    const json* cl = find(v, "characteristic_length");
    if (!ts && !cl)
        throw InvalidInput("grasp.torque_scale", "a number > 0 (or grasp.characteristic_length)", kMissing);
    if (ts) g.torque_scale = number(*ts, "grasp.torque_scale");
    if (!cl) return;
    const double r = number(*cl, "grasp.characteristic_length");
    // lambda = 1/r must itself be a usable scale, so a subnormal or huge r is
    // reported here, against the key the user actually wrote.
    if (!std::isfinite(r) || !(r > 0) || !std::isfinite(1.0 / r) || !(1.0 / r > 0))
        throw InvalidInput("grasp.characteristic_length", "a finite number > 0 whose inverse is finite and > 0",
                           describe(*cl));
    if (!ts) {
        g.torque_scale = 1.0 / r;
        return;
    }
    // Both given: accepted only if they agree, and then torque_scale is the
    // value used (it is the one the file states exactly).
    if (std::isfinite(g.torque_scale) &&
        std::abs(g.torque_scale - 1.0 / r) <= kScaleAgreement * std::abs(g.torque_scale))
        return;
    std::ostringstream exp;
    exp.precision(17);
    exp << "1/torque_scale = " << 1.0 / g.torque_scale << " (within 1e-12 relative) when both are given";
    throw InvalidInput("grasp.characteristic_length", exp.str(), describe(*cl));
}

Grasp from_tree(const json& root) {
    if (!root.is_object()) throw InvalidInput("file", "a table (JSON object) at the top level", describe(root));
    check_keys(root, "", {"format", "grasp", "fingers", "contacts", "tendons"});

    const std::string fmt_exp = std::string("\"") + kFormat + "\" or \"" + kFormat2 + "\"";
    const json& fmt = require(root, "", "format", fmt_exp);
    if (!fmt.is_string() || (fmt.get<std::string>() != kFormat && fmt.get<std::string>() != kFormat2))
        throw InvalidInput("format", fmt_exp, describe(fmt));

    Grasp g;
    g.format_version = fmt.get<std::string>() == kFormat2 ? 2 : 1;
    const int version = g.format_version;
    const std::string grasp_exp = "a table with torque_scale or characteristic_length";
    parse_scaling(table(require(root, "", "grasp", grasp_exp), "grasp", grasp_exp), g);

    const std::string fingers_exp = "an array of finger tables";
    const json& fingers = require(root, "", "fingers", fingers_exp);
    if (!fingers.is_array()) throw InvalidInput("fingers", fingers_exp, describe(fingers));
    for (std::size_t i = 0; i < fingers.size(); ++i)
        g.fingers.push_back(parse_finger(fingers[i], idx("fingers", i), version));

    const std::string contacts_exp = "an array of contact tables";
    const json& contacts = require(root, "", "contacts", contacts_exp);
    if (!contacts.is_array()) throw InvalidInput("contacts", contacts_exp, describe(contacts));
    for (std::size_t i = 0; i < contacts.size(); ++i)
        g.contacts.push_back(parse_contact(contacts[i], idx("contacts", i), version));

    require_version(root, "", "tendons", version);
    if (const json* t = find(root, "tendons")) {
        if (!t->is_array()) throw InvalidInput("tendons", "an array of tendon tables", describe(*t));
        for (std::size_t i = 0; i < t->size(); ++i) g.tendons.push_back(parse_tendon((*t)[i], idx("tendons", i)));
    }

    validate(g);
    return g;
}

// nlohmann's messages start with a "[json.exception.parse_error.101] " tag
// that means nothing to a user.
std::string strip_json_tag(const std::string& what) {
    if (!what.empty() && what[0] == '[') {
        const auto end = what.find("] ");
        if (end != std::string::npos) return what.substr(end + 2);
    }
    return what;
}

// Length of the UTF-8 sequence that starts at text[i], 0 if none does
// (overlong forms, UTF-16 surrogates and code points past U+10FFFF are not
// UTF-8 either).
std::size_t utf8_length(const std::string& text, std::size_t i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || i + len > text.size()) return 0;
    for (std::size_t j = 1; j < len; ++j)
        if ((static_cast<unsigned char>(text[i + j]) >> 6) != 0x2) return 0;
    if (len == 1) return 1;
    const auto c1 = static_cast<unsigned char>(text[i + 1]);
    const bool bad = c == 0xC0 || c == 0xC1 || (c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 >= 0xA0) ||
                     (c == 0xF0 && c1 < 0x90) || c > 0xF4 || (c == 0xF4 && c1 >= 0x90);
    return bad ? 0 : len;
}

std::string hex_byte(char ch) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(ch));
    return hex;
}

// Bytes that are not UTF-8 would end up in error messages (an unknown key,
// a bad literal), which Python cannot decode; both formats are UTF-8 by
// definition, so reject such text first, saying where the bad byte is.
void require_utf8(const std::string& text) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < text.size();) {
        const std::size_t len = utf8_length(text, i);
        if (len == 0)
            throw InvalidInput("file", "UTF-8 text",
                               "the byte " + hex_byte(text[i]) + " at line " + std::to_string(line) + ", column " +
                                   std::to_string(column) + ", which is not UTF-8 (a binary file?)");
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
        i += len;
    }
}

// Text as a message can carry it: bytes that are not UTF-8 (in a Linux file
// name, or a parser's quote of a partly read character) are written as \xNN.
std::string printable(const std::string& name) {
    std::string out;
    for (std::size_t i = 0; i < name.size();) {
        const std::size_t len = utf8_length(name, i);
        if (len == 0) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(name[i]));
            out += hex;
            ++i;
        } else {
            out += name.substr(i, len);
            i += len;
        }
    }
    return out;
}

[[noreturn]] void too_deep(std::size_t line) {
    throw InvalidInput("file", "arrays and tables nested at most " + std::to_string(kMaxNesting) + " deep",
                       "deeper nesting at line " + std::to_string(line));
}

// TOML's bracket depth outside strings and comments, checked before toml11
// sees the text (see kMaxNesting). The depth starts at 1, the implicit
// top-level table, so that both formats count the levels of the same tree.
// Table headers ([a], [[a]]) count as one or two levels on their line, which
// only makes the count an upper bound of the value nesting. Dotted keys nest
// too (a.b.c = 1), without brackets, and toml11 took minutes on a key of
// 200,000 parts, so every run of dots between separators is bounded as well.
// The lexing follows TOML 1.0: basic strings with escapes, literal strings
// without, both in one-line and multi-line form, and comments from # to the
// end of the line.
void check_toml_nesting(const std::string& text) {
    int depth = 1, dots = 0;
    std::size_t line = 1;
    const std::size_t n = text.size();
    auto at = [&](std::size_t i, const char* s) { return text.compare(i, std::char_traits<char>::length(s), s) == 0; };
    for (std::size_t i = 0; i < n; ++i) {
        const char c = text[i];
        if (c == '\n') {
            ++line;
        } else if (c == '#') {
            while (i + 1 < n && text[i + 1] != '\n') ++i;
        } else if (c == '"' || c == '\'') {
            const bool multi = at(i, c == '"' ? "\"\"\"" : "'''");
            const bool escapes = c == '"';
            i += multi ? 3 : 1;
            for (; i < n; ++i) {
                if (text[i] == '\n') {
                    ++line;
                    if (!multi) break;  // an unterminated one-line string: the parser reports it
                } else if (escapes && text[i] == '\\') {
                    if (i + 1 < n && text[i + 1] == '\n') ++line;
                    ++i;
                } else if (text[i] == c && (!multi || at(i, c == '"' ? "\"\"\"" : "'''"))) {
                    if (multi) {
                        // Up to two quotes may end the content right before
                        // the closing three: skip the whole run.
                        while (i + 1 < n && text[i + 1] == c) ++i;
                    }
                    break;
                }
            }
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxNesting) too_deep(line);
        } else if (c == ']' || c == '}') {
            --depth;
        } else if (c == '.') {
            if (++dots > kMaxNesting)
                throw InvalidInput("file", "dotted keys of at most " + std::to_string(kMaxNesting) + " parts",
                                   "a longer one at line " + std::to_string(line));
            continue;  // a dot does not end a run of dots
        }
        // Keys, and so runs of dots, end at these; elsewhere (a number's
        // decimal point) a dot is one of a handful.
        if (c == '=' || c == ',' || c == '\n' || c == '[' || c == ']' || c == '{' || c == '}') dots = 0;
    }
}

// A number literal as a message shows it: whole when short, else its first
// digits and its length, so a 400-digit integer stays on one readable line.
std::string literal_text(const std::string& literal) {
    constexpr std::size_t kMax = 24;
    if (literal.size() <= kMax) return literal;
    return literal.substr(0, 16) + "... (" + std::to_string(literal.size()) + " characters)";
}

// Line and column (1-based, in characters) of the byte at `offset`.
std::string line_and_column(const std::string& text, std::size_t offset) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
            ++column;
        }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

// nlohmann reports a number beyond the double range with neither the field
// nor the place. This SAX pass retraces the parse up to that number, keeping
// the field path of the value being read, and keeps the parser's position.
class NumberOverflowLocator : public nlohmann::json_sax<json> {
public:
    std::string field = "file";
    std::string literal;
    std::size_t end = 0;  // byte offset just past the literal

    bool null() override { return value(); }
    bool boolean(bool) override { return value(); }
    bool number_integer(number_integer_t) override { return value(); }
    bool number_unsigned(number_unsigned_t) override { return value(); }
    bool number_float(number_float_t, const string_t&) override { return value(); }
    bool string(string_t&) override { return value(); }
    bool binary(binary_t&) override { return value(); }
    bool start_object(std::size_t) override { return open(false); }
    bool start_array(std::size_t) override { return open(true); }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }
    bool key(string_t& k) override {
        frames_.back().key = k;
        return true;
    }
    bool parse_error(std::size_t position, const std::string& last_token, const nlohmann::detail::exception&) override {
        field = here();
        literal = last_token;
        end = position;
        return false;
    }

private:
    struct Frame {
        bool array;
        std::size_t next = 0;
        std::string key;
    };
    std::vector<Frame> frames_;

    std::string here() const {
        std::string path;
        for (const Frame& f : frames_) path = f.array ? idx(path, f.next) : join(path, key_text(f.key));
        return path.empty() ? "file" : path;
    }
    bool value() {
        if (!frames_.empty() && frames_.back().array) ++frames_.back().next;
        return true;
    }
    bool open(bool array) {
        frames_.push_back(Frame{array, 0, {}});
        return true;
    }
    bool close() {
        frames_.pop_back();
        return value();
    }
};

[[noreturn]] void number_overflow(const std::string& text) {
    NumberOverflowLocator at;
    json::sax_parse(text, &at);
    const std::size_t start = at.end >= at.literal.size() ? at.end - at.literal.size() : 0;
    throw InvalidInput(at.field, "a finite number",
                       literal_text(at.literal) + " (" + line_and_column(text, start) + ")");
}

json parse_json_text(const std::string& text) {
    // JSON objects may legally repeat a key and nlohmann keeps the last one;
    // a grasp file with two "friction" entries is a mistake, so reject it.
    std::vector<std::set<std::string>> open_objects;
    // nlohmann's parser itself is iterative, but the tree it builds is
    // walked recursively later (by this reader and by dump), so the nesting
    // is bounded here, through the depth the parser reports.
    const json::parser_callback_t on_event = [&](int depth, json::parse_event_t event, json& parsed) {
        if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
            depth >= kMaxNesting)
            throw InvalidInput("file", "arrays and tables nested at most " + std::to_string(kMaxNesting) + " deep",
                               "deeper nesting");
        switch (event) {
        case json::parse_event_t::object_start: open_objects.emplace_back(); break;
        case json::parse_event_t::object_end: open_objects.pop_back(); break;
        case json::parse_event_t::key:
            if (!open_objects.back().insert(parsed.get<std::string>()).second)
                throw InvalidInput("file", "valid JSON without repeated keys",
                                   "the key " + json(parsed.get<std::string>()).dump() + " twice in one object");
            break;
        default: break;
        }
        return true;
    };
    try {
        return json::parse(text, on_event);
    } catch (const json::out_of_range& e) {
        if (e.id == 406) number_overflow(text);
        throw InvalidInput("file", "valid JSON", printable(strip_json_tag(e.what())));
    } catch (const json::exception& e) {
        // The parser quotes what it last read, which can end inside a
        // multi-byte character: keep the message UTF-8.
        throw InvalidInput("file", "valid JSON", printable(strip_json_tag(e.what())));
    }
}

// toml11 formats errors as several lines with source excerpts. Keep the
// headline and the innermost annotation with its line number.
std::string toml_one_line(const std::string& what) {
    std::istringstream in(what);
    std::string line, headline, note, note_line, prev_line_no;
    std::getline(in, headline);
    if (headline.rfind("[error] ", 0) == 0) headline = headline.substr(8);
    while (std::getline(in, line)) {
        const auto bar = line.find(" | ");
        if (bar == std::string::npos) continue;
        const std::string left = line.substr(0, bar);
        const auto digits = left.find_first_not_of(' ');
        const bool numbered = digits != std::string::npos &&
                              std::all_of(left.begin() + static_cast<long>(digits), left.end(),
                                          [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)) != 0; });
        if (numbered) {
            prev_line_no = left.substr(digits);
            continue;
        }
        const std::string right = line.substr(bar + 3);
        const auto mark = right.find_first_of("^~");
        if (mark == std::string::npos) continue;
        const auto text = right.find_first_not_of("^~- ", mark);
        note = text == std::string::npos ? "" : right.substr(text);
        note_line = prev_line_no;
    }
    if (!note_line.empty()) headline += " (line " + note_line + (note.empty() ? "" : ": " + note) + ")";
    return headline;
}

// toml11 reads a decimal integer beyond 64 bits as the nearest bound and a
// float beyond the double range as the largest double, silently; the literal
// in the source tells them apart from the bound itself.
void check_toml_number(const toml::value& v, const std::string& path) {
    const toml::source_location at = v.location();
    const std::size_t col = at.column() > 0 ? at.column() - 1 : 0;
    const std::string& line = at.line_str();
    if (col >= line.size()) return;  // no source text to go by
    std::string literal = line.substr(col, at.region());
    literal.erase(std::remove(literal.begin(), literal.end(), '_'), literal.end());
    bool overflow = false;
    if (v.is_integer()) {
        const bool hex_oct_bin = literal.find_first_of("xob") != std::string::npos;
        std::int64_t parsed = 0;
        const char* first = literal.data() + (literal.rfind('+', 0) == 0 ? 1 : 0);
        const auto res = std::from_chars(first, literal.data() + literal.size(), parsed);
        overflow = !hex_oct_bin && res.ec == std::errc::result_out_of_range;
    } else if (v.is_floating() && literal.find("inf") == std::string::npos &&
               literal.find("nan") == std::string::npos) {
        errno = 0;
        const double parsed = std::strtod(literal.c_str(), nullptr);
        overflow = errno == ERANGE && std::isinf(parsed);
    }
    if (!overflow) return;
    std::size_t column = 1;
    for (std::size_t i = 0; i < col; ++i)
        if ((static_cast<unsigned char>(line[i]) & 0xC0) != 0x80) ++column;
    throw InvalidInput(path.empty() ? "file" : path, "a finite number",
                       literal_text(literal) + " (line " + std::to_string(at.line()) + ", column " +
                           std::to_string(column) + ")");
}

json toml_to_tree(const toml::value& v, const std::string& path) {
    switch (v.type()) {
    case toml::value_t::boolean: return v.as_boolean();
    case toml::value_t::integer: check_toml_number(v, path); return static_cast<std::int64_t>(v.as_integer());
    case toml::value_t::floating: check_toml_number(v, path); return static_cast<double>(v.as_floating());
    case toml::value_t::string: return v.as_string().str;
    case toml::value_t::array: {
        json out = json::array();
        const auto& arr = v.as_array();
        for (std::size_t i = 0; i < arr.size(); ++i) out.push_back(toml_to_tree(arr[i], idx(path, i)));
        return out;
    }
    case toml::value_t::table: {
        json out = json::object();
        for (const auto& [key, item] : v.as_table()) out[key] = toml_to_tree(item, join(path, key));
        return out;
    }
    default:
        // Dates and times have no place in the format; reject them where
        // they stand instead of turning them into strings.
        throw InvalidInput(path.empty() ? "file" : path, "a number, string, array or table",
                           "a TOML date/time " + toml::format(v));
    }
}

json parse_toml_text(const std::string& text) {
    check_toml_nesting(text);
    toml::value root;
    try {
        std::istringstream in(text);
        root = toml::parse(in, "grasp.toml");
    } catch (const std::exception& e) {
        throw InvalidInput("file", "valid TOML", printable(toml_one_line(e.what())));
    }
    return toml_to_tree(root, "");
}

// Doubles with 17 significant digits read back to the same bits. to_chars is
// locale-independent, unlike printf, which a host program's setlocale could
// turn into "0,5".
std::string write_number(double x) {
    // "-0" would be read back as the integer 0 and lose the sign bit.
    if (x == 0 && std::signbit(x)) return "-0.0";
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
    return std::string(buf, res.ptr);
}

std::string write_vector(const Eigen::VectorXd& v) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + write_number(v[i]);
    return s + "]";
}

std::string write_matrix(const Eigen::MatrixXd& m, const std::string& indent) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < m.rows(); ++i)
        s += (i ? ",\n" : "\n") + indent + "  " + write_vector(m.row(i).transpose());
    return s + "\n" + indent + "]";
}

std::string write_string(const std::string& s) { return json(s).dump(); }

}  // namespace

Grasp parse_grasp(const std::string& text, const std::string& format) {
    if (format == "json" || format == "toml") require_utf8(text);
    if (format == "json") return from_tree(parse_json_text(text));
    if (format == "toml") return from_tree(parse_toml_text(text));
    throw InvalidInput("parse_grasp(format)", "\"json\" or \"toml\"", write_string(format));
}

Grasp read_grasp(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char ch) { return std::tolower(ch); });
    if (ext != ".json" && ext != ".toml") throw InvalidInput("file", "a .json or .toml file", printable(path));

    std::error_code ec;
    // A directory opens as a stream on Linux and only fails on read.
    if (!std::filesystem::is_regular_file(path, ec)) throw InvalidInput("file", "a readable file", printable(path));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InvalidInput("file", "a readable file", printable(path));
    std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (in.bad()) throw InvalidInput("file", "a readable file", printable(path));
    return parse_grasp(text, ext.substr(1));
}

std::string to_json(const Grasp& g) {
    // Writing an invalid grasp would produce a file parse_grasp rejects (or,
    // with NaN, not even JSON), so refuse early with the field path.
    validate(g);
    std::string s = "{\n";
    s += "  \"format\": " + write_string(g.format_version == 2 ? kFormat2 : kFormat) + ",\n";
    s += "  \"grasp\": {\n";
    s += "    \"torque_scale\": " + write_number(g.torque_scale) + ",\n";
    s += "    \"torque_origin\": " + write_vector(g.torque_origin) + "\n";
    s += "  },\n";
    s += "  \"fingers\": [";
    for (std::size_t i = 0; i < g.fingers.size(); ++i) {
        const Finger& f = g.fingers[i];
        const std::string in = "      ";
        s += i ? ",\n    {\n" : "\n    {\n";
        s += in + "\"name\": " + write_string(f.name) + ",\n";
        s += in + "\"base\": " + write_matrix(f.base, in) + ",\n";
        s += in + "\"dh\": " + write_matrix(f.dh, in) + ",\n";
        s += in + "\"posture\": " + write_vector(f.posture) + ",\n";
        s += in + "\"moment_arms\": " + write_matrix(f.moment_arms, in) + ",\n";
        s += in + "\"max_tensions\": " + write_vector(f.max_tensions);
        if (f.min_tensions.size() != 0) s += ",\n" + in + "\"min_tensions\": " + write_vector(f.min_tensions);
        if (f.coupling.size() != 0) s += ",\n" + in + "\"coupling\": " + write_matrix(f.coupling, in);
        if (!f.parent.empty()) s += ",\n" + in + "\"parent\": " + write_string(f.parent);
        if (!f.shared_moment_arms.empty()) {
            s += ",\n" + in + "\"shared_moment_arms\": {";
            bool first = true;
            for (const auto& [name, arms] : f.shared_moment_arms) {
                s += (first ? "\n" : ",\n") + in + "  " + write_string(name) + ": " + write_vector(arms);
                first = false;
            }
            s += "\n" + in + "}";
        }
        s += "\n    }";
    }
    s += "\n  ],\n";
    s += "  \"contacts\": [";
    for (std::size_t i = 0; i < g.contacts.size(); ++i) {
        const Contact& c = g.contacts[i];
        const std::string in = "      ";
        s += i ? ",\n    {\n" : "\n    {\n";
        s += in + "\"finger\": " + write_string(c.finger) + ",\n";
        s += in + "\"normal\": " + write_vector(c.normal) + ",\n";
        s += in + "\"friction\": " + write_number(c.friction) + ",\n";
        s += in + "\"cone_edges\": " + std::to_string(c.cone_edges) + ",\n";
        if (c.has_cone_reference) s += in + "\"cone_reference\": " + write_vector(c.cone_reference) + ",\n";
        if (c.link >= 0) s += in + "\"link\": " + std::to_string(c.link) + ",\n";
        if (c.point != Eigen::Vector3d::Zero()) s += in + "\"point\": " + write_vector(c.point) + ",\n";
        s += in + "\"torsional_friction\": " + write_number(c.torsional_friction) + "\n";
        s += "    }";
    }
    s += "\n  ]";
    if (!g.tendons.empty()) {
        s += ",\n  \"tendons\": [";
        for (std::size_t i = 0; i < g.tendons.size(); ++i) {
            const Tendon& t = g.tendons[i];
            s += (i ? ",\n    " : "\n    ") + std::string("{\"name\": ") + write_string(t.name) +
                 ", \"max_tension\": " + write_number(t.max_tension) + ", \"min_tension\": " +
                 write_number(t.min_tension) + "}";
        }
        s += "\n  ]";
    }
    s += "\n}\n";
    return s;
}

}  // namespace tgq
