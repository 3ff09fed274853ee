#pragma once
// Faults injected between the simulated camera and joint sensors and the controller
// (`trial: faults:`), seeded by the trial's seed: the same plan and seed give the same
// faults on every run. All off by default, and a plan without them runs the loop as
// before: the injector is not even made (experiments/trial_loop.cpp).

namespace ctcr::experiments {

struct FaultConfig {
  /// Fraction of camera frames that never reach the controller (it sees no frame).
  double drop_fraction = 0.0;
  /// Fraction of camera frames delivered late, each 1 to max_late_periods camera periods
  /// (uniform); a frame older than one already delivered is then a stale frame.
  double late_fraction = 0.0;
  int max_late_periods = 3;
  /// Fraction of a frame's pixels whose depth is lost (0 = invalid), drawn every frame.
  double depth_hole_fraction = 0.0;
  /// A disc of lost depth at the tip's pixel in every frame (px; 0 = none). The tip's
  /// pixel comes from the simulated world, never from the controller.
  double tip_hole_radius_px = 0.0;
  /// A burst of sensor noise: from burst_start_s for burst_duration_s (0 = none), Gaussian
  /// noise on every RGB channel and on every valid depth.
  double burst_start_s = 0.0;
  double burst_duration_s = 0.0;
  double burst_rgb_sigma = 25.0;       ///< 8-bit levels
  double burst_depth_sigma_mm = 1.0;   ///< mm
  /// The joint readings the controller gets stay those of freeze_start_s for
  /// freeze_duration_s (0 = none); the plant moves on meanwhile.
  double freeze_start_s = 0.0;
  double freeze_duration_s = 0.0;

  /// Whether any fault is on.
  bool Any() const {
    return drop_fraction > 0.0 || late_fraction > 0.0 || depth_hole_fraction > 0.0 ||
           tip_hole_radius_px > 0.0 || burst_duration_s > 0.0 || freeze_duration_s > 0.0;
  }

  template <class A>
  void Serialize(A& a) {
    a("drop_fraction", drop_fraction, 0.0, 1.0,
      "Fraction of camera frames dropped before the controller (it sees none)");
    a("late_fraction", late_fraction, 0.0, 1.0,
      "Fraction of camera frames delivered late, by 1 to max_late_periods camera periods");
    a("max_late_periods", max_late_periods, 1, 100, "Most camera periods a late frame is late");
    a("depth_hole_fraction", depth_hole_fraction, 0.0, 1.0,
      "Fraction of each frame's pixels whose depth is lost");
    a("tip_hole_radius_px", tip_hole_radius_px, 0.0, 540.0,
      "Radius of a disc of lost depth at the tip's pixel in every frame (px, 0 = none)");
    a("burst_start_s", burst_start_s, 0.0, 3600.0, "Start of the sensor-noise burst (s)");
    a("burst_duration_s", burst_duration_s, 0.0, 3600.0,
      "Length of the sensor-noise burst (s, 0 = none)");
    a("burst_rgb_sigma", burst_rgb_sigma, 0.0, 255.0,
      "Standard deviation of the burst's noise on each RGB channel (8-bit levels)");
    a("burst_depth_sigma_mm", burst_depth_sigma_mm, 0.0, 100.0,
      "Standard deviation of the burst's noise on each valid depth (mm)");
    a("freeze_start_s", freeze_start_s, 0.0, 3600.0,
      "Start of the joint-reading freeze (s)");
    a("freeze_duration_s", freeze_duration_s, 0.0, 3600.0,
      "Length of the freeze: the controller keeps getting the readings of its start (s, 0 = "
      "none)");
  }
};

}  // namespace ctcr::experiments
