#include <pybind11/pybind11.h>

#include "arithmetic.hpp"
#include "tgq/object_force_set.hpp"

namespace py = pybind11;

void bind_object_force_set(py::module_& m) {
    m.def("object_force_set",
          [](const tgq::Grasp& g, int contact, py::handle arithmetic) {
              const auto a = parse_arithmetic(arithmetic);
              py::gil_scoped_release release;
              return tgq::object_force_set(g, contact, a);
          },
          py::arg("grasp"), py::arg("contact"), py::arg("arithmetic") = "float");
}
