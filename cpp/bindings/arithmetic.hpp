// Shared by the bindings: tgq::Arithmetic as a Python argument. Every stage
// takes tgq.Arithmetic (FLOAT, EXACT; registered in bind_polytope.cpp, next
// to the declaration in polytope.hpp) or its spelling "float" / "exact".
//
// The conversion is a type caster, so a stage is bound as its own function
// pointer (m.def(name, &tgq::stage, args..., kReleaseGil)) with no lambda of
// its own: the arithmetic is parsed while the arguments are loaded, and the
// stage then runs with the GIL released. Every translation unit that passes
// an Arithmetic to or from Python must include this header (one caster for
// the type in the whole module).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "tgq/errors.hpp"
#include "tgq/polytope.hpp"

namespace pybind11::detail {

template <>
struct type_caster<tgq::Arithmetic> {
    PYBIND11_TYPE_CASTER(tgq::Arithmetic, const_name("tgq.Arithmetic"));

    // A wrong value is the caller's mistake, not a failed overload: it raises
    // InvalidInputError naming the field rather than pybind11's TypeError.
    bool load(handle src, bool convert) {
        // (The generic caster would take None as a null pointer.)
        type_caster_enum_type<tgq::Arithmetic> as_enum;
        if (!src.is_none() && as_enum.load(src, convert)) {
            value = static_cast<tgq::Arithmetic&>(as_enum);
            return true;
        }
        const std::string expected = "tgq.Arithmetic, \"float\" or \"exact\"";
        if (!isinstance<str>(src)) throw tgq::InvalidInput("arithmetic", expected, repr(src).cast<std::string>());
        const auto s = src.cast<std::string>();
        if (s == "float") value = tgq::Arithmetic::Float;
        else if (s == "exact") value = tgq::Arithmetic::Exact;
        else throw tgq::InvalidInput("arithmetic", expected, "\"" + s + "\"");
        return true;
    }

    static handle cast(tgq::Arithmetic a, return_value_policy policy, handle parent) {
        return type_caster_enum_type<tgq::Arithmetic>::cast(a, policy, parent);
    }
};

}  // namespace pybind11::detail

namespace tgq_py {

/// The stages hold no Python object while they run: the GIL is released
/// after the arguments are converted.
using ReleaseGil = pybind11::call_guard<pybind11::gil_scoped_release>;

}  // namespace tgq_py
