// Reading and writing `tgq-grasp/1` files (JSON or TOML, see the spec).
// Every structural problem (missing key, wrong type or shape, unknown key
// value) is reported as tgq::InvalidInput naming the field path, e.g.
// "contacts[1].normal: expected 3 numbers, got 2"; semantic checks are then
// done by tgq::validate, so a parsed grasp is always valid.
#pragma once

#include <string>

#include "tgq/grasp.hpp"

namespace tgq {

/// Reads a grasp file; the format follows the extension (.json or .toml).
Grasp read_grasp(const std::string& path);

/// Parses grasp text; `format` is "json" or "toml".
Grasp parse_grasp(const std::string& text, const std::string& format);

/// Serialises a grasp as `tgq-grasp/1` JSON (round-trips through parse_grasp
/// bit for bit: doubles are written with 17 significant digits).
std::string to_json(const Grasp& grasp);

}  // namespace tgq
