#pragma once
// The decision record: what the controller saw, in which state it is, what it
// commands and why. One per Controller::Step call.

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "robot/ctcr_model.h"

namespace ctcr::controller {

/// The paper's four states.
enum class ControlState { kHoming, kMoveToLiquid, kSuctionLiquid, kFinishSuction };
/// "homing", "move_to_liquid", "suction_liquid", "finish_suction".
const char* ToString(ControlState s);
std::optional<ControlState> ControlStateFromString(std::string_view name);

/// What became of the frame handed to Step().
enum class FrameStatus {
  kFresh,        ///< new, well-formed, plausible: used for a decision
  kMissing,      ///< no frame arrived (nullptr)
  kStale,        ///< stamp not newer than the last used frame's
  kInvalid,      ///< wrong size, missing buffers, non-finite stamp
  kImplausible,  ///< e.g. most of the image "liquid" (lens covered, all red)
};
/// "fresh", "missing", "stale", "invalid", "implausible".
const char* ToString(FrameStatus s);

enum class CommandKind {
  kHold,    ///< keep the previous joint targets
  kStep,    ///< move the tip by step_m along direction_B (via IK)
  kGoHome,  ///< joint targets = home joints
};
/// "hold", "step", "go_home".
const char* ToString(CommandKind k);

struct Command {
  CommandKind kind = CommandKind::kHold;
  Eigen::Vector3d direction_B = Eigen::Vector3d::Zero();  ///< unit, base frame (kStep)
  double step_m = 0.0;                                    ///< m (kStep)
};

/// Everything the vision found in the frame (zeros when there was no fresh frame).
struct Detections {
  FrameStatus frame_status = FrameStatus::kMissing;
  std::string frame_problem;        ///< why the frame was not used ("" when fresh)
  // Liquid.
  int liquid_px = 0;
  double liquid_fraction = 0.0;
  int region_count = 0;
  int excluded_regions = 0;  ///< regions at given-up places (not targets)
  bool liquid_found = false;
  int target_area_px = 0;
  Eigen::Vector2d target_px = Eigen::Vector2d::Zero();
  bool target_has_depth = false;
  Eigen::Vector3d p_B_target = Eigen::Vector3d::Zero();  ///< liquid surface point, m
  bool target_hidden = false;  ///< the current target is behind the robot (kept, not re-planned)
  // Robot.
  int tube_px = 0;
  bool green_visible = false;
  bool yellow_visible = false;
  int green_px = 0;
  int yellow_px = 0;
  std::string tip_source = "model";  ///< "green+yellow", "green", "yellow", "model", "model+offset"
  Eigen::Vector3d p_B_tip = Eigen::Vector3d::Zero();  ///< tip used for the decision, m
  Eigen::Vector3d p_B_tip_model = Eigen::Vector3d::Zero();  ///< nominal FK at q_measured, m
  bool tip_in_image = false;
  Eigen::Vector2d tip_px = Eigen::Vector2d::Zero();
  int liquid_px_around_tip = 0;     ///< liquid pixels in the window around tip_px
};

struct Decision {
  double stamp_s = 0.0;               ///< the frame's stamp (the last one when none)
  ControlState previous_state = ControlState::kHoming;
  ControlState state = ControlState::kHoming;  ///< after this step
  Detections detections;
  Command command;
  std::string reason;
  robot::Joints q_target = robot::Joints::Zero();  ///< always within the joint limits
  bool ik_attempted = false;
  bool ik_converged = false;
  bool ik_used_table = false;
  int ik_iterations = 0;
  double ik_residual_m = 0.0;
};

}  // namespace ctcr::controller
