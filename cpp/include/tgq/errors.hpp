// Typed errors of tgq. Every error raised for bad input names the offending
// field, what was expected and what arrived, so a user can fix the file
// without reading a traceback. The Python bindings register these once and
// map them to tgq.InvalidInputError, tgq.DegenerateInputError and
// tgq.NumericalError (all subclasses of tgq.TgqError).
#pragma once

#include <stdexcept>
#include <string>

namespace tgq {

/// Base of every error tgq throws on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The input breaks the grasp-format contract (missing key, wrong shape,
/// NaN, out-of-range value, ...). `field()` is the dotted path of the
/// offending field, e.g. "contacts[1].normal".
class InvalidInput : public Error {
public:
    InvalidInput(std::string field, const std::string& expected, const std::string& got)
        : Error(field + ": expected " + expected + ", got " + got), field_(std::move(field)) {}
    const std::string& field() const noexcept { return field_; }

private:
    std::string field_;
};

/// The input is well formed but geometrically unusable for the requested
/// computation (e.g. a singular Jacobian at the posture).
class DegenerateInput : public Error {
public:
    DegenerateInput(std::string field, const std::string& message)
        : Error(field + ": " + message), field_(std::move(field)) {}
    const std::string& field() const noexcept { return field_; }

private:
    std::string field_;
};

/// A floating-point computation could not reach a trustworthy answer
/// (the exact path never throws this).
class NumericalFailure : public Error {
public:
    using Error::Error;
};

}  // namespace tgq
