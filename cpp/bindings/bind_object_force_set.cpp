#include <pybind11/pybind11.h>

#include "arithmetic.hpp"
#include "tgq/object_force_set.hpp"

namespace py = pybind11;

void bind_object_force_set(py::module_& m) {
    m.def("object_force_set", &tgq::object_force_set, py::arg("grasp"), py::arg("contact"),
          py::arg("arithmetic") = "float", tgq_py::ReleaseGil());
}
