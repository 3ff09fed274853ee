#pragma once
// Internal to ctcr::robot: the segment layout and the initial-value problem
// that the shooting solver, the Jacobian and the lookup table share.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "robot/ctcr_model.h"

namespace ctcr::robot::detail {

/// [s0, s1] with a constant set of present tubes and curvatures.
struct Segment {
  double s0 = 0.0, s1 = 0.0;  // m
  int n_steps = 1;            // RK4 steps
  unsigned present = 0;       // bit i: tube i present
  unsigned ends_here = 0;     // bit i: tube i's distal end is s1
  int outermost = 0;          // tube index
  // Bending: u_x = -sum a_i k_i sin psi_i, u_y = sum a_i cos psi_i with a_i = EI_i k_i / sum EI.
  std::array<double, 3> a{0.0, 0.0, 0.0};
  // Torsion: u_iz' = b_i (cos psi_i u_x + sin psi_i u_y), b_i = EI_i k_i / GJ_i.
  std::array<double, 3> b{0.0, 0.0, 0.0};
  unsigned curved = 0;        // bit i: tube i present and precurved here
  double inv_EI_sum = 0.0;    // 1 / sum EI_i of the present tubes, 1/(N m^2): bending under a moment
};

struct Layout {
  std::array<Segment, 8> seg;  // at most 7 transition points in (0, tip]
  int n = 0;
  double s_tip = 0.0;          // m
  unsigned ends_at_base = 0;   // tubes whose distal end is at s <= 0
};

/// Builds the segments for q. If `steps_from` has the same segment count, its
/// step counts are reused (finite differences must not see the step count jump).
void MakeLayout(const CtcrModel& model, const Joints& q, const Layout* steps_from, Layout* out);

struct Node {
  double s;
  Eigen::Vector3d p;
  Eigen::Matrix3d R;  // Bishop frame
  int segment;
};

struct IvpResult {
  Eigen::Vector3d p_tip;
  Eigen::Matrix3d R_tip;     // inner tube material frame at the tip
  Eigen::Vector3d residual;  // u_iz at each tube's distal end, 1/m
};

/// Integrates from the plate with base torsions uz0 (1/m). `nodes` (nullable)
/// receives every RK4 step end (and s = 0).
void Integrate(const CtcrModel& model, const Layout& layout, const Joints& q,
               const Eigen::Vector3d& uz0, IvpResult* out, std::vector<Node>* nodes);

}  // namespace ctcr::robot::detail

namespace ctcr::robot {
struct FkState;
}

namespace ctcr::robot::detail {

struct ShootingResult {
  IvpResult ivp;
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // max |u_iz(end_i)|, 1/m
};

/// Newton shooting on uz0 at `layout`, warm from / written back to `state`
/// (not null). `nodes` (nullable) receives the nodes of the accepted solution.
ShootingResult SolveShooting(const CtcrModel& model, const Layout& layout, const Joints& q,
                             FkState* state, std::vector<Node>* nodes);

}  // namespace ctcr::robot::detail
