#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "tgq/simplify.hpp"

namespace py = pybind11;

void bind_simplify(py::module_& m) {
    m.def("simplify_force_set",
          [](const tgq::Polytope3& set, int max_vertices, bool conservative, py::handle arithmetic) {
              const auto a = parse_arithmetic(arithmetic);
              py::gil_scoped_release release;
              return tgq::simplify_force_set(set, max_vertices, conservative, a);
          },
          py::arg("set"), py::arg("max_vertices"), py::arg("conservative") = false, py::arg("arithmetic") = "float");
    m.def("simplified_object_force_set",
          [](const tgq::Grasp& g, int contact, int max_vertices, bool conservative, py::handle arithmetic) {
              const auto a = parse_arithmetic(arithmetic);
              py::gil_scoped_release release;
              return tgq::simplified_object_force_set(g, contact, max_vertices, conservative, a);
          },
          py::arg("grasp"), py::arg("contact"), py::arg("max_vertices"), py::arg("conservative") = false,
          py::arg("arithmetic") = "float");
}
