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

Eigen::Vector3d to_vector3(py::handle x, const std::string& field) {
    const Eigen::VectorXd v = to_vector(x, field, "3 numbers");
    if (v.size() != 3) throw tgq::InvalidInput(field, "3 numbers", std::to_string(v.size()));
    return v;
}

Eigen::Matrix4d to_pose(py::handle x, const std::string& field) {
    const std::string expected = "a 4 x 4 homogeneous pose";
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

// The same rule as for grasp files: one of the two is required; given both,
// they must agree to 1e-12 relative and torque_scale is used.
double resolve_torque_scale(py::handle torque_scale, py::handle characteristic_length) {
    const bool has_ts = !torque_scale.is_none(), has_cl = !characteristic_length.is_none();
    if (!has_ts && !has_cl)
        throw tgq::InvalidInput("Grasp.torque_scale", "a number > 0 (or Grasp.characteristic_length)", "None");
    double ts = has_ts ? to_double(torque_scale, "Grasp.torque_scale", "a number > 0") : 0.0;
    if (!has_cl) return ts;
    const double r = to_double(characteristic_length, "Grasp.characteristic_length", "a number > 0");
    if (!std::isfinite(r) || !(r > 0) || !std::isfinite(1.0 / r) || !(1.0 / r > 0))
        throw tgq::InvalidInput("Grasp.characteristic_length",
                                "a finite number > 0 whose inverse is finite and > 0", short_repr(characteristic_length));
    if (!has_ts) return 1.0 / r;
    if (std::isfinite(ts) && std::abs(ts - 1.0 / r) <= 1e-12 * std::abs(ts)) return ts;
    throw tgq::InvalidInput("Grasp.characteristic_length",
                            "1/torque_scale (within 1e-12 relative) when both are given",
                            short_repr(characteristic_length));
}

tgq::Finger make_finger(py::handle name, py::handle dh, py::handle posture, py::handle moment_arms,
                        py::handle max_tensions, py::handle base, py::handle min_tensions, py::handle coupling) {
    tgq::Finger f;
    f.name = to_string(name, "Finger.name", "a string");
    f.dh = to_matrix(dh, "Finger.dh", "an n x 4 array of rows [a, alpha, d, theta_offset]");
    f.posture = to_vector(posture, "Finger.posture", "a 1-D array of n joint angles");
    f.moment_arms = to_matrix(moment_arms, "Finger.moment_arms", "an n x l array of moment arms");
    f.max_tensions = to_vector(max_tensions, "Finger.max_tensions", "a 1-D array of l tensions >= 0");
    if (!base.is_none()) f.base = to_pose(base, "Finger.base");
    if (!min_tensions.is_none())
        f.min_tensions = to_vector(min_tensions, "Finger.min_tensions", "a 1-D array of l tensions >= 0, or None");
    if (!coupling.is_none())
        f.coupling = to_matrix(coupling, "Finger.coupling", "an n x k coupling matrix, or None");
    return f;
}

tgq::Contact make_contact(py::handle finger, py::handle normal, py::handle friction, py::handle cone_edges,
                          py::handle cone_reference, py::handle torsional_friction) {
    tgq::Contact c;
    c.finger = to_string(finger, "Contact.finger", "a string (the name of a finger)");
    c.normal = to_vector3(normal, "Contact.normal");
    c.friction = to_double(friction, "Contact.friction", "a number > 0");
    c.cone_edges = to_int(cone_edges, "Contact.cone_edges", "an integer >= 3");
    if (!cone_reference.is_none()) {
        c.cone_reference = to_vector3(cone_reference, "Contact.cone_reference");
        c.has_cone_reference = true;
    }
    c.torsional_friction = to_double(torsional_friction, "Contact.torsional_friction", "a number >= 0");
    return c;
}

template <class T>
std::vector<T> to_list_of(py::handle seq, const std::string& field, const std::string& expected) {
    if (py::isinstance<py::str>(seq) || !py::isinstance<py::iterable>(seq))
        throw tgq::InvalidInput(field, "a list of " + expected, short_repr(seq));
    std::vector<T> out;
    std::size_t i = 0;
    for (py::handle item : seq) {
        if (!py::isinstance<T>(item))
            throw tgq::InvalidInput(field + "[" + std::to_string(i) + "]", "a " + expected, short_repr(item));
        out.push_back(item.cast<T>());
        ++i;
    }
    return out;
}

py::object optional_vector(const Eigen::VectorXd& v) { return v.size() ? py::cast(v) : py::object(py::none()); }
py::object optional_matrix(const Eigen::MatrixXd& m) {
    return m.rows() || m.cols() ? py::cast(m) : py::object(py::none());
}

std::string num_repr(double x) { return py::repr(py::float_(x)).cast<std::string>(); }

}  // namespace

