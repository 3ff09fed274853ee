#pragma once
// The closed-loop controller: a fixed configuration (config, calibration,
// nominal robot model, segmenter) plus changing state (decision memory, FK
// warm start, last stamp, last joint targets). One Step per camera frame (or
// per missed frame), on simulated, recorded or live input alike.

#include <memory>
#include <optional>

#include "controller/controller_config.h"
#include "controller/decision.h"
#include "controller/decision_unit.h"
#include "controller/frame.h"
#include "controller/segmenter.h"
#include "robot/hybrid_ik.h"
#include "robot/kinematics.h"

namespace ctcr::controller {

/// Counters over the controller's life (counted warnings, never exceptions).
struct ControllerStatus {
  int steps = 0;
  int fresh_frames = 0;
  int missing_frames = 0;
  int stale_frames = 0;
  int invalid_frames = 0;
  int implausible_frames = 0;
  int invalid_joint_readings = 0;
  int fk_failures = 0;
  int ik_failures = 0;
  int ik_table_fallbacks = 0;
};

class Controller {
 public:
  /// `table` (nullable): the hybrid IK's lookup table; without it IK is WDLS only.
  /// `segmenter` (nullable): tube/ring segmentation; default ColourSegmenter.
  /// @throws std::invalid_argument on a bad calibration, config or home pose.
  Controller(const ControllerConfig& config, const CameraCalibration& calibration,
             const robot::CtcrModel& model,
             std::shared_ptr<const robot::LookupTable> table = nullptr,
             std::shared_ptr<const Segmenter> segmenter = nullptr);

  /// One cycle: vision on the frame (nullptr = none arrived), decision, IK.
  /// Never throws on bad input; the decision says what was done and why, and
  /// its q_target is always within the joint limits.
  Decision Step(const Frame* frame_or_null, const robot::Joints& q_measured);

  ControlState state() const { return memory_.state; }
  bool finished() const { return memory_.state == ControlState::kFinishSuction; }
  /// Whether the next Step may finish the suction (MayFinish).
  bool may_finish_next_step() const { return MayFinish(config_.decision, memory_); }
  const DecisionMemory& memory() const { return memory_; }
  const ControllerStatus& status() const { return status_; }
  const ControllerConfig& config() const { return config_; }
  const CameraCalibration& calibration() const { return calib_; }
  const robot::CtcrModel& model() const { return ik_.model(); }
  const robot::Joints& home_joints() const { return q_home_; }
  /// Unit "down" (into the liquid) in the base frame.
  const Eigen::Vector3d& down_B() const { return down_B_; }

 private:
  // Fixed.
  ControllerConfig config_;
  CameraCalibration calib_;
  robot::HybridIk ik_;
  std::shared_ptr<const Segmenter> segmenter_;
  robot::Joints q_home_;
  Eigen::Vector3d down_B_;
  // Changing.
  DecisionMemory memory_;
  ControllerStatus status_;
  robot::FkState fk_state_;
  bool have_stamp_ = false;
  double last_stamp_s_ = 0.0;
  bool have_target_ = false;
  robot::Joints q_target_ = robot::Joints::Zero();
  bool have_offset_ = false;
  Eigen::Vector3d offset_B_ = Eigen::Vector3d::Zero();  ///< vision tip - model tip, m
  /// The tip of the last FK of the joint readings that converged; empty before one has.
  std::optional<Eigen::Isometry3d> X_B_tip_converged_;
};

}  // namespace ctcr::controller
