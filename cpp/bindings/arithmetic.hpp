// Shared by the bindings: tgq::Arithmetic as a Python argument. Every stage
// takes tgq.Arithmetic (FLOAT, EXACT; registered in bind_polytope.cpp, next
// to the declaration in polytope.hpp) or its spelling "float" / "exact".
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "tgq/errors.hpp"
#include "tgq/polytope.hpp"

inline tgq::Arithmetic parse_arithmetic(pybind11::handle a) {
    namespace py = pybind11;
    if (py::isinstance<tgq::Arithmetic>(a)) return a.cast<tgq::Arithmetic>();
    const std::string expected = "tgq.Arithmetic, \"float\" or \"exact\"";
    if (!py::isinstance<py::str>(a)) throw tgq::InvalidInput("arithmetic", expected, py::repr(a).cast<std::string>());
    const auto s = a.cast<std::string>();
    if (s == "float") return tgq::Arithmetic::Float;
    if (s == "exact") return tgq::Arithmetic::Exact;
    throw tgq::InvalidInput("arithmetic", expected, "\"" + s + "\"");
}