/// Registers Finger, Contact, Grasp, read_grasp and parse_grasp on `m`.
void bind_grasp(py::module_& m) {
    py::class_<tgq::Finger>(m, "Finger",
                            "One finger: revolute joints with standard DH rows [a, alpha, d, theta_offset], "
                            "its posture and tendon routing (see the tgq-grasp/1 spec). Array properties "
                            "return copies.")
        .def(py::init(&make_finger), "name"_a, "dh"_a, "posture"_a, "moment_arms"_a, "max_tensions"_a,
             "base"_a = py::none(), "min_tensions"_a = py::none(), "coupling"_a = py::none(),
             "Builds a finger; base defaults to the identity pose, min_tensions to zeros and coupling to "
             "the identity. Shapes and ranges are checked when the finger is put into a Grasp.")
        .def_property(
            "name", [](const tgq::Finger& f) { return f.name; },
            [](tgq::Finger& f, py::handle v) { f.name = to_string(v, "Finger.name", "a string"); })
        .def_property(
            "base", [](const tgq::Finger& f) { return Eigen::Matrix4d(f.base); },
            [](tgq::Finger& f, py::handle v) { f.base = to_pose(v, "Finger.base"); }, "4x4 pose of DH frame {0}")
        .def_property(
            "dh", [](const tgq::Finger& f) { return f.dh; },
            [](tgq::Finger& f, py::handle v) {
                f.dh = to_matrix(v, "Finger.dh", "an n x 4 array of rows [a, alpha, d, theta_offset]");
            },
            "n x 4 DH rows [a, alpha, d, theta_offset]")
        .def_property(
            "posture", [](const tgq::Finger& f) { return f.posture; },
            [](tgq::Finger& f, py::handle v) {
                f.posture = to_vector(v, "Finger.posture", "a 1-D array of n joint angles");
            },
            "n joint angles (rad)")
        .def_property(
            "moment_arms", [](const tgq::Finger& f) { return f.moment_arms; },
            [](tgq::Finger& f, py::handle v) {
                f.moment_arms = to_matrix(v, "Finger.moment_arms", "an n x l array of moment arms");
            },
            "n x l signed moment arms (m)")
        .def_property(
            "max_tensions", [](const tgq::Finger& f) { return f.max_tensions; },
            [](tgq::Finger& f, py::handle v) {
                f.max_tensions = to_vector(v, "Finger.max_tensions", "a 1-D array of l tensions >= 0");
            },
            "l maximal tendon tensions (N)")
        .def_property(
            "min_tensions", [](const tgq::Finger& f) { return optional_vector(f.min_tensions); },
            [](tgq::Finger& f, py::handle v) {
                f.min_tensions = v.is_none() ? Eigen::VectorXd()
                                             : to_vector(v, "Finger.min_tensions",
                                                         "a 1-D array of l tensions >= 0, or None");
            },
            "l minimal tendon tensions (N), or None for all zero")
        .def_property(
            "coupling", [](const tgq::Finger& f) { return optional_matrix(f.coupling); },
            [](tgq::Finger& f, py::handle v) {
                f.coupling = v.is_none() ? Eigen::MatrixXd()
                                         : to_matrix(v, "Finger.coupling", "an n x k coupling matrix, or None");
            },
            "n x k coupling matrix (q = C q_independent), or None for the identity")
        .def_property_readonly("joints", &tgq::Finger::joints)
        .def_property_readonly("tendons", &tgq::Finger::tendons)
        .def("__repr__",
             [](const tgq::Finger& f) {
                 return "Finger(name=" + py::repr(py::str(f.name)).cast<std::string>() +
                        ", joints=" + std::to_string(f.joints()) + ", tendons=" + std::to_string(f.tendons()) + ")";
             })
        .def(py::pickle(
            [](const tgq::Finger& f) {
                return py::make_tuple(f.name, f.dh, f.posture, f.moment_arms, f.max_tensions, Eigen::Matrix4d(f.base),
                                      optional_vector(f.min_tensions), optional_matrix(f.coupling));
            },
            [](const py::tuple& t) {
                if (t.size() != 8) throw tgq::InvalidInput("Finger.__setstate__", "a tuple of 8 fields", short_repr(t));
                return make_finger(t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7]);
            }));

    py::class_<tgq::Contact>(m, "Contact",
                             "A fingertip contact with Coulomb friction (a k-edge pyramid), optionally soft "
                             "(torsional friction gamma). Array properties return copies.")
        .def(py::init(&make_contact), "finger"_a, "normal"_a, "friction"_a = 0.5, "cone_edges"_a = 8,
             "cone_reference"_a = py::none(), "torsional_friction"_a = 0.0,
             "Builds a contact of the named finger; ranges are checked when it is put into a Grasp.")
        .def_property(
            "finger", [](const tgq::Contact& c) { return c.finger; },
            [](tgq::Contact& c, py::handle v) {
                c.finger = to_string(v, "Contact.finger", "a string (the name of a finger)");
            })
        .def_property(
            "normal", [](const tgq::Contact& c) { return Eigen::Vector3d(c.normal); },
            [](tgq::Contact& c, py::handle v) { c.normal = to_vector3(v, "Contact.normal"); },
            "inward surface normal (as given; normalised where used)")
        .def_property(
            "friction", [](const tgq::Contact& c) { return c.friction; },
            [](tgq::Contact& c, py::handle v) { c.friction = to_double(v, "Contact.friction", "a number > 0"); })
        .def_property(
            "cone_edges", [](const tgq::Contact& c) { return c.cone_edges; },
            [](tgq::Contact& c, py::handle v) { c.cone_edges = to_int(v, "Contact.cone_edges", "an integer >= 3"); })
        .def_property(
            "cone_reference",
            [](const tgq::Contact& c) {
                return c.has_cone_reference ? py::cast(Eigen::Vector3d(c.cone_reference)) : py::object(py::none());
            },
            [](tgq::Contact& c, py::handle v) {
                c.has_cone_reference = !v.is_none();
                c.cone_reference =
                    c.has_cone_reference ? to_vector3(v, "Contact.cone_reference") : Eigen::Vector3d::UnitX();
            },
            "vector orienting the pyramid, or None for the spec's default")
        .def_property(
            "torsional_friction", [](const tgq::Contact& c) { return c.torsional_friction; },
            [](tgq::Contact& c, py::handle v) {
                c.torsional_friction = to_double(v, "Contact.torsional_friction", "a number >= 0");
            })
        .def("__repr__",
             [](const tgq::Contact& c) {
                 std::string s = "Contact(finger=" + py::repr(py::str(c.finger)).cast<std::string>() + ", normal=[" +
                                 num_repr(c.normal[0]) + ", " + num_repr(c.normal[1]) + ", " + num_repr(c.normal[2]) +
                                 "], friction=" + num_repr(c.friction) +
                                 ", cone_edges=" + std::to_string(c.cone_edges);
                 if (c.torsional_friction != 0) s += ", torsional_friction=" + num_repr(c.torsional_friction);
                 return s + ")";
             })
        .def(py::pickle(
            [](const tgq::Contact& c) {
                return py::make_tuple(c.finger, Eigen::Vector3d(c.normal), c.friction, c.cone_edges,
                                      c.has_cone_reference ? py::cast(Eigen::Vector3d(c.cone_reference))
                                                           : py::object(py::none()),
                                      c.torsional_friction);
            },
            [](const py::tuple& t) {
                if (t.size() != 6)
                    throw tgq::InvalidInput("Contact.__setstate__", "a tuple of 6 fields", short_repr(t));
                return make_contact(t[0], t[1], t[2], t[3], t[4], t[5]);
            }));

    py::class_<tgq::Grasp>(m, "Grasp",
                           "A complete grasp: fingers, contacts and torque scaling (w = [f; lambda d x f]). "
                           "The constructor validates everything; after changing properties call validate().")
        .def(py::init([](py::handle fingers, py::handle contacts, py::handle torque_scale,
                         py::handle characteristic_length, py::handle torque_origin) {
                 tgq::Grasp g;
                 g.fingers = to_list_of<tgq::Finger>(fingers, "Grasp.fingers", "Finger");
                 g.contacts = to_list_of<tgq::Contact>(contacts, "Grasp.contacts", "Contact");
                 g.torque_scale = resolve_torque_scale(torque_scale, characteristic_length);
                 g.torque_origin = to_vector3(torque_origin, "Grasp.torque_origin");
                 tgq::validate(g);
                 return g;
             }),
             "fingers"_a, "contacts"_a, "torque_scale"_a = py::none(), "characteristic_length"_a = py::none(),
             "torque_origin"_a = py::make_tuple(0.0, 0.0, 0.0),
             "Builds and validates a grasp. Give torque_scale (lambda) or characteristic_length (r, "
             "lambda = 1/r); if both, they must agree to 1e-12 relative. Raises InvalidInputError naming "
             "the first offending field, e.g. 'contacts[1].normal'.")
        .def_property(
            "fingers", [](const tgq::Grasp& g) { return py::cast(g.fingers); },
            [](tgq::Grasp& g, py::handle v) { g.fingers = to_list_of<tgq::Finger>(v, "Grasp.fingers", "Finger"); },
            "list of copies of the fingers; assign a list to change them")
        .def_property(
            "contacts", [](const tgq::Grasp& g) { return py::cast(g.contacts); },
            [](tgq::Grasp& g, py::handle v) {
                g.contacts = to_list_of<tgq::Contact>(v, "Grasp.contacts", "Contact");
            },
            "list of copies of the contacts; assign a list to change them")
        .def_property(
            "torque_scale", [](const tgq::Grasp& g) { return g.torque_scale; },
            [](tgq::Grasp& g, py::handle v) { g.torque_scale = to_double(v, "Grasp.torque_scale", "a number > 0"); },
            "lambda, turning torque (N m) into force units")
        .def_property(
            "torque_origin", [](const tgq::Grasp& g) { return Eigen::Vector3d(g.torque_origin); },
            [](tgq::Grasp& g, py::handle v) { g.torque_origin = to_vector3(v, "Grasp.torque_origin"); },
            "point about which object torques are taken")
        .def("finger_index", &tgq::Grasp::finger_index, "name"_a, "Index of the finger called name, or -1.")
        .def("validate", [](const tgq::Grasp& g) { tgq::validate(g); },
             "Checks every field; raises InvalidInputError naming the first offending one.")
        .def("to_json", [](const tgq::Grasp& g) { return tgq::to_json(g); },
             "The grasp as tgq-grasp/1 JSON text; parse_grasp reads it back bit for bit.")
        .def("__repr__",
             [](const tgq::Grasp& g) {
                 std::string names;
                 for (const auto& f : g.fingers)
                     names += (names.empty() ? "" : ", ") + py::repr(py::str(f.name)).cast<std::string>();
                 return "Grasp(fingers=[" + names + "], contacts=" + std::to_string(g.contacts.size()) +
                        ", torque_scale=" + num_repr(g.torque_scale) + ")";
             })
        // JSON text is the state: it is exact (17 digits) and is validated
        // again on arrival in the worker process.
        .def(py::pickle([](const tgq::Grasp& g) { return tgq::to_json(g); },
                        [](const std::string& text) { return tgq::parse_grasp(text, "json"); }));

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
        "path"_a, "Reads a tgq-grasp/1 file (.json or .toml) and validates it.");
    m.def("parse_grasp", &tgq::parse_grasp, "text"_a, "format"_a = "json",
          "Parses tgq-grasp/1 text; format is \"json\" or \"toml\". The result is validated.");
}
