// Python classes Finger, Contact and Grasp, and the grasp file functions.
// Arguments are taken as plain Python objects and converted here, so that a
// ragged list, a string or a wrong ndim raises tgq's InvalidInputError naming
// the field (e.g. "Finger.dh: expected ...") instead of pybind11's generic
// TypeError listing C++ signatures. Array properties return copies: assign a
// whole array to change a field.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tgq/errors.hpp"
#include "tgq/grasp.hpp"
#include "tgq/grasp_io.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

std::string short_repr(py::handle x) {
    std::string s = py::repr(x).cast<std::string>();
    constexpr std::size_t kMax = 80;
    if (s.size() > kMax) s = s.substr(0, kMax - 3) + "...";
    return s;
}

std::string shape_of(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += std::to_string(a.shape(i)) + (a.ndim() == 1 || i + 1 < a.ndim() ? "," : "");
    return s + ")";
}

// numpy would happily turn "1.5" or ["1", "2"] into floats and True into 1;
// a grasp field given as text or booleans is a mistake, so only integer and
// floating dtypes are accepted.
py::array_t<double> as_float_array(py::handle x, const std::string& field, const std::string& expected, int ndim) {
    if (py::isinstance<py::str>(x) || py::isinstance<py::bytes>(x)) throw tgq::InvalidInput(field, expected, short_repr(x));
    py::object np = py::module_::import("numpy");
    py::array raw;
    try {
        raw = np.attr("asarray")(x);
    } catch (py::error_already_set&) {
        // numpy >= 1.24 refuses ragged nested lists.
        throw tgq::InvalidInput(field, expected, short_repr(x));
    }
    const char kind = raw.dtype().kind();
    if (kind != 'i' && kind != 'u' && kind != 'f') throw tgq::InvalidInput(field, expected, short_repr(x));
    if (raw.ndim() != ndim) throw tgq::InvalidInput(field, expected, "an array of shape " + shape_of(raw));
    return np.attr("ascontiguousarray")(raw, "dtype"_a = "float64").cast<py::array_t<double>>();
}

Eigen::MatrixXd to_matrix(py::handle x, const std::string& field, const std::string& expected) {
    const auto a = as_float_array(x, field, expected, 2);
    const auto u = a.unchecked<2>();
    Eigen::MatrixXd m(u.shape(0), u.shape(1));
    for (py::ssize_t i = 0; i < u.shape(0); ++i)
        for (py::ssize_t j = 0; j < u.shape(1); ++j) m(i, j) = u(i, j);
    return m;
}

Eigen::VectorXd to_vector(py::handle x, const std::string& field, const std::string& expected) {
    const auto a = as_float_array(x, field, expected, 1);
    const auto u = a.unchecked<1>();
    Eigen::VectorXd v(u.shape(0));
    for (py::ssize_t i = 0; i < u.shape(0); ++i) v[i] = u(i);
    return v;
}

Eigen::Vector3d to_vector3(py::handle x, const std::string& field, const std::string& expected = "3 numbers") {
    const Eigen::VectorXd v = to_vector(x, field, expected);
    if (v.size() != 3) throw tgq::InvalidInput(field, expected, std::to_string(v.size()));
    return v;
}

Eigen::Matrix4d to_pose(py::handle x, const std::string& field, const std::string& expected) {
    const Eigen::MatrixXd m = to_matrix(x, field, expected);
    if (m.rows() != 4 || m.cols() != 4)
        throw tgq::InvalidInput(field, expected, "an array of shape (" + std::to_string(m.rows()) + "," +
                                                     std::to_string(m.cols()) + ")");
    return m;
}

double to_double(py::handle x, const std::string& field, const std::string& expected) {
    const auto a = as_float_array(x, field, expected, 0);
    return *a.data();
}

