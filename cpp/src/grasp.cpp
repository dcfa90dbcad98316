// Semantic checks of the grasp data model against the `tgq-grasp/1` and `/2`
// contracts.
// Everything downstream (kinematics, tendon model, cones, wrenches) assumes a
// grasp that passed validate(), so these checks are the only line of defence
// against NaN, wrong shapes and out-of-range values; they must name the exact
// field so that a user can fix the file or the Python call without a debugger.
#include "tgq/grasp.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>

#include "stages/unit_scale.hpp"
#include "tgq/errors.hpp"

namespace tgq {

namespace {

// Tolerance of the base rotation's orthonormality. Poses typed by hand with
// 16-17 digits, or composed from a few double rotations, stay far below it;
// anything above it is a real modelling mistake (a scaled or sheared frame).
constexpr double kOrthonormalTol = 1e-9;  // keep the message in validate_base in step

// Size limits (docs/limits.md has the measurements behind them). Each keeps
// one grasp's work bounded, so a mistyped count fails at once with the field
// named instead of running for hours. The tendon count has its own limit in
// the fingertip-force-set stage.
//
// Friction pyramid edges: every edge cuts the fingertip set, and the exact
// cut grows faster than linearly (two contacts: 0.5 s at 128 edges, 6 s at
// 256, 22 s at 512). 128 edges already approximate the cone to 3e-4
// relative (1 - cos(pi/128)), far finer than any friction coefficient is known.
constexpr int kMaxConeEdges = 128;
// Revolute joints per finger: a hand's finger has 3-7 (with the wrist); the
// kinematics cost O(n^2) and a longer chain is almost surely a wrong file.
constexpr Eigen::Index kMaxJoints = 64;
// Fingers, and so contacts (one finger each): parsing and validation cost
// O(fingers^2) through finger-name lookups, the float quality O(contacts)
// (8,000 contacts: 0.7 s to parse, 1.4 s for the quality).
constexpr std::size_t kMaxFingers = 10000;

// A cone reference within this angle (as sin) of the normal would make the
// tangent direction t-hat the quotient of two rounding errors: n x r is
// computed to within about 2^-53 |r|, so at sin 1e-9 t-hat is still good to
// 1e-7 relative, and it only fixes where the cone's first edge lies (the
// cone's shape does not depend on it). Pinned by test_grasp's cone
// reference case (3e-9 accepted, 3e-10 refused).
constexpr double kParallelTol = 1e-9;

std::string num(double x) {
    if (std::isnan(x)) return "nan";
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    // Shortest text that reads back to the same double: messages show what
    // the user wrote, not 17 digits of rounding noise.
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, res.ptr);
}

std::string vec(const Eigen::VectorXd& v) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
    return s + "]";
}

std::string mat(const Eigen::MatrixXd& m) {
    std::string s = "[";
    for (Eigen::Index i = 0; i < m.rows(); ++i) s += (i ? ", " : "") + vec(m.row(i).transpose());
    return s + "]";
}

std::string shape(const Eigen::MatrixXd& m) {
    return std::to_string(m.rows()) + (m.rows() == 1 ? " row of " : " rows of ") + std::to_string(m.cols()) +
           (m.cols() == 1 ? " number" : " numbers");
}

// A user's string in a message: quoted, with control characters escaped (a
// NUL would cut the message short where C strings carry it) and cut to 80
// characters, so that one odd name cannot flood or garble a one-line error.
std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (std::size_t i = 0; i < s.size() && i < 80; ++i) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c < 0x20 || c == 0x7F) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else {
            out += static_cast<char>(c);
        }
    }
    return out + (s.size() > 80 ? "...\"" : "\"");
}

std::string idx(const std::string& path, Eigen::Index i) { return path + "[" + std::to_string(i) + "]"; }

void require_finite(const Eigen::VectorXd& v, const std::string& path) {
    for (Eigen::Index i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i])) throw InvalidInput(idx(path, i), "a finite number", num(v[i]));
}

void require_finite(const Eigen::MatrixXd& m, const std::string& path) {
    for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j)
            if (!std::isfinite(m(i, j)))
                throw InvalidInput(idx(idx(path, i), j), "a finite number", num(m(i, j)));
}

