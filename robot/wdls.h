#pragma once
// Weighted damped least squares step of the paper:
//   qdot = (J^T W0 J + W1)^-1 (J^T W0 v0 + W1 v1),
// W0, W1 stated in the paper's units (mm and rad) and applied in those units;
// inputs and outputs of the functions here are SI.

#include <array>

#include "robot/jacobian.h"

namespace ctcr::robot {

struct WdlsConfig {
  // W0: task weights, position rows per mm^2, orientation rows per rad^2.
  std::array<double, 6> task_weights{1e4, 1e4, 1e4, 82.0, 82.0, 820.0};
  // W1: joint weights, rotations per rad^2, translations per mm^2.
  std::array<double, 6> joint_weights{82.0, 82.0, 82.0, 1e3, 1e3, 1e3};
  double penalty_gain = 1.0;             // scales v1 = -grad L (L in 1/mm)
  double penalty_min_distance_mm = 0.5;  // d, p below this count as this (L stays finite)

  template <class A>
  void Serialize(A& a) {
    a("task_weights", task_weights, 0.0, 1e12, "W0 diagonal: x y z per mm^2, then rx ry rz per rad^2");
    a("joint_weights", joint_weights, 0.0, 1e12,
      "W1 diagonal: alpha inner/middle/outer per rad^2, beta inner/middle/outer per mm^2");
    a("penalty_gain", penalty_gain, 0.0, 1e6, "Gain on v1, the negative gradient of L = sum 1/d + 1/p");
    a("penalty_min_distance_mm", penalty_min_distance_mm, 1e-6, 100.0,
      "Distances between tube ends below this are clamped to it in L, mm");
  }
};

/// L = sum over neighbouring tube pairs of 1/d + 1/p, d = gap between proximal
/// ends, p = gap between distal ends, both in mm (so L is in 1/mm).
double TubeEndPenalty(const CtcrModel& model, const WdlsConfig& cfg, const Joints& q);

/// v1 = -penalty_gain * grad_q L, returned in SI joint units (rad, m) per step.
/// Uses the gradient in the paper's units (1/mm^2 per mm) so W1 v1 matches the paper.
Joints PenaltyDescent(const CtcrModel& model, const WdlsConfig& cfg, const Joints& q);

/// One WDLS step. v0_B: desired tip motion (m, then rad) in the base frame.
/// Returns dq in SI (rad, m). Does not apply joint limits.
Joints WdlsStep(const CtcrModel& model, const WdlsConfig& cfg, const TipJacobian& J_B,
                const Joints& q, const Eigen::Matrix<double, 6, 1>& v0_B);

}  // namespace ctcr::robot
