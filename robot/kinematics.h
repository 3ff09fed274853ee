#pragma once
// Forward kinematics of the torsionally compliant, unloaded CTCR model
// (Rucker, Jones, Webster 2010) by shooting on the three base torsions.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "robot/ctcr_model.h"

namespace ctcr::robot {

/// Changing solver state: the warm start and counters. A default-constructed
/// state means "cold". Passing nullptr to SolveFk also means cold.
struct FkState {
  bool has_warm_start = false;
  Eigen::Vector3d uz0_per_m = Eigen::Vector3d::Zero();  // base torsions u_iz(0), 1/m
  // Chord Jacobian d(residual)/d(uz0) from the last full Newton step; reused
  // while it keeps contracting.
  Eigen::Matrix3d dres_duz0 = Eigen::Matrix3d::Identity();
  bool has_jacobian = false;
  // Counters (never reset by the solver).
  long solves = 0;
  long failures = 0;      // solves that did not converge
  long integrations = 0;  // IVP integrations, a cost measure
};

struct BackbonePoint {
  double s_m;              // arc length from the plate, m
  Eigen::Vector3d p_B;     // position in the base frame, m
  Eigen::Matrix3d R_B;     // backbone frame (z tangent; untwisted Bishop frame)
  double outer_radius_m;   // OD/2 of the outermost tube present at s
  TubeId outermost;
};

struct FkResult {
  bool converged = false;
  // Tip pose: position of the distal end of the inner tube; rotation is the
  // inner tube's material frame (z tangent, x toward its precurvature).
  Eigen::Isometry3d X_B_tip = Eigen::Isometry3d::Identity();
  std::vector<BackbonePoint> backbone;  // s = 0 ... tip, every transition point included
  double residual = 0.0;                // max |u_iz(distal end_i)|, 1/m
  int iterations = 0;                   // Newton iterations
};

enum class FkOutput { kTipOnly, kBackbone };

/// Solves the boundary-value problem at q. `state` (nullable) supplies and
/// receives the warm start. Never returns a silently wrong pose: if Newton
/// fails, converged is false (and state->failures is counted).
FkResult SolveFk(const CtcrModel& model, const Joints& q, FkState* state,
                 FkOutput output = FkOutput::kBackbone);

}  // namespace ctcr::robot