void require_nonnegative(const Eigen::VectorXd& v, const std::string& path) {
    for (Eigen::Index i = 0; i < v.size(); ++i)
        if (!std::isfinite(v[i]) || v[i] < 0)
            throw InvalidInput(idx(path, i), "a finite number >= 0", num(v[i]));
}

void validate_base(const Eigen::Matrix4d& base, const std::string& path) {
    require_finite(Eigen::MatrixXd(base), path);
    const std::string expected = "an orthonormal rotation (R^T R = I within 1e-9) with last row [0 0 0 1]";
    const Eigen::Vector4d last = base.row(3).transpose();
    if (last != Eigen::Vector4d(0, 0, 0, 1)) throw InvalidInput(path, expected, "last row " + vec(last));
    const Eigen::Matrix3d r = base.topLeftCorner<3, 3>();
    const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(err <= kOrthonormalTol))
        throw InvalidInput(path, expected, mat(base) + " (max |R^T R - I| = " + num(err) + ")");
    // An orthonormal matrix with det -1 is a mirror: the finger would be
    // built left-handed, which no physical base pose can do.
    if (r.determinant() < 0)
        throw InvalidInput(path, expected, mat(base) + " (a reflection, det R = " + num(r.determinant()) + ")");
}

// `whole`: a `/2` grasp, whose fingers may be rigid links (no dh rows) and
// may have no tendons of their own.
void validate_finger(const Finger& f, const std::string& path, bool whole) {
    if (f.name.empty()) throw InvalidInput(path + ".name", "a nonempty string", quoted(f.name));
    validate_base(f.base, path + ".base");

    const Eigen::Index n = f.dh.rows();
    const Eigen::Index min_n = whole ? 0 : 1;
    if (n < min_n || (f.dh.cols() != 4 && !(n == 0 && f.dh.cols() == 0)))
        throw InvalidInput(path + ".dh", "n >= " + std::to_string(min_n) + " rows of [a, alpha, d, theta_offset]",
                           shape(f.dh));
    if (n > kMaxJoints)
        throw InvalidInput(path + ".dh", "at most " + std::to_string(kMaxJoints) + " rows (joints)",
                           std::to_string(n) + " rows");
    require_finite(f.dh, path + ".dh");

    if (f.posture.size() != n)
        throw InvalidInput(path + ".posture", std::to_string(n) + " numbers (one per dh row)",
                           std::to_string(f.posture.size()));
    require_finite(f.posture, path + ".posture");

    // `/2`: an empty matrix is a finger with no tendons of its own, whatever
    // its joint count (a file cannot write n rows of nothing in TOML).
    const Eigen::Index l = f.moment_arms.cols();
    const bool none = whole && f.moment_arms.size() == 0;
    if (!none && (f.moment_arms.rows() != n || l < (whole ? 0 : 1)))
        throw InvalidInput(path + ".moment_arms",
                           std::to_string(n) + " rows (one per dh row) of l >= " + (whole ? "0" : "1") +
                               " numbers (one per tendon)",
                           shape(f.moment_arms));
    require_finite(f.moment_arms, path + ".moment_arms");

    if (f.max_tensions.size() != l)
        throw InvalidInput(path + ".max_tensions", std::to_string(l) + " numbers (one per moment_arms column)",
                           std::to_string(f.max_tensions.size()));
    require_nonnegative(f.max_tensions, path + ".max_tensions");

    // Empty min_tensions is the documented "all zero" default.
    if (f.min_tensions.size() != 0) {
        if (f.min_tensions.size() != l)
            throw InvalidInput(path + ".min_tensions",
                               std::to_string(l) + " numbers (one per moment_arms column) or none",
                               std::to_string(f.min_tensions.size()));
        require_nonnegative(f.min_tensions, path + ".min_tensions");
        for (Eigen::Index j = 0; j < l; ++j)
            if (f.min_tensions[j] > f.max_tensions[j])
                throw InvalidInput(idx(path + ".min_tensions", j),
                                   "<= max_tensions[" + std::to_string(j) + "] = " + num(f.max_tensions[j]),
                                   num(f.min_tensions[j]));
    }

    // Empty coupling is the documented "identity" default. More independent
    // coordinates than joints (k > n) cannot be a coupling.
    if (f.coupling.rows() != 0 || f.coupling.cols() != 0) {
        const Eigen::Index k = f.coupling.cols();
        if (f.coupling.rows() != n || n < 1 || k < 1 || k > n)
            throw InvalidInput(path + ".coupling",
                               std::to_string(n) + " rows (one per dh row) of k numbers with 1 <= k <= " +
                                   std::to_string(n),
                               shape(f.coupling));
        require_finite(f.coupling, path + ".coupling");
    }
}

