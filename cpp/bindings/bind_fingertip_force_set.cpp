#include <pybind11/pybind11.h>

#include "arithmetic.hpp"
#include "tgq/fingertip_force_set.hpp"

namespace py = pybind11;

void bind_fingertip_force_set(py::module_& m) {
    m.def("fingertip_force_set", &tgq::fingertip_force_set, py::arg("grasp"), py::arg("finger"),
          py::arg("arithmetic") = "float", tgq_py::ReleaseGil());
}
