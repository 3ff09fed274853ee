#include "controller/controller.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "controller/blood_segmentation.h"
#include "controller/camera_geometry.h"
#include "controller/colour_segmenter.h"
#include "controller/command_path.h"
#include "controller/liquid_window.h"
#include "controller/tip_estimator.h"
#include "robot/joint_limits.h"

namespace ctcr::controller {

namespace {

void CheckCalibration(const CameraCalibration& c) {
  if (c.width <= 0 || c.height <= 0)
    throw std::invalid_argument("CameraCalibration: width and height must be > 0, got " +
                                std::to_string(c.width) + "x" + std::to_string(c.height));
  if (!(c.fx > 0.0) || !(c.fy > 0.0) || !std::isfinite(c.fx) || !std::isfinite(c.fy))
    throw std::invalid_argument("CameraCalibration: fx and fy must be finite and > 0");
  if (!std::isfinite(c.cx) || !std::isfinite(c.cy))
    throw std::invalid_argument("CameraCalibration: cx and cy must be finite");
  const Eigen::Matrix3d R = c.X_B_camera.linear();
  // A rotation read from text with ~1e-9 round-off still passes.
  constexpr double kOrthonormalTol = 1e-6;
  if (!c.X_B_camera.matrix().allFinite() ||
      (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > kOrthonormalTol ||
      R.determinant() < 0.0)
    throw std::invalid_argument("CameraCalibration: X_B_camera is not a rigid transform");
}

robot::Joints HomeJoints(const ControllerConfig& c, const robot::CtcrModel& model) {
  robot::Joints q = model.Home();
  if (!c.home_from_model) {
    for (int i = 0; i < 3; ++i) {
      q[i] = c.home_alpha_rad[i];
      q[3 + i] = c.home_beta_mm[i] * 1e-3;
    }
  }
  if (!q.allFinite() || !robot::IsValid(model, q))
    throw std::invalid_argument(
        "ControllerConfig: home joints (home_alpha_rad, home_beta_mm) are outside the joint limits");
  return q;
}

Eigen::Vector3d DownInBase(const ControllerConfig& c, const CameraCalibration& calib) {
  if (c.down_axis == "camera_optical_axis") return calib.X_B_camera.linear().col(2).normalized();
  if (c.down_axis != "base_vector")
    throw std::invalid_argument("ControllerConfig: down_axis '" + c.down_axis +
                                "' is not one of: camera_optical_axis, base_vector");
  const Eigen::Vector3d d(c.down_B[0], c.down_B[1], c.down_B[2]);
  if (!(d.norm() > 1e-9)) throw std::invalid_argument("ControllerConfig: down_B must not be zero");
  return d.normalized();
}

/// Joints within (tol_rad, tol_m) of each other, element-wise.
bool Near(const robot::Joints& a, const robot::Joints& b, double tol_rad, double tol_m) {
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(a[i] - b[i]) <= tol_rad) || !(std::abs(a[3 + i] - b[3 + i]) <= tol_m))
      return false;
  return true;
}

/// "" when the frame looks like a working camera's, else what is wrong.
std::string CheckPlausible(const Frame& f, const ControllerConfig& c) {
  const std::size_t n = f.depth_m.size();
  std::uint64_t rgb_sum = 0;
  for (std::uint8_t x : f.rgb) rgb_sum += x;
  std::size_t valid = 0;
  for (float z : f.depth_m) valid += IsValidDepth(z);
  const double mean = static_cast<double>(rgb_sum) / static_cast<double>(3 * n);
  if (mean < c.min_mean_rgb) return "image is black (mean " + std::to_string(mean) + ")";
  if (static_cast<double>(valid) < c.min_valid_depth_fraction * static_cast<double>(n))
    return "almost no valid depth (" + std::to_string(valid) + " px)";
  return "";
}

std::string Percent(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f%%", f * 100.0);
  return buf;
}

}  // namespace

Controller::Controller(const ControllerConfig& config, const CameraCalibration& calibration,
                       const robot::CtcrModel& model,
                       std::shared_ptr<const robot::LookupTable> table,
                       std::shared_ptr<const Segmenter> segmenter)
    : config_(config),
      calib_(calibration),
      ik_(model, config.ik, std::move(table)),
      segmenter_(segmenter ? std::move(segmenter)
                           : std::make_shared<ColourSegmenter>(config.colour_segmenter)) {
  if (std::string err = config_.Check(); !err.empty())
    throw std::invalid_argument("ControllerConfig: " + err);
  CheckCalibration(calib_);
  q_home_ = HomeJoints(config_, ik_.model());
  down_B_ = DownInBase(config_, calib_);
}

