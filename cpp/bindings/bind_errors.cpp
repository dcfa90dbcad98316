// The typed error hierarchy, registered once: C++ tgq::Error subclasses
// become tgq.TgqError subclasses (which are also ValueError/ArithmeticError
// so generic handlers still work).
#include <pybind11/pybind11.h>

#include "tgq/errors.hpp"

namespace py = pybind11;

void bind_errors(py::module_& m) {
    static py::exception<tgq::Error> base(m, "TgqError", PyExc_Exception);
    static py::object invalid = py::reinterpret_steal<py::object>(PyErr_NewException(
        "tgq._core.InvalidInputError", py::make_tuple(base, py::handle(PyExc_ValueError)).ptr(), nullptr));
    static py::object degenerate = py::reinterpret_steal<py::object>(PyErr_NewException(
        "tgq._core.DegenerateInputError", py::make_tuple(base, py::handle(PyExc_ValueError)).ptr(), nullptr));
    static py::object numerical = py::reinterpret_steal<py::object>(PyErr_NewException(
        "tgq._core.NumericalError", py::make_tuple(base, py::handle(PyExc_ArithmeticError)).ptr(), nullptr));
    m.attr("InvalidInputError") = invalid;
    m.attr("DegenerateInputError") = degenerate;
    m.attr("NumericalError") = numerical;
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const tgq::InvalidInput& e) {
            py::object err = invalid(e.what());
            err.attr("field") = e.field();
            PyErr_SetObject(invalid.ptr(), err.ptr());
        } catch (const tgq::DegenerateInput& e) {
            py::object err = degenerate(e.what());
            err.attr("field") = e.field();
            PyErr_SetObject(degenerate.ptr(), err.ptr());
        } catch (const tgq::NumericalFailure& e) {
            PyErr_SetString(numerical.ptr(), e.what());
        } catch (const tgq::Error& e) {
            PyErr_SetString(base.ptr(), e.what());
        }
    });
}
