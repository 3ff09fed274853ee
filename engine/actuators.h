#pragma once
// Joint actuators: each joint moves toward its target at bounded speed.

#include "robot/ctcr_model.h"

namespace ctcr::engine {

/// Per-joint speed limits (rad/s for rotations, m/s for translations).
using JointSpeeds = robot::Joints;

/// Moves q toward target by at most speed * dt per joint; lands exactly on
/// the target when it is within reach. Returns the new joints.
robot::Joints StepActuators(const robot::Joints& q, const robot::Joints& target,
                            const JointSpeeds& max_speed, double dt_s);

}  // namespace ctcr::engine
