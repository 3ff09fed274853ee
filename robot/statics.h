#pragma once
// Statics of the CTCR under point forces: the geometrically exact model of
// Rucker, Jones and Webster (2010), frictionless between tubes, by shooting
// on the base torsions and the base moment; and the compliance between
// backbone points that a contact solver needs. With no force it is SolveFk.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "robot/ctcr_model.h"
#include "robot/kinematics.h"

namespace ctcr::robot {

/// A force on the backbone at arc length s from the plate, in the base frame.
struct PointForce {
  double s_m = 0.0;                               ///< m, in (0, tip]
  Eigen::Vector3d F_B = Eigen::Vector3d::Zero();  ///< N
};

struct StaticsOptions {
  // Continuation in the load: a failed solve is retried along a ramp whose
  // step halves on each failure, down to 1/2^max_ramp_halvings of the load.
  int max_ramp_halvings = 8;

  template <class A>
  void Serialize(A& a) {
    a("max_ramp_halvings", max_ramp_halvings, 0, 30,
      "Load continuation: the smallest ramp step is 1/2^N of the load");
  }
};

/// Changing solver state: the warm start (base torsions, base moment, chord
/// Jacobian) and counters. Default-constructed means cold.
struct StaticsState {
  bool has_warm_start = false;
  Eigen::Vector3d uz0_per_m = Eigen::Vector3d::Zero();  ///< base torsions, 1/m
  Eigen::Vector3d m0_B_Nm = Eigen::Vector3d::Zero();    ///< internal moment at the plate, N m
  Eigen::Matrix<double, 6, 6> dres_dx = Eigen::Matrix<double, 6, 6>::Identity();
  bool has_jacobian = false;
  FkState unloaded;  ///< the no-force path's own warm start
  // Counters (never reset by the solver).
  long solves = 0;
  long failures = 0;      ///< solves that did not converge, even along a ramp
  long ramps = 0;         ///< solves that needed the continuation
  long integrations = 0;  ///< IVP integrations of the loaded rod, a cost measure
};

struct StaticsResult {
  bool converged = false;
  std::string failure;  ///< why not, when not converged
  /// Tip pose as FkResult::X_B_tip (inner tube's distal end and material frame).
  Eigen::Isometry3d X_B_tip = Eigen::Isometry3d::Identity();
  std::vector<BackbonePoint> backbone;    ///< the loaded shape, as FkResult::backbone
  std::vector<Eigen::Vector3d> p_B_load;  ///< each load's point, m
  Eigen::Vector3d m0_B_Nm = Eigen::Vector3d::Zero();  ///< internal moment at the plate, N m
  double residual = 0.0;  ///< max of the tube-end torsions and |m(tip)| / EI_tip, 1/m
  int iterations = 0;     ///< Newton iterations, summed over ramp steps
  int ramp_steps = 0;     ///< 0: solved directly
};

/// Arc length of the tip (the inner tube's distal end) from the plate at q, m.
double TipArcLength(const CtcrModel& model, const Joints& q);

/// The shape at q under `loads`. `state` (nullable) supplies and receives the
/// warm start. Loads that are all zero take SolveFk's path (the same tip).
/// Never a silently wrong shape: when shooting fails, directly and along the
/// load ramp, converged is false and `failure` says why.
/// @throws std::invalid_argument for a load that is not finite or whose s lies
///   outside (0, tip].
StaticsResult SolveStatics(const CtcrModel& model, const Joints& q, const std::vector<PointForce>& loads,
                           StaticsState* state, FkOutput output = FkOutput::kBackbone,
                           const StaticsOptions& options = {});

struct ComplianceResult {
  StaticsResult statics;  ///< the solution it is taken at
  /// (3 nq) x (3 nl): block (a, b) = d p_B(query a) / d F_B(load b), m/N.
  Eigen::MatrixXd C;
};

/// The compliance of backbone points (`query_s_m`, m; empty: the loads' own
/// points) to the loads, at the solution under `loads`: implicit-function
/// form, C = dp/dF - dp/dx (dr/dx)^-1 dr/dF, with x the shooting unknowns and
/// r the residuals, from central differences at the converged x. C is empty
/// when the solve did not converge. @throws as SolveStatics.
ComplianceResult ComputeCompliance(const CtcrModel& model, const Joints& q,
                                   const std::vector<PointForce>& loads,
                                   const std::vector<double>& query_s_m, StaticsState* state,
                                   FkOutput output = FkOutput::kBackbone,
                                   const StaticsOptions& options = {});

}  // namespace ctcr::robot
