#pragma once
// 6x6 tip Jacobian by finite differences of the model, reusing the shooting
// sensitivities: J = dtip/dq - dtip/du0 (dres/du0)^-1 dres/dq, all from one
// set of perturbed integrations at the converged base torsions (15 IVPs).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "robot/kinematics.h"

namespace ctcr::robot {

/// Rows 0-2: tip position, m per unit joint (rad or m). Rows 3-5: tip angular
/// velocity in the base frame, rad per unit joint. Columns: the Joints order.
using TipJacobian = Eigen::Matrix<double, 6, 6>;

struct JacobianResult {
  bool converged = false;  // false when the FK at q did not converge (J is then unusable)
  TipJacobian J_B = TipJacobian::Zero();
  Eigen::Isometry3d X_B_tip = Eigen::Isometry3d::Identity();  // FK at q (comes for free)
  double residual = 0.0;   // FK residual, 1/m
};

/// Solves FK at q (warm from `state`, nullable) and differentiates it.
JacobianResult ComputeTipJacobian(const CtcrModel& model, const Joints& q, FkState* state);

}  // namespace ctcr::robot
