#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "tgq/simplify.hpp"

namespace py = pybind11;

void bind_simplify(py::module_& m) {
    m.def("simplify_force_set", &tgq::simplify_force_set, py::arg("set"), py::arg("max_vertices"),
          py::arg("conservative") = false, py::arg("arithmetic") = "float", tgq_py::ReleaseGil());
    m.def("simplified_object_force_set", &tgq::simplified_object_force_set, py::arg("grasp"), py::arg("contact"),
          py::arg("max_vertices"), py::arg("conservative") = false, py::arg("arithmetic") = "float",
          tgq_py::ReleaseGil());
}
