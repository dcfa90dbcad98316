#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "rational.hpp"
#include "tgq/contact_wrenches.hpp"

namespace py = pybind11;

void bind_contact_wrenches(py::module_& m) {
    py::class_<tgq::ContactWrenches>(m, "ContactWrenches")
        .def_readonly("point", &tgq::ContactWrenches::point)
        .def_readonly("normal", &tgq::ContactWrenches::normal)
        .def_readonly("wrenches", &tgq::ContactWrenches::wrenches)
        .def_property_readonly("exact_wrenches",
                               [](const tgq::ContactWrenches& w) { return tgq_py::rationals(w.exact_wrenches); });
    m.def("contact_wrenches", &tgq::contact_wrenches, py::arg("grasp"), py::arg("contact"),
          py::arg("arithmetic") = "float", tgq_py::ReleaseGil());
}
