#pragma once
// Command path: a base-frame tip step -> the robot's hybrid IK on the
// controller's own nominal model -> joint targets inside the joint limits.

#include <string>

#include <Eigen/Core>

#include "controller/decision.h"
#include "robot/hybrid_ik.h"

namespace ctcr::controller {

struct CommandRequest {
  Command command;
  robot::Joints q_measured = robot::Joints::Zero();  ///< IK starts here
  robot::Joints q_hold = robot::Joints::Zero();      ///< targets kept by kHold and on failure
  robot::Joints q_home = robot::Joints::Zero();
  /// Nominal-model tip at q_measured, m: the step is applied to it, so a
  /// registration error between model and plant does not enter the step.
  Eigen::Vector3d p_B_tip_model = Eigen::Vector3d::Zero();
  double max_residual_m = 3e-4;  ///< IK results farther than this from the target fail
};

/// The next leg home: the tubes retract to the home translations at their
/// measured rotations, then turn home. Turning them deep in the phantom would
/// sweep the tip across its walls (and, where the tubes snap, through them).
robot::Joints HomeLeg(const robot::CtcrModel& model, const robot::Joints& q_measured,
                      const robot::Joints& q_home);

struct CommandResult {
  robot::Joints q_target = robot::Joints::Zero();  ///< always IsValid()
  bool ok = true;            ///< false: IK failed and q_target = q_hold
  bool ik_attempted = false;
  robot::IkResult ik;
  std::string problem;       ///< "" when ok
};

/// @throws std::invalid_argument if q_hold or q_home break the joint limits
///   (the caller's invariant: they were produced by this path or checked).
CommandResult ToJointTargets(const robot::HybridIk& ik, const CommandRequest& request,
                             robot::FkState* fk_state);

}  // namespace ctcr::controller
