#pragma once
// Suction sink (the inner tube's mouth) and liquid source (a bleeding point).

#include <Eigen/Core>

namespace ctcr::fluid {

/// Removes liquid at the mouth, at most flow_cap * dt per fluid sub-step
/// (a fractional particle budget carries over while liquid is in reach). A captured
/// particle leaves at once or fades out over FluidParams::sink_fade_substeps sub-steps.
/// Nothing is removed, and no budget accrues, while no particle lies in the
/// capture zone (ball of capture_radius_m around position_W). Particles within
/// 2 capture radii are drawn toward the mouth with the point-sink velocity
/// Q / (4 pi r^2), capped at the mouth velocity Q / (pi a^2).
struct Sink {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  // m, centre of the mouth
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();     // unit, out of the tube
  double mouth_radius_m = 5.0e-4;                        // m
  double capture_radius_m = 1.0e-3;                      // m
  double flow_cap_m3_per_s = 1.0e-6;                     // m^3/s (1 mL/s)
  bool enabled = true;
  /// m, how far the draw reaches around position_W: 2 capture radii (a sleeping pool
  /// wakes when it comes near).
  double draw_reach_m() const { return 2.0 * capture_radius_m; }
};

/// Emits liquid through a disk of radius radius_m at position_W, moving along
/// direction_W at speed_m_per_s, at rate_m3_per_s (particles of volume spacing^3).
/// A particle waits while an existing particle is closer than 0.9 spacing.
struct Source {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d direction_W = -Eigen::Vector3d::UnitZ();
  double radius_m = 1.0e-3;                              // m
  double speed_m_per_s = 0.05;                           // m/s
  double rate_m3_per_s = 1.0e-7;                         // m^3/s
  bool enabled = true;
};

}  // namespace ctcr::fluid
