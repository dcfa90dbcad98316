// Shared by the bindings: exact results reach Python as fractions.Fraction.
// The core hands exact numbers over as "p/q" text (the public headers hold no
// GMP type); a binding wraps such a field in tgq_py::Rational, and this one
// caster turns it into a Fraction. An empty text (no exact value, e.g. float
// arithmetic) becomes None through rational_or_none.
#pragma once

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace tgq_py {

struct Rational {
    std::string text;  ///< "p/q" or "p", as GMP writes an mpq_class
};

inline std::optional<Rational> rational_or_none(const std::string& text) {
    if (text.empty()) return std::nullopt;
    return Rational{text};
}

template <std::size_t N>
std::vector<std::array<Rational, N>> rationals(const std::vector<std::array<std::string, N>>& rows) {
    std::vector<std::array<Rational, N>> out(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i)
        for (std::size_t j = 0; j < N; ++j) out[i][j].text = rows[i][j];
    return out;
}

}  // namespace tgq_py

namespace pybind11::detail {

template <>
struct type_caster<tgq_py::Rational> {
    PYBIND11_TYPE_CASTER(tgq_py::Rational, const_name("fractions.Fraction"));

    // Results only: nothing takes a Rational argument.
    bool load(handle, bool) { return false; }

    static handle cast(const tgq_py::Rational& r, return_value_policy, handle) {
        // Looked up once and kept for the life of the process (never released,
        // so no reference is dropped after the interpreter has shut down).
        static PyObject* fraction = object(module_::import("fractions").attr("Fraction")).release().ptr();
        return reinterpret_borrow<object>(fraction)(str(r.text)).release();
    }
};

}  // namespace pybind11::detail
