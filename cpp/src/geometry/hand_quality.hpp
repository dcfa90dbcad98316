// The LP route of the quality stage (private): any grasp, including
// whole hands with shared tendons, parent chains and unbounded sets.
#pragma once

#include "tgq/grasp.hpp"
#include "tgq/quality.hpp"

namespace tgq::detail {

/// quality() of a valid grasp at the unit tension scale, through one support
/// linear program per query (hand_support.hpp); see hand_quality.cpp.
QualityResult hand_quality(const Grasp& grasp, const QualityOptions& options);

}  // namespace tgq::detail