void validate_contact(const Grasp& g, std::size_t ci, std::vector<int>& used_by) {
    const Contact& c = g.contacts[ci];
    const std::string path = idx("contacts", static_cast<Eigen::Index>(ci));
    const int fi = g.finger_index(c.finger);
    if (fi < 0) {
        std::string names;
        for (std::size_t i = 0; i < g.fingers.size() && i < 10; ++i)
            names += (i ? ", " : "") + quoted(g.fingers[i].name);
        if (g.fingers.size() > 10) names += ", ... (" + std::to_string(g.fingers.size()) + " fingers)";
        throw InvalidInput(path + ".finger", "the name of a finger (one of " + names + ")", quoted(c.finger));
    }
    // The spec gives each fingertip one contact point, and every contact
    // gets the finger's whole tendon capacity: two contacts on one finger
    // would count that capacity twice and silently overstate the quality.
    // So a finger may be used by at most one contact (fingers without a
    // contact are fine: they simply do not touch the object).
    const bool whole = g.format_version == 2;
    if (!whole && used_by[static_cast<std::size_t>(fi)] >= 0)
        throw InvalidInput(path + ".finger",
                           "a finger not used by another contact (contacts[" +
                               std::to_string(used_by[static_cast<std::size_t>(fi)]) + "] uses " +
                               quoted(c.finger) + ")",
                           quoted(c.finger));

    // `/2` fields: a link of the finger, a point in that link's frame. (In
    // `/2`, several contacts on one finger share its tendons through the one
    // balance of its joints, so nothing is counted twice.)
    const int n = g.fingers[static_cast<std::size_t>(fi)].joints();
    if (c.link != -1 && (c.link < 0 || c.link > n))
        throw InvalidInput(path + ".link", "an integer 0 ... " + std::to_string(n) + " (a frame of finger " +
                                               quoted(c.finger) + ")",
                           std::to_string(c.link));
    require_finite(Eigen::VectorXd(c.point), path + ".point");

    // Any nonzero finite normal is valid; its norm may leave the double
    // range (1e-300, 1e300), so directions are taken by unit_direction.
    require_finite(Eigen::VectorXd(c.normal), path + ".normal");
    if (!(c.normal.cwiseAbs().maxCoeff() > 0)) throw InvalidInput(path + ".normal", "a nonzero vector", vec(c.normal));

    if (!std::isfinite(c.friction) || !(c.friction > 0))
        throw InvalidInput(path + ".friction", "a finite number > 0", num(c.friction));
    if (c.cone_edges < 3)
        throw InvalidInput(path + ".cone_edges", "an integer >= 3", std::to_string(c.cone_edges));
    if (c.cone_edges > kMaxConeEdges)
        throw InvalidInput(path + ".cone_edges", "an integer <= " + std::to_string(kMaxConeEdges),
                           std::to_string(c.cone_edges));

    if (c.has_cone_reference) {
        require_finite(Eigen::VectorXd(c.cone_reference), path + ".cone_reference");
        const Eigen::Vector3d r = detail::binary_normalised(c.cone_reference);
        const double rn = r.norm();
        const double cross = detail::unit_direction(c.normal).cross(r).norm();
        if (!(rn > 0) || !(cross > kParallelTol * rn))
            throw InvalidInput(path + ".cone_reference", "a nonzero vector not parallel to the normal " + vec(c.normal),
                               vec(c.cone_reference));
    }

    if (!std::isfinite(c.torsional_friction) || c.torsional_friction < 0)
        throw InvalidInput(path + ".torsional_friction", "a finite number >= 0", num(c.torsional_friction));

    used_by[static_cast<std::size_t>(fi)] = static_cast<int>(ci);
}


