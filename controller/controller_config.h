#pragma once
// Everything a controller is configured with, as one typed struct (loaded
// from a plan's `controller:` section through tools/config; this header
// links nothing).

#include <array>
#include <string>

#include "controller/blood_segmentation.h"
#include "controller/colour_segmenter.h"
#include "controller/decision_unit.h"
#include "controller/tip_estimator.h"
#include "robot/hybrid_ik.h"

namespace ctcr::controller {

struct ControllerConfig {
  BloodSegmentationConfig blood;
  ColourSegmenterConfig colour_segmenter;
  TipEstimatorConfig tip;
  DecisionConfig decision;
  robot::IkConfig ik;

  /// Half-size of the square "liquid around the tip" window (px). At the
  /// paper camera (about 3.2 px/mm at 0.15 m) 12 px is about 4 mm: the reach
  /// of the suction flow around the tip.
  int tip_window_px = 12;
  /// "Down" (into the liquid): the camera's optical axis (the camera looks
  /// down at the phantom; steps along it keep the tip's pixel nearly fixed),
  /// or a fixed base-frame vector (e.g. gravity expressed in B).
  std::string down_axis = "camera_optical_axis";
  std::array<double, 3> down_B = {0.0, 0.0, 1.0};
  /// Home joints: the model's tube-set home, or the values below.
  bool home_from_model = true;
  std::array<double, 3> home_alpha_rad = {0.0, 0.0, 0.0};
  std::array<double, 3> home_beta_mm = {-40.0, -20.0, 0.0};
  double at_home_tolerance_rad = 0.02;
  double at_home_tolerance_mm = 0.5;
  double motion_done_tolerance_rad = 0.02;
  double motion_done_tolerance_mm = 0.2;
  double max_ik_residual_mm = 0.3;   ///< non-converged IK results closer than this still count
  /// Bad-input guards: a (nearly) black frame or one without depth is a
  /// camera fault, not "no liquid", and must never confirm Finish Suction.
  double min_mean_rgb = 5.0;               ///< mean of r, g, b over the image, 0..255
  double min_valid_depth_fraction = 0.002; ///< the phantom alone covers far more

  template <class A>
  void Serialize(A& a) {
    a("blood", blood, "Blood segmentation (red ratio)");
    a("colour_segmenter", colour_segmenter, "Colour rules for the tube and the rings");
    a("tip", tip, "Tip position from the rings");
    a("decision", decision, "Decision unit");
    a("ik", ik, "Hybrid IK on the controller's nominal model");
    a("tip_window_px", tip_window_px, 1, 540, "Half-size of the liquid-around-the-tip window (px)");
    a.Choice("down_axis", down_axis, {"camera_optical_axis", "base_vector"},
             "Direction of 'down': the camera's optical axis or down_B");
    a("down_B", down_B, -1.0, 1.0, "Down direction in the base frame (down_axis: base_vector)");
    a("home_from_model", home_from_model, "Use the tube set's home joints");
    a("home_alpha_rad", home_alpha_rad, -100.0, 100.0, "Home rotations (inner, middle, outer), rad");
    a("home_beta_mm", home_beta_mm, -5000.0, 0.0, "Home translations (inner, middle, outer), mm");
    a("at_home_tolerance_rad", at_home_tolerance_rad, 1e-6, 1.0,
      "Rotation error below which the joints are at home (rad)");
    a("at_home_tolerance_mm", at_home_tolerance_mm, 1e-6, 50.0,
      "Translation error below which the joints are at home (mm)");
    a("motion_done_tolerance_rad", motion_done_tolerance_rad, 1e-6, 1.0,
      "Rotation error below which the previous motion is done (rad)");
    a("motion_done_tolerance_mm", motion_done_tolerance_mm, 1e-6, 50.0,
      "Translation error below which the previous motion is done (mm)");
    a("max_ik_residual_mm", max_ik_residual_mm, 1e-6, 50.0,
      "A non-converged IK result within this of the target is still used (mm)");
    a("min_mean_rgb", min_mean_rgb, 0.0, 255.0,
      "Frames darker than this mean (0..255) are implausible (camera fault)");
    a("min_valid_depth_fraction", min_valid_depth_fraction, 0.0, 1.0,
      "Frames with a smaller fraction of valid depth pixels are implausible");
  }
  std::string Check() const {
    if (down_axis == "base_vector" &&
        down_B[0] * down_B[0] + down_B[1] * down_B[1] + down_B[2] * down_B[2] < 1e-12)
      return "down_B must not be zero when down_axis is base_vector";
    return "";
  }
};

}  // namespace ctcr::controller
