#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "tgq/friction_cone.hpp"

namespace py = pybind11;

void bind_friction_cone(py::module_& m) {
    m.def("friction_cone", &tgq::friction_cone, py::arg("grasp"), py::arg("contact"));
}