// A `/1` grasp has none of the `/2` fields; the first one found is named.
void require_version_1(const Grasp& g) {
    const std::string needs = "no such field in a tgq-grasp/1 grasp (it needs format tgq-grasp/2)";
    if (!g.tendons.empty()) throw InvalidInput("tendons", needs, std::to_string(g.tendons.size()) + " tendons");
    for (std::size_t i = 0; i < g.fingers.size(); ++i) {
        const std::string path = idx("fingers", static_cast<Eigen::Index>(i));
        if (!g.fingers[i].parent.empty()) throw InvalidInput(path + ".parent", needs, quoted(g.fingers[i].parent));
        if (!g.fingers[i].shared_moment_arms.empty())
            throw InvalidInput(path + ".shared_moment_arms", needs,
                               quoted(g.fingers[i].shared_moment_arms.begin()->first));
    }
    for (std::size_t i = 0; i < g.contacts.size(); ++i) {
        const std::string path = idx("contacts", static_cast<Eigen::Index>(i));
        if (g.contacts[i].link != -1) throw InvalidInput(path + ".link", needs, std::to_string(g.contacts[i].link));
        if (g.contacts[i].point != Eigen::Vector3d::Zero())
            throw InvalidInput(path + ".point", needs, vec(g.contacts[i].point));
    }
}

void validate_tendons(const Grasp& g) {
    std::set<std::string> names;
    for (std::size_t i = 0; i < g.tendons.size(); ++i) {
        const Tendon& t = g.tendons[i];
        const std::string path = idx("tendons", static_cast<Eigen::Index>(i));
        if (t.name.empty()) throw InvalidInput(path + ".name", "a nonempty string", quoted(t.name));
        if (!names.insert(t.name).second)
            throw InvalidInput(path + ".name", "a unique tendon name (it is used by an earlier tendon)", quoted(t.name));
        if (!std::isfinite(t.max_tension) || t.max_tension < 0)
            throw InvalidInput(path + ".max_tension", "a finite number >= 0", num(t.max_tension));
        if (!std::isfinite(t.min_tension) || t.min_tension < 0 || t.min_tension > t.max_tension)
            throw InvalidInput(path + ".min_tension", "a finite number in [0, max_tension = " + num(t.max_tension) + "]",
                               num(t.min_tension));
    }
    if (g.tendons.size() > kMaxFingers)
        throw InvalidInput("tendons", "at most " + std::to_string(kMaxFingers) + " tendons",
                           std::to_string(g.tendons.size()));
    std::set<std::string> named;
    for (std::size_t i = 0; i < g.fingers.size(); ++i) {
        const Finger& f = g.fingers[i];
        const std::string path = idx("fingers", static_cast<Eigen::Index>(i)) + ".shared_moment_arms";
        for (const auto& [name, arms] : f.shared_moment_arms) {
            const std::string field = path + "." + (name.empty() ? quoted(name) : name);
            if (g.tendon_index(name) < 0)
                throw InvalidInput(field, "the name of a top-level tendon", quoted(name));
            if (arms.size() != f.joints())
                throw InvalidInput(field, std::to_string(f.joints()) + " numbers (one per dh row)",
                                   std::to_string(arms.size()));
            require_finite(arms, field);
            named.insert(name);
        }
    }
    for (std::size_t i = 0; i < g.tendons.size(); ++i)
        if (!named.count(g.tendons[i].name))
            throw InvalidInput(idx("tendons", static_cast<Eigen::Index>(i)) + ".name",
                               "a tendon some finger's shared_moment_arms names", quoted(g.tendons[i].name));
}

// Parents must name fingers and form a tree. Each finger's chain is walked
// up at most fingers() steps; a repeat is a cycle, reported as the chain.
void validate_parents(const Grasp& g) {
    for (std::size_t i = 0; i < g.fingers.size(); ++i) {
        const std::string& p = g.fingers[i].parent;
        const std::string path = idx("fingers", static_cast<Eigen::Index>(i)) + ".parent";
        if (p.empty()) continue;
        if (g.finger_index(p) < 0) throw InvalidInput(path, "the name of another finger", quoted(p));
    }
    for (std::size_t i = 0; i < g.fingers.size(); ++i) {
        if (g.fingers[i].parent.empty()) continue;
        std::vector<int> chain{static_cast<int>(i)};
        int at = g.finger_index(g.fingers[i].parent);
        while (at >= 0) {
            chain.push_back(at);
            if (at == static_cast<int>(i)) {
                // Listed downwards (a parent, then the finger it carries) from
                // the parent named here.
                std::vector<int> down{chain[1], chain[0]};
                for (std::size_t k = chain.size() - 2; k >= 2; --k) down.push_back(chain[k]);
                if (chain.size() > 2) down.push_back(chain[1]);
                std::string cycle;
                for (int f : down) cycle += (cycle.empty() ? "" : " -> ") + g.fingers[static_cast<std::size_t>(f)].name;
                throw InvalidInput(idx("fingers", static_cast<Eigen::Index>(i)) + ".parent",
                                   "a finger that is not below this one",
                                   quoted(g.fingers[i].parent) + " (a cycle: " + cycle + ")");
            }
            if (chain.size() > g.fingers.size() + 1) break;  // a cycle above i: reported at its own member
            at = g.fingers[at].parent.empty() ? -1 : g.finger_index(g.fingers[at].parent);
        }
    }
}

}  // namespace

