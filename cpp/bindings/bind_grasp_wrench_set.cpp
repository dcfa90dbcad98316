#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "rational.hpp"
#include "tgq/grasp_wrench_set.hpp"

namespace py = pybind11;

void bind_grasp_wrench_set(py::module_& m) {
    using W = tgq::GraspWrenchSet;
    py::class_<W>(m, "GraspWrenchSet")
        .def_readonly("dimension", &W::dimension)
        .def_readonly("vertices", &W::vertices)
        .def_readonly("normals", &W::normals)
        .def_readonly("offsets", &W::offsets)
        .def_readonly("facet_vertices", &W::facet_vertices)
        .def_readonly("simplices", &W::simplices)
        .def_readonly("volume", &W::volume)
        .def_readonly("quality", &W::quality)
        .def_readonly("force_closure", &W::force_closure)
        .def_property_readonly("volume_exact", [](const W& w) { return tgq_py::rational_or_none(w.volume_exact); })
        .def_property_readonly("quality_squared_exact",
                               [](const W& w) { return tgq_py::rational_or_none(w.quality_squared_exact); })
        .def_readonly("arithmetic", &W::arithmetic)
        .def_readonly("certificate", &W::certificate)
        .def_readonly("float_volume", &W::float_volume);
    m.def("grasp_wrench_set", &tgq::grasp_wrench_set, py::arg("grasp"), py::arg("arithmetic") = "float",
          py::arg("certified") = false, tgq_py::ReleaseGil());
}