int to_int(py::handle x, const std::string& field, const std::string& expected) {
    // operator.index accepts int and numpy integers but not 8.0, matching
    // the file format, where cone_edges must be an integer.
    if (py::isinstance<py::bool_>(x)) throw tgq::InvalidInput(field, expected, short_repr(x));
    py::int_ i;
    try {
        i = py::module_::import("operator").attr("index")(x);
    } catch (py::error_already_set&) {
        throw tgq::InvalidInput(field, expected, short_repr(x));
    }
    if (i < py::int_(std::numeric_limits<int>::min()) || i > py::int_(std::numeric_limits<int>::max()))
        throw tgq::InvalidInput(field, expected, short_repr(x));
    return i.cast<int>();
}

std::string to_string(py::handle x, const std::string& field, const std::string& expected) {
    if (!py::isinstance<py::str>(x)) throw tgq::InvalidInput(field, expected, short_repr(x));
    return x.cast<std::string>();
}

// One row per field of Finger, Contact and Grasp: its Python name, what it
// expects (written once, used by the constructor, the setter and the error)
// and how it converts. The table drives the constructor (positional in table
// order, or by keyword; a field not given keeps the C++ default), the
// properties and pickling (the state is the tuple of the fields that have a
// getter, in table order). A row without a getter is a constructor keyword
// only (Grasp.characteristic_length, another spelling of torque_scale).
template <class T>
struct Field {
    const char* name;
    const char* expected;
    const char* doc;
    bool required;
    py::object (*get)(const T&);
    void (*set)(T&, py::handle value, const std::string& field, const std::string& expected);
    /// The default the signature shows, where the C++ default is not what an
    /// absent argument means (Grasp.torque_scale: then characteristic_length).
    const char* shown_default = nullptr;
};

template <class T>
using Fields = std::vector<Field<T>>;

// What the constructor does after the fields are set: Finger and Contact
// nothing (their ranges are checked in a Grasp); Grasp resolves its torque
// scale and validates. `given` holds each field's argument (null if absent).
template <class T>
using Finish = void (*)(T&, const std::vector<py::object>& given);

py::object optional_vector(const Eigen::VectorXd& v) { return v.size() ? py::cast(v) : py::object(py::none()); }
py::object optional_matrix(const Eigen::MatrixXd& m) {
    return m.rows() || m.cols() ? py::cast(m) : py::object(py::none());
}

const Fields<tgq::Finger>& finger_fields() {
    using F = tgq::Finger;
    static const Fields<F> fields = {
        {"name", "a string", "finger name, unique in a grasp", true,
         [](const F& f) { return py::object(py::str(f.name)); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) { f.name = to_string(v, n, e); }},
        {"dh", "an n x 4 array of rows [a, alpha, d, theta_offset]", "n x 4 DH rows [a, alpha, d, theta_offset]",
         true, [](const F& f) { return py::cast(f.dh); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) { f.dh = to_matrix(v, n, e); }},
        {"posture", "a 1-D array of n joint angles", "n joint angles (rad)", true,
         [](const F& f) { return py::cast(f.posture); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) { f.posture = to_vector(v, n, e); }},
        {"moment_arms", "an n x l array of moment arms", "n x l signed moment arms (m)", true,
         [](const F& f) { return py::cast(f.moment_arms); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) { f.moment_arms = to_matrix(v, n, e); }},
        {"max_tensions", "a 1-D array of l tensions >= 0", "l maximal tendon tensions (N)", true,
         [](const F& f) { return py::cast(f.max_tensions); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) { f.max_tensions = to_vector(v, n, e); }},
        {"base", "a 4 x 4 homogeneous pose", "4x4 pose of DH frame {0} (default: the identity)", false,
         [](const F& f) { return py::cast(Eigen::Matrix4d(f.base)); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) { f.base = to_pose(v, n, e); }},
        {"min_tensions", "a 1-D array of l tensions >= 0, or None",
         "l minimal tendon tensions (N), or None for all zero", false,
         [](const F& f) { return optional_vector(f.min_tensions); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) {
             f.min_tensions = v.is_none() ? Eigen::VectorXd() : to_vector(v, n, e);
         }},
        {"coupling", "an n x k coupling matrix, or None",
         "n x k coupling matrix (q = C q_independent), or None for the identity", false,
         [](const F& f) { return optional_matrix(f.coupling); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) {
             f.coupling = v.is_none() ? Eigen::MatrixXd() : to_matrix(v, n, e);
         }},
        {"parent", "a string (the name of another finger), or None",
         "tgq-grasp/2: the finger this one hangs from (base in its last DH frame), or None for a root", false,
         [](const F& f) { return f.parent.empty() ? py::object(py::none()) : py::object(py::str(f.parent)); },
         [](F& f, py::handle v, const std::string& n, const std::string& e) {
             f.parent = v.is_none() ? std::string() : to_string(v, n, e);
         }},
        {"shared_moment_arms", "a dict of tendon name -> n moment arms, or None",
         "tgq-grasp/2: moment arms (one per joint) of the shared tendons crossing this finger", false,
         [](const F& f) {
             py::dict d;
             for (const auto& [name, arms] : f.shared_moment_arms) d[py::str(name)] = py::cast(arms);
             return py::object(d);
         },
         [](F& f, py::handle v, const std::string& n, const std::string& e) {
             f.shared_moment_arms.clear();
             if (v.is_none()) return;
             if (!py::isinstance<py::dict>(v)) throw tgq::InvalidInput(n, e, short_repr(v));
             for (auto item : py::reinterpret_borrow<py::dict>(v)) {
                 const std::string name = to_string(item.first, n, "tendon names as keys");
                 f.shared_moment_arms[name] = to_vector(item.second, n + "." + name, "a 1-D array of n moment arms");
             }
         }},
    };
    return fields;
}

