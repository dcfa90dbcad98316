#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "arithmetic.hpp"
#include "rational.hpp"
#include <cmath>
#include <string>

#include "tgq/errors.hpp"
#include "tgq/quality.hpp"

namespace py = pybind11;

void bind_quality(py::module_& m) {
    py::class_<tgq::ContactSummary>(m, "ContactSummary")
        .def_readonly("fingertip_vertices", &tgq::ContactSummary::fingertip_vertices)
        .def_readonly("object_vertices", &tgq::ContactSummary::object_vertices)
        .def_readonly("wrenches", &tgq::ContactSummary::wrenches);
    py::class_<tgq::BindingFacet>(m, "BindingFacet")
        .def_readonly("normal", &tgq::BindingFacet::normal)
        .def_readonly("offset", &tgq::BindingFacet::offset)
        .def_readonly("support", &tgq::BindingFacet::support);
    using R = tgq::QualityResult;
    py::class_<R>(m, "QualityResult")
        .def_readonly("value", &R::value)
        .def_readonly("force_closure", &R::force_closure)
        .def_readonly("arithmetic", &R::arithmetic)
        .def_property_readonly("value_squared",
                               [](const R& r) {
                                   // +inf (a whole hand's set that is all of wrench space) has no Fraction.
                                   if (r.value_squared == "inf") return py::object(py::float_(INFINITY));
                                   return py::cast(tgq_py::rational_or_none(r.value_squared));
                               })
        .def_readonly("contacts", &R::contacts)
        .def_readonly("has_binding", &R::has_binding)
        .def_readonly("binding", &R::binding)
        .def_readonly("iterations", &R::iterations)
        .def_readonly("support_queries", &R::support_queries)
        .def_readonly("hull_vertices", &R::hull_vertices)
        .def_readonly("certificate", &R::certificate)
        .def_readonly("float_value", &R::float_value)
        .def_readonly("exact_route", &R::exact_route)
        .def_readonly("ties", &R::ties)
        .def_readonly("route", &R::route)
        .def_readonly("bounded", &R::bounded)
        .def_readonly("recession_directions", &R::recession_directions);
    m.def("quality",
          [](const tgq::Grasp& g, tgq::Arithmetic arithmetic, bool certified, int max_iterations, int simplify,
             bool conservative, bool exact_search, bool ties, const std::string& route) {
              tgq::QualityOptions o;
              if (route == "auto") o.route = tgq::Route::Auto;
              else if (route == "sum") o.route = tgq::Route::Sum;
              else if (route == "lp") o.route = tgq::Route::LP;
              else throw tgq::InvalidInput("route", "\"auto\", \"sum\" or \"lp\"", "\"" + route + "\"");
              o.simplify = simplify;
              o.conservative = conservative;
              o.arithmetic = arithmetic;
              o.certified = certified;
              o.max_iterations = max_iterations;
              o.exact_search = exact_search;
              o.ties = ties;
              return tgq::quality(g, o);
          },
          py::arg("grasp"), py::arg("arithmetic") = "float", py::arg("certified") = false,
          py::arg("max_iterations") = 200000, py::arg("simplify") = 0, py::arg("conservative") = false,
          py::arg("exact_search") = false, py::arg("ties") = false, py::arg("route") = "auto", tgq_py::ReleaseGil());
}
