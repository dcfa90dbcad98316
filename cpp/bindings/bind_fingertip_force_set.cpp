#include <pybind11/pybind11.h>

#include "arithmetic.hpp"
#include "tgq/fingertip_force_set.hpp"

namespace py = pybind11;

void bind_fingertip_force_set(py::module_& m) {
    m.def("fingertip_force_set",
          [](const tgq::Grasp& g, int finger, py::handle arithmetic) {
              const auto a = parse_arithmetic(arithmetic);
              py::gil_scoped_release release;
              return tgq::fingertip_force_set(g, finger, a);
          },
          py::arg("grasp"), py::arg("finger"), py::arg("arithmetic") = "float");
}
