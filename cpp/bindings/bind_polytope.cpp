#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "rational.hpp"
#include "tgq/polytope.hpp"

namespace py = pybind11;

void bind_polytope(py::module_& m) {
    py::enum_<tgq::Arithmetic>(m, "Arithmetic", "The number type a computation runs in; both run the same code.")
        .value("FLOAT", tgq::Arithmetic::Float, "double with relative tolerances")
        .value("EXACT", tgq::Arithmetic::Exact, "GMP rationals from the once-rounded inputs on");
    py::class_<tgq::Polytope3>(m, "Polytope3", "A convex polytope in R^3 (force set), merged faces CCW from outside.")
        .def_readonly("dimension", &tgq::Polytope3::dimension)
        .def_readonly("vertices", &tgq::Polytope3::vertices)
        .def_readonly("faces", &tgq::Polytope3::faces)
        .def_readonly("normals", &tgq::Polytope3::normals)
        .def_readonly("offsets", &tgq::Polytope3::offsets)
        .def_property_readonly("exact_vertices",
                               [](const tgq::Polytope3& p) { return tgq_py::rationals(p.exact_vertices); })
        .def("__repr__", [](const tgq::Polytope3& p) {
            return "<Polytope3 dimension=" + std::to_string(p.dimension) + " vertices=" + std::to_string(p.vertices.rows()) +
                   " faces=" + std::to_string(p.faces.size()) + ">";
        });
}
