#pragma once
// Internal to ctcr::robot: shooting for the rod under point forces. The
// unknowns are the three base torsions and the internal moment at the plate;
// the residuals are the torsions at the tube ends and the moment at the tip.

#include <Eigen/Core>
#include <vector>

#include "robot/detail/newton.h"
#include "robot/detail/shooting.h"

namespace ctcr::robot::detail {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// The unloaded layout split at the points where forces act or positions are
/// queried: the internal force is constant on each segment.
struct LoadedLayout {
  std::vector<Segment> seg;
  std::vector<int> point_segment;  // per point (caller's order): the segment that ends at it
  double s_tip = 0.0;              // m
  unsigned ends_at_base = 0;
  double EI_tip = 1.0;             // sum EI at the tip, N m^2: scales the tip-moment residual
};

/// `points_s` in (0, s_tip] (m; the caller checks). Points within 1e-10 m of a
/// segment end fall on it.
void MakeLoadedLayout(const CtcrModel& model, const Joints& q, const std::vector<double>& points_s,
                      LoadedLayout* out);

/// The unknowns: base torsions (1/m) and the base moment in B over EI_tip (1/m).
inline Vector6d PackUnknowns(const Eigen::Vector3d& uz0, const Eigen::Vector3d& m0_B, double EI_tip) {
  Vector6d x;
  x << uz0, m0_B / EI_tip;
  return x;
}

struct LoadedIvp {
  Eigen::Vector3d p_tip = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_tip = Eigen::Matrix3d::Identity();  // inner tube material frame
  Vector6d residual = Vector6d::Zero();  // u_iz at the tube ends; m(tip)_B / EI_tip, 1/m
  std::vector<Eigen::Vector3d> p_points;  // per point, m
};

/// Per node, what the equilibrium checks need beyond the pose.
struct LoadedNodeState {
  Eigen::Vector3d m_B;   // internal moment, N m
  Eigen::Vector3d uz;    // torsion of each tube, 1/m
  Eigen::Vector3d psi;   // twist of each tube's material frame from the Bishop frame, rad
};

/// Integrates from the plate with unknowns x and one force per layout point
/// (base frame, N; zero at points that are only queried). `nodes` and
/// `node_states` (nullable) receive every RK4 step end.
void IntegrateLoaded(const LoadedLayout& layout, const Joints& q, const Vector6d& x,
                     const std::vector<Eigen::Vector3d>& F_points_B, LoadedIvp* out,
                     std::vector<Node>* nodes, std::vector<LoadedNodeState>* node_states = nullptr);

struct LoadedShooting {
  LoadedIvp ivp;
  NewtonOutcome<6> newton;
  bool converged = false;
};

/// Chord Newton from x0 (J0 reused when have_J0). `nodes` (nullable) receive
/// the accepted solution's nodes.
LoadedShooting SolveLoadedShooting(const CtcrModel& model, const LoadedLayout& layout,
                                   const Joints& q, const std::vector<Eigen::Vector3d>& F_points_B,
                                   const Vector6d& x0, const Matrix6d& J0, bool have_J0,
                                   std::vector<Node>* nodes);

}  // namespace ctcr::robot::detail