int Grasp::tendon_index(const std::string& name) const {
    for (std::size_t i = 0; i < tendons.size(); ++i)
        if (tendons[i].name == name) return static_cast<int>(i);
    return -1;
}

int Grasp::link_of(const Contact& c) const {
    if (c.link >= 0) return c.link;
    const int f = finger_index(c.finger);
    return f < 0 ? 0 : fingers[static_cast<std::size_t>(f)].joints();
}

bool Grasp::is_minkowski() const {
    if (!tendons.empty()) return false;
    std::vector<char> used(fingers.size(), 0);
    for (const Contact& c : contacts) {
        const int f = finger_index(c.finger);
        if (f < 0 || used[static_cast<std::size_t>(f)]) return false;
        used[static_cast<std::size_t>(f)] = 1;
        const Finger& fi = fingers[static_cast<std::size_t>(f)];
        if (link_of(c) != fi.joints() || c.point != Eigen::Vector3d::Zero()) return false;
    }
    for (const Finger& f : fingers)
        if (!f.parent.empty() || f.joints() < 1 || f.tendons() < 1 || f.moment_arms.rows() != f.joints()) return false;
    return true;
}

int Grasp::finger_index(const std::string& name) const {
    for (std::size_t i = 0; i < fingers.size(); ++i)
        if (fingers[i].name == name) return static_cast<int>(i);
    return -1;
}

void validate(const Grasp& g) {
    // Checked in file order (grasp, fingers, contacts) so "the first
    // offending field" is the first one a reader of the file meets.
    require_finite(Eigen::VectorXd(g.torque_origin), "grasp.torque_origin");
    if (!std::isfinite(g.torque_scale) || !(g.torque_scale > 0))
        throw InvalidInput("grasp.torque_scale", "a finite number > 0", num(g.torque_scale));
    if (g.format_version != 1 && g.format_version != 2)
        throw InvalidInput("format", "tgq-grasp/1 or tgq-grasp/2", "tgq-grasp/" + std::to_string(g.format_version));
    const bool whole = g.format_version == 2;
    if (!whole) require_version_1(g);

    if (g.fingers.empty()) throw InvalidInput("fingers", "at least one finger", "none");
    if (g.fingers.size() > kMaxFingers)
        throw InvalidInput("fingers", "at most " + std::to_string(kMaxFingers) + " fingers",
                           std::to_string(g.fingers.size()));
    std::set<std::string> names;
    for (std::size_t i = 0; i < g.fingers.size(); ++i) {
        const std::string path = idx("fingers", static_cast<Eigen::Index>(i));
        // The name is the finger's first field, so a duplicate is reported
        // before anything else wrong with that finger.
        if (!g.fingers[i].name.empty() && !names.insert(g.fingers[i].name).second)
            throw InvalidInput(path + ".name", "a unique finger name (it is used by an earlier finger)",
                               quoted(g.fingers[i].name));
        validate_finger(g.fingers[i], path, whole);
    }
    if (whole) {
        validate_parents(g);
        validate_tendons(g);
    }

    if (g.contacts.empty()) throw InvalidInput("contacts", "at least one contact", "none");
    if (g.contacts.size() > kMaxFingers)
        throw InvalidInput("contacts", "at most " + std::to_string(kMaxFingers) + (whole ? " contacts" : " contacts (one per finger)"),
                           std::to_string(g.contacts.size()));
    std::vector<int> used_by(g.fingers.size(), -1);
    for (std::size_t i = 0; i < g.contacts.size(); ++i)
        validate_contact(g, i, used_by);
}

}  // namespace tgq
