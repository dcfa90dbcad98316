// Shared by the bindings: the Python spelling of tgq::Arithmetic.
#pragma once

#include <string>

#include "tgq/errors.hpp"
#include "tgq/polytope.hpp"

inline tgq::Arithmetic parse_arithmetic(const std::string& s) {
    if (s == "float") return tgq::Arithmetic::Float;
    if (s == "exact") return tgq::Arithmetic::Exact;
    throw tgq::InvalidInput("arithmetic", "\"float\" or \"exact\"", "\"" + s + "\"");
}
