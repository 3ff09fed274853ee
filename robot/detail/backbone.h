#pragma once
// Internal to ctcr::robot: the sampled backbone from integration nodes.

#include <vector>

#include "robot/detail/shooting.h"
#include "robot/kinematics.h"

namespace ctcr::robot::detail {

/// Backbone between integration nodes: cubic Hermite positions (the tangents
/// are the frames' z axes) and slerped frames, so that samples are at most
/// backbone_spacing_mm apart; nodes themselves are exact. `segments` are the
/// ones the nodes' `segment` indices refer to (their outermost tube sets the radius).
void SampleBackbone(const CtcrModel& model, const Segment* segments, int n_segments, double s_tip,
                    const std::vector<Node>& nodes, std::vector<BackbonePoint>* out);

}  // namespace ctcr::robot::detail