Decision Controller::Step(const Frame* frame, const robot::Joints& q_measured) {
  const robot::CtcrModel& model = ik_.model();
  ++status_.steps;
  Decision d;
  d.previous_state = memory_.state;
  d.stamp_s = last_stamp_s_;

  // A non-finite joint reading gives nothing to plan from: keep the targets.
  if (!q_measured.allFinite()) {
    ++status_.invalid_joint_readings;
    if (!have_target_) { q_target_ = q_home_; have_target_ = true; }
    d.state = memory_.state;
    d.q_target = q_target_;
    d.detections.frame_status = frame ? FrameStatus::kInvalid : FrameStatus::kMissing;
    d.reason = "joint reading is not finite: holding the previous targets";
    return d;
  }
  const robot::Joints q_now = robot::ProjectToLimits(model, q_measured);
  if (!have_target_) { q_target_ = q_now; have_target_ = true; }

  // Nominal tip at the measured joints: the base of every step.
  const robot::FkResult fk = robot::SolveFk(model, q_now, &fk_state_, robot::FkOutput::kTipOnly);
  // An unconverged FK is no pose: the last converged one stands in (as the world keeps the
  // tube's last good body), and no vision-model offset is measured against it.
  if (fk.converged) X_B_tip_converged_ = fk.X_B_tip;
  if (!fk.converged) ++status_.fk_failures;
  const Eigen::Isometry3d X_B_tip_model = X_B_tip_converged_.value_or(fk.X_B_tip);
  const Eigen::Vector3d p_B_tip_model = X_B_tip_model.translation();
  const Eigen::Vector3d tangent_B = X_B_tip_model.linear().col(2);

  Detections& det = d.detections;
  det.p_B_tip_model = p_B_tip_model;
  Observation obs;
  obs.down_B = down_B_;
  obs.motion_done = Near(q_now, q_target_, config_.motion_done_tolerance_rad,
                         config_.motion_done_tolerance_mm * 1e-3);
  obs.at_home = Near(q_now, q_home_, config_.at_home_tolerance_rad,
                     config_.at_home_tolerance_mm * 1e-3);

  // Frame status, then vision on a fresh frame.
  BloodDetection blood;
  TipDetection tip;
  if (frame == nullptr) {
    det.frame_status = FrameStatus::kMissing;
    ++status_.missing_frames;
  } else if (std::string err = CheckFrame(*frame, calib_); !err.empty()) {
    det.frame_status = FrameStatus::kInvalid;
    det.frame_problem = err;
    ++status_.invalid_frames;
  } else if (have_stamp_ && !(frame->stamp_s > last_stamp_s_)) {
    det.frame_status = FrameStatus::kStale;
    det.frame_problem = "stamp not newer than the last frame's";
    ++status_.stale_frames;
  } else {
    have_stamp_ = true;
    last_stamp_s_ = frame->stamp_s;
    d.stamp_s = frame->stamp_s;
    const std::string fault = CheckPlausible(*frame, config_);
    ToolMasks masks;
    if (fault.empty()) {
      masks = segmenter_->Segment(*frame);
      // On the way to a target, its region stays the target, also behind the
      // tube (see TargetPreference).
      TargetPreference prefer;
      if (memory_.state == ControlState::kMoveToLiquid && memory_.have_target)
        if (auto px = ProjectFromBase(calib_, memory_.p_B_target))
          prefer = {true, *px, &masks};
      blood = SegmentBlood(*frame, calib_, config_.blood,
                           TargetExclusion{memory_.given_up_B,
                                           config_.decision.give_up_radius_mm * 1e-3},
                           prefer);
    }
    if (!fault.empty()) {
      det.frame_status = FrameStatus::kImplausible;
      det.frame_problem = fault;
      ++status_.implausible_frames;
    } else if (blood.liquid_fraction > config_.blood.max_liquid_fraction) {
      det.frame_status = FrameStatus::kImplausible;
      det.frame_problem = "liquid covers " + Percent(blood.liquid_fraction) + " of the image";
      ++status_.implausible_frames;
    } else {
      det.frame_status = FrameStatus::kFresh;
      ++status_.fresh_frames;
      det.tube_px = masks.tube.Count();
      tip = EstimateTip(masks, *frame, calib_, config_.tip, tangent_B);
    }
  }
  const bool fresh = det.frame_status == FrameStatus::kFresh;

  // Tip: vision when the rings give it, else the model corrected by the last
  // vision-model offset (the rings vanish as the tip enters the liquid).
  det.p_B_tip = p_B_tip_model;
  if (fresh && tip.found) {
    det.p_B_tip = tip.p_B_tip;
    det.tip_source = tip.source;
    if (fk.converged) {
      offset_B_ = tip.p_B_tip - p_B_tip_model;
      have_offset_ = true;
    }
  } else if (have_offset_) {
    det.p_B_tip = p_B_tip_model + offset_B_;
    det.tip_source = "model+offset";
  }
  if (auto px = ProjectFromBase(calib_, det.p_B_tip)) {
    det.tip_px = *px;
    det.tip_in_image = px->x() > -0.5 && px->y() > -0.5 && px->x() < calib_.width - 0.5 &&
                       px->y() < calib_.height - 0.5;
  }

  obs.frame_status = det.frame_status;
  obs.frame_problem = det.frame_problem;
  obs.p_B_tip = det.p_B_tip;
  if (fresh) {
    det.liquid_px = blood.liquid_px;
    det.liquid_fraction = blood.liquid_fraction;
    det.region_count = blood.region_count;
    det.excluded_regions = blood.excluded_regions;
    det.liquid_found = blood.found;
    det.target_area_px = blood.target_area_px;
    det.target_px = blood.target_px;
    det.target_has_depth = blood.has_depth;
    det.p_B_target = blood.p_B_target;
    det.target_hidden = blood.target_hidden;
    det.green_visible = tip.green.visible;
    det.yellow_visible = tip.yellow.visible;
    det.green_px = tip.green.pixel_count;
    det.yellow_px = tip.yellow.pixel_count;
    if (det.tip_in_image) {
      const LiquidWindow w =
          LiquidAroundTip(blood.liquid, *frame, calib_, det.tip_px, config_.tip_window_px);
      det.liquid_px_around_tip = w.liquid_px;
      obs.local_surface_found = w.surface_found;
      obs.p_B_local_surface = w.p_B_surface;
    }
    obs.liquid_found = det.liquid_found;
    obs.target_has_depth = det.target_has_depth;
    obs.p_B_target = det.p_B_target;
    obs.target_hidden = det.target_hidden;
    obs.excluded_regions = blood.excluded_regions;
    obs.liquid_px = blood.liquid_px;
    obs.green_visible = det.green_visible;
    obs.yellow_visible = det.yellow_visible;
    obs.liquid_px_around_tip = det.liquid_px_around_tip;
  }

  const int timeouts_before = memory_.motion_timeouts;
  DecisionOutput out = Decide(config_.decision, obs, memory_);

  CommandRequest req;
  req.command = out.command;
  req.q_measured = q_now;
  req.q_hold = q_target_;
  if (memory_.motion_timeouts > timeouts_before && out.command.kind == CommandKind::kHold) {
    // The plant stopped short of the target (a tube held by the phantom stalls its
    // stages): holding drops that target for where the joints are, or every later
    // hold would wait on it again. A step starts from the measured joints anyway.
    req.q_hold = q_now;
    out.reason += "; the joints stopped short of the target: holding where they are";
  }
  req.q_home = q_home_;
  req.p_B_tip_model = p_B_tip_model;
  req.max_residual_m = config_.max_ik_residual_mm * 1e-3;
  const CommandResult cmd = ToJointTargets(ik_, req, &fk_state_);
  if (cmd.ik_attempted) {
    d.ik_attempted = true;
    d.ik_converged = cmd.ik.converged;
    d.ik_used_table = cmd.ik.used_table;
    d.ik_iterations = cmd.ik.iterations;
    d.ik_residual_m = cmd.ik.residual;
    if (cmd.ik.used_table) ++status_.ik_table_fallbacks;
  }
  if (!cmd.ok) {
    ++status_.ik_failures;
    out.reason += "; " + cmd.problem + ": " + NoteCommandFailure(config_.decision, memory_);
    out.command = Command{};  // what is executed is a hold
  } else if (out.command.kind == CommandKind::kStep) {
    NoteCommandSuccess(memory_);
  }
  q_target_ = cmd.q_target;

  d.state = memory_.state;
  d.command = out.command;
  d.reason = std::move(out.reason);
  d.q_target = q_target_;
  return d;
}

}  // namespace ctcr::controller