const Fields<tgq::Contact>& contact_fields() {
    using C = tgq::Contact;
    static const Fields<C> fields = {
        {"finger", "a string (the name of a finger)", "name of the finger touching here", true,
         [](const C& c) { return py::object(py::str(c.finger)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) { c.finger = to_string(v, n, e); }},
        {"normal", "3 numbers", "inward surface normal (as given; normalised where used)", true,
         [](const C& c) { return py::cast(Eigen::Vector3d(c.normal)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) { c.normal = to_vector3(v, n, e); }},
        {"friction", "a number > 0", "Coulomb friction coefficient mu (default 0.5)", false,
         [](const C& c) { return py::object(py::float_(c.friction)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) { c.friction = to_double(v, n, e); }},
        {"cone_edges", "an integer >= 3", "edges of the inscribed friction pyramid (default 8)", false,
         [](const C& c) { return py::object(py::int_(c.cone_edges)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) { c.cone_edges = to_int(v, n, e); }},
        {"cone_reference", "3 numbers, or None", "vector orienting the pyramid, or None for the spec's default",
         false,
         [](const C& c) {
             return c.has_cone_reference ? py::cast(Eigen::Vector3d(c.cone_reference)) : py::object(py::none());
         },
         [](C& c, py::handle v, const std::string& n, const std::string& e) {
             c.has_cone_reference = !v.is_none();
             c.cone_reference = c.has_cone_reference ? to_vector3(v, n, e) : Eigen::Vector3d::UnitX();
         }},
        {"torsional_friction", "a number >= 0", "soft-finger coefficient gamma (m); 0 (default) is a hard contact",
         false, [](const C& c) { return py::object(py::float_(c.torsional_friction)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) {
             c.torsional_friction = to_double(v, n, e);
         }},
        {"link", "an integer 0 ... n, or None", "tgq-grasp/2: the finger's frame touching here, or None for the fingertip",
         false, [](const C& c) { return c.link < 0 ? py::object(py::none()) : py::object(py::int_(c.link)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) {
             if (v.is_none()) { c.link = -1; return; }
             const int k = to_int(v, n, e);
             if (k < 0) throw tgq::InvalidInput(n, e, short_repr(v));
             c.link = k;
         }},
        {"point", "3 numbers", "tgq-grasp/2: the contact point in its link's frame (default the origin)", false,
         [](const C& c) { return py::cast(Eigen::Vector3d(c.point)); },
         [](C& c, py::handle v, const std::string& n, const std::string& e) { c.point = to_vector3(v, n, e); }},
    };
    return fields;
}

const Fields<tgq::Tendon>& tendon_fields() {
    using T = tgq::Tendon;
    static const Fields<T> fields = {
        {"name", "a string", "tendon name, unique in a grasp", true,
         [](const T& t) { return py::object(py::str(t.name)); },
         [](T& t, py::handle v, const std::string& n, const std::string& e) { t.name = to_string(v, n, e); }},
        {"max_tension", "a number >= 0", "maximal tension (N)", true,
         [](const T& t) { return py::object(py::float_(t.max_tension)); },
         [](T& t, py::handle v, const std::string& n, const std::string& e) { t.max_tension = to_double(v, n, e); }},
        {"min_tension", "a number >= 0", "minimal tension (N), default 0", false,
         [](const T& t) { return py::object(py::float_(t.min_tension)); },
         [](T& t, py::handle v, const std::string& n, const std::string& e) { t.min_tension = to_double(v, n, e); }},
    };
    return fields;
}

// `expected` is the list's ("a list of Finger"); an item is expected to be
// one of T ("a Finger").
template <class T>
std::vector<T> to_list_of(py::handle seq, const std::string& field, const std::string& expected) {
    if (py::isinstance<py::str>(seq) || !py::isinstance<py::iterable>(seq))
        throw tgq::InvalidInput(field, expected, short_repr(seq));
    const std::string item_expected = "a " + py::type::of<T>().attr("__name__").template cast<std::string>();
    std::vector<T> out;
    std::size_t i = 0;
    for (py::handle item : seq) {
        if (!py::isinstance<T>(item))
            throw tgq::InvalidInput(field + "[" + std::to_string(i) + "]", item_expected, short_repr(item));
        out.push_back(item.cast<T>());
        ++i;
    }
    return out;
}

// Grasp: the lists hold copies (a property returns copies of the fingers;
// assign a list to change them).
const Fields<tgq::Grasp>& grasp_fields() {
    using G = tgq::Grasp;
    static const Fields<G> fields = {
        {"fingers", "a list of Finger", "list of copies of the fingers; assign a list to change them", true,
         [](const G& g) { return py::object(py::cast(g.fingers)); },
         [](G& g, py::handle v, const std::string& n, const std::string& e) { g.fingers = to_list_of<tgq::Finger>(v, n, e); }},
        {"contacts", "a list of Contact", "list of copies of the contacts; assign a list to change them", true,
         [](const G& g) { return py::object(py::cast(g.contacts)); },
         [](G& g, py::handle v, const std::string& n, const std::string& e) { g.contacts = to_list_of<tgq::Contact>(v, n, e); }},
        {"torque_scale", "a number > 0", "lambda, turning torque (N m) into force units", false,
         [](const G& g) { return py::object(py::float_(g.torque_scale)); },
         [](G& g, py::handle v, const std::string& n, const std::string& e) { g.torque_scale = to_double(v, n, e); },
         "None"},
        {"characteristic_length", "a finite number > 0 whose inverse is finite and > 0",
         "r, another spelling of torque_scale = 1/r (constructor only)", false, nullptr, nullptr},
        {"torque_origin", "3 numbers", "point about which object torques are taken", false,
         [](const G& g) { return py::object(py::cast(Eigen::Vector3d(g.torque_origin))); },
         [](G& g, py::handle v, const std::string& n, const std::string& e) { g.torque_origin = to_vector3(v, n, e); }},
        {"tendons", "a list of Tendon", "tgq-grasp/2: list of copies of the shared tendons", false,
         [](const G& g) { return py::object(py::cast(g.tendons)); },
         [](G& g, py::handle v, const std::string& n, const std::string& e) { g.tendons = to_list_of<tgq::Tendon>(v, n, e); }},
        {"format_version", "1 or 2", "tgq-grasp/N of the grasp (default: 2 when a /2 field is used, else 1)", false,
         [](const G& g) { return py::object(py::int_(g.format_version)); },
         [](G& g, py::handle v, const std::string& n, const std::string& e) { g.format_version = to_int(v, n, e); },
         "None"},
    };
    return fields;
}

bool uses_version_2(const tgq::Grasp& g) {
    if (!g.tendons.empty()) return true;
    std::vector<int> contacts(g.fingers.size(), 0);
    for (const auto& c : g.contacts) {
        if (c.link >= 0 || c.point != Eigen::Vector3d::Zero()) return true;
        const int f = g.finger_index(c.finger);
        if (f >= 0 && ++contacts[static_cast<std::size_t>(f)] > 1) return true;
    }
    for (const auto& f : g.fingers)
        if (!f.parent.empty() || !f.shared_moment_arms.empty() || f.joints() == 0 ||
            (f.moment_arms.size() == 0 && f.joints() > 0))
            return true;
    return false;
}

// The same rule as for grasp files: one of torque_scale and
// characteristic_length is required; given both, they must agree to 1e-12
// relative and torque_scale is used. Then the whole grasp is validated.
void finish_grasp(tgq::Grasp& g, const std::vector<py::object>& given) {
    const auto& fields = grasp_fields();
    const auto& ts = fields[2];
    const auto& cl = fields[3];
    const bool has_ts = given[2] && !given[2].is_none(), has_cl = given[3] && !given[3].is_none();
    if (!has_ts && !has_cl)
        throw tgq::InvalidInput("Grasp.torque_scale", std::string(ts.expected) + " (or Grasp.characteristic_length)",
                                "None");
    if (has_cl) {
        const std::string field = std::string("Grasp.") + cl.name;
        const double r = to_double(given[3], field, cl.expected);
        if (!std::isfinite(r) || !(r > 0) || !std::isfinite(1.0 / r) || !(1.0 / r > 0))
            throw tgq::InvalidInput(field, cl.expected, short_repr(given[3]));
        if (!has_ts) {
            g.torque_scale = 1.0 / r;
        } else if (!(std::isfinite(g.torque_scale) && std::abs(g.torque_scale - 1.0 / r) <= 1e-12 * std::abs(g.torque_scale))) {
            throw tgq::InvalidInput(field, "1/torque_scale (within 1e-12 relative) when both are given",
                                    short_repr(given[3]));
        }
    }
    // The format follows the fields used unless it is given.
    if (!given[6] || given[6].is_none()) g.format_version = uses_version_2(g) ? 2 : 1;
    tgq::validate(g);
}

// "Finger(name, dh, ..., base=None, ...)": an optional field shows its C++
// default when that is a number, else None (which also means the default).
template <class T>
std::string signature(const char* cls, const Fields<T>& fields) {
    std::string s = std::string(cls) + "(";
    for (std::size_t i = 0; i < fields.size(); ++i) {
        s += (i ? ", " : "") + std::string(fields[i].name);
        if (fields[i].required) continue;
        if (fields[i].shown_default || !fields[i].get) {
            s += std::string("=") + (fields[i].shown_default ? fields[i].shown_default : "None");
            continue;
        }
        const py::object d = fields[i].get(T{});
        const bool number = py::isinstance<py::float_>(d) || py::isinstance<py::int_>(d);
        s += "=" + (number ? py::repr(d).cast<std::string>() : std::string("None"));
    }
    return s + ")";
}

// Fields from positional and keyword arguments: positional ones in table
// order, then keywords; None for an optional field keeps the C++ default.
template <class T>
T build(const char* cls, const Fields<T>& fields, const py::tuple& args, const py::dict& kwargs,
        Finish<T> finish = nullptr) {
    const std::string prefix = std::string(cls) + ".";
    if (args.size() > fields.size())
        throw tgq::InvalidInput(cls, "at most " + std::to_string(fields.size()) + " arguments: " + signature(cls, fields),
                                std::to_string(args.size()));
    std::vector<py::object> given(fields.size());
    for (std::size_t i = 0; i < args.size(); ++i) given[i] = args[i];
    for (auto item : kwargs) {
        const auto key = py::str(item.first).cast<std::string>();
        std::size_t i = 0;
        while (i < fields.size() && key != fields[i].name) ++i;
        if (i == fields.size()) throw tgq::InvalidInput(prefix + key, "a field of " + signature(cls, fields), "an unknown keyword");
        if (given[i]) throw tgq::InvalidInput(prefix + key, "one value", "two (by position and by keyword)");
        given[i] = py::reinterpret_borrow<py::object>(item.second);
    }
    T out;
    for (std::size_t i = 0; i < fields.size(); ++i) {
        const auto& f = fields[i];
        if (!given[i] || (!f.required && given[i].is_none())) {
            if (f.required) throw tgq::InvalidInput(prefix + f.name, f.expected, "nothing");
            continue;
        }
        if (f.set) f.set(out, given[i], prefix + f.name, f.expected);
    }
    if (finish) finish(out, given);
    return out;
}

template <class T>
void def_fields(py::class_<T>& c, const char* cls, const Fields<T>& fields, Finish<T> finish = nullptr,
                const char* init_doc = nullptr) {
    c.def(py::init([cls, &fields, finish](py::args args, py::kwargs kwargs) {
              return build(cls, fields, args, kwargs, finish);
          }),
          init_doc ? init_doc : "");
    std::vector<const Field<T>*> state;
    for (const auto& f : fields) {
        if (!f.get) continue;
        const auto* field = &f;
        state.push_back(field);
        c.def_property(
            f.name, [field](const T& x) { return field->get(x); },
            [cls, field](T& x, py::handle v) { field->set(x, v, std::string(cls) + "." + field->name, field->expected); },
            f.doc);
    }
    // The state is the fields themselves (exact doubles, not text), rebuilt by
    // keyword through the constructor, so an unpickled object is checked as a
    // constructed one is.
    c.def(py::pickle(
        [state](const T& x) {
            py::tuple t(state.size());
            for (std::size_t i = 0; i < state.size(); ++i) t[i] = state[i]->get(x);
            return t;
        },
        [cls, &fields, finish, state](const py::tuple& t) {
            if (t.size() != state.size())
                throw tgq::InvalidInput(std::string(cls) + ".__setstate__",
                                        "a tuple of " + std::to_string(state.size()) + " fields", short_repr(t));
            py::dict kwargs;
            for (std::size_t i = 0; i < state.size(); ++i) kwargs[state[i]->name] = t[i];
            return build(cls, fields, py::tuple(), kwargs, finish);
        }));
}

std::string num_repr(double x) { return py::repr(py::float_(x)).cast<std::string>(); }

}  // namespace

/// Registers Finger, Contact, Grasp, read_grasp and parse_grasp on `m`.
void bind_grasp(py::module_& m) {
    py::class_<tgq::Finger> finger(m, "Finger",
                                   ("One finger: revolute joints with standard DH rows [a, alpha, d, theta_offset], "
                                    "its posture and tendon routing (see the tgq-grasp/1 format). " +
                                    signature("Finger", finger_fields()) +
                                    "; base defaults to the identity pose, min_tensions to zeros and coupling to the "
                                    "identity. Shapes and ranges are checked when the finger is put into a Grasp. "
                                    "Array properties return copies.")
                                       .c_str());
    def_fields(finger, "Finger", finger_fields());
    finger.def_property_readonly("joints", &tgq::Finger::joints)
        .def_property_readonly("tendons", &tgq::Finger::tendons)
        .def("__repr__", [](const tgq::Finger& f) {
            return "Finger(name=" + py::repr(py::str(f.name)).cast<std::string>() + ", joints=" + std::to_string(f.joints()) +
                   ", tendons=" + std::to_string(f.tendons()) + ")";
        });

    py::class_<tgq::Contact> contact(m, "Contact",
                                     ("A fingertip contact with Coulomb friction (a k-edge pyramid), optionally soft "
                                      "(torsional friction gamma). " +
                                      signature("Contact", contact_fields()) +
                                      "; ranges are checked when it is put into a Grasp. Array properties return copies.")
                                         .c_str());
    def_fields(contact, "Contact", contact_fields());
    contact.def("__repr__", [](const tgq::Contact& c) {
        std::string s = "Contact(finger=" + py::repr(py::str(c.finger)).cast<std::string>() + ", normal=[" +
                        num_repr(c.normal[0]) + ", " + num_repr(c.normal[1]) + ", " + num_repr(c.normal[2]) +
                        "], friction=" + num_repr(c.friction) + ", cone_edges=" + std::to_string(c.cone_edges);
        if (c.torsional_friction != 0) s += ", torsional_friction=" + num_repr(c.torsional_friction);
        return s + ")";
    });

    py::class_<tgq::Tendon> tendon(m, "Tendon",
                                   ("tgq-grasp/2: a tendon shared by several fingers (one tension). " +
                                    signature("Tendon", tendon_fields()) + "; checked when put into a Grasp.")
                                       .c_str());
    def_fields(tendon, "Tendon", tendon_fields());
    tendon.def("__repr__", [](const tgq::Tendon& t) {
        return "Tendon(name=" + py::repr(py::str(t.name)).cast<std::string>() + ", max_tension=" + num_repr(t.max_tension) +
               ", min_tension=" + num_repr(t.min_tension) + ")";
    });

    py::class_<tgq::Grasp> grasp(m, "Grasp",
                                 ("A complete grasp: fingers, contacts and torque scaling (w = [f; lambda d x f]). " +
                                  signature("Grasp", grasp_fields()) +
                                  ". The constructor validates everything; after changing properties call validate().")
                                     .c_str());
    def_fields(grasp, "Grasp", grasp_fields(), finish_grasp,
               "Builds and validates a grasp. Give torque_scale (lambda) or characteristic_length (r, "
               "lambda = 1/r); if both, they must agree to 1e-12 relative. Raises InvalidInputError naming "
               "the first offending field, e.g. 'contacts[1].normal'.");
    grasp.def("finger_index", &tgq::Grasp::finger_index, "name"_a, "Index of the finger called name, or -1.")
        .def("tendon_index", &tgq::Grasp::tendon_index, "name"_a, "Index of the shared tendon called name, or -1.")
        .def("is_minkowski", &tgq::Grasp::is_minkowski,
             "True for the paper's grasps (one fingertip contact per finger, no parents, no shared tendons), "
             "whose wrench set is a Minkowski sum of per-contact sets.")
        .def("validate", [](const tgq::Grasp& g) { tgq::validate(g); },
             "Checks every field; raises InvalidInputError naming the first offending one.")
        .def("to_json", [](const tgq::Grasp& g) { return tgq::to_json(g); },
             "The grasp as tgq-grasp/1 or /2 JSON text (its format_version); parse_grasp reads it back bit for bit.")
        .def("__repr__", [](const tgq::Grasp& g) {
            std::string names;
            for (const auto& f : g.fingers) names += (names.empty() ? "" : ", ") + py::repr(py::str(f.name)).cast<std::string>();
            return "Grasp(fingers=[" + names + "], contacts=" + std::to_string(g.contacts.size()) +
                   ", torque_scale=" + num_repr(g.torque_scale) + ")";
        });

    m.def(
        "read_grasp",
        [](py::handle path) {
            py::object p = py::module_::import("os").attr("fspath")(path);
            if (!py::isinstance<py::str>(p)) throw tgq::InvalidInput("file", "a path given as str", short_repr(path));
            // The file system's bytes, not UTF-8: a Linux file name need not be
            // UTF-8, and Python hands such a name over with surrogate escapes,
            // which a str-to-std::string cast refuses with a traceback.
            return tgq::read_grasp(py::module_::import("os").attr("fsencode")(p).cast<std::string>());
        },
        "path"_a, "Reads a tgq-grasp/1 or /2 file (.json or .toml) and validates it.");
    m.def("parse_grasp", &tgq::parse_grasp, "text"_a, "format"_a = "json",
          "Parses tgq-grasp/1 or /2 text; format is \"json\" or \"toml\". The result is validated.");
}
