#pragma once
// Contact between the tube body and the phantom: the tube's loaded shape and
// the contact forces such that no capsule penetrates the phantom, with
// Coulomb friction. Quasi-static (the tubes are massless against their
// stiffness): each world step solves
//   gap_i >= 0,  lambda_n,i >= 0,  gap_i lambda_n,i = 0,
//   |f_t,i| <= mu lambda_n,i, sticking (no slip on the wall since the last
//   step) below the cone and sliding against the slip on it,
// by projected Gauss-Seidel on the robot's compliance between the contact
// points (robot/statics.h), warm-started from the last step, inside an outer
// loop that re-solves the exact loaded statics and re-detects the contacts.

#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "engine/collision.h"
#include "robot/statics.h"

namespace ctcr::engine {

struct TubeContactConfig {
  bool enabled = true;
  // Stainless steel or nitinol on wet cortical bone is commonly given as
  // 0.1-0.3 (dry bone: 0.3-0.4); the cavities hold blood, so the wet middle.
  double friction_coefficient = 0.2;
  double margin_mm = 0.1;              ///< capsules nearer the surface are candidate contacts, mm
  double penetration_tol_mm = 0.02;    ///< the solve ends once no capsule penetrates deeper, mm
  /// A shape that still penetrates deeper after max_outer_iterations is not
  /// accepted (World: the actuators stall instead). The bound. mm
  double max_penetration_mm = 0.05;
  /// Nor is one whose backbone passed deeper than this through the solid since
  /// the last step (a release or snap across a wall), measured on the straight
  /// chord from each point's last position. A snapping rod sweeps an arc, and
  /// its chord cuts the corners it passes (0.15 mm on a 9.5 mm snap of a coarse
  /// Terrain Curved trial); a chord through a wall reaches half its thickness,
  /// 1.5 mm at the thinnest in the scenes (Two Spheres). mm
  double tunnel_depth_mm = 0.5;
  int max_outer_iterations = 8;
  int pgs_sweeps = 60;

  template <class A>
  void Serialize(A& a) {
    a("enabled", enabled, "Contact forces between tube and phantom (off: the tube passes through)");
    a("friction_coefficient", friction_coefficient, 0.0, 2.0, "Coulomb friction, tube on phantom");
    a("margin_mm", margin_mm, 0.0, 5.0, "Capsules within this of the surface are candidate contacts, mm");
    a("penetration_tol_mm", penetration_tol_mm, 1e-4, 1.0, "The solve ends once no capsule penetrates deeper, mm");
    a("max_penetration_mm", max_penetration_mm, 1e-4, 10.0,
      "A shape penetrating deeper after the last iteration is refused (the actuators stall), mm");
    a("tunnel_depth_mm", tunnel_depth_mm, 1e-4, 10.0,
      "A shape whose backbone went deeper through the solid since the last step is refused, mm");
    a("max_outer_iterations", max_outer_iterations, 1, 100,
      "Statics re-solves and contact detections per world step");
    a("pgs_sweeps", pgs_sweeps, 1, 10000, "Projected Gauss-Seidel sweeps per outer iteration");
  }
};

/// One contact after the solve.
struct TubeContact {
  double s_m = 0.0;  ///< m, arc length of the backbone point the force acts at
  CollisionTube tube = CollisionTube::kOuter;
  int capsule_index = -1;
  Eigen::Vector3d p_W_axis = Eigen::Vector3d::Zero();     ///< m, that backbone point
  Eigen::Vector3d p_W_surface = Eigen::Vector3d::Zero();  ///< m, the phantom surface point opposite
  Eigen::Vector3d n_W = Eigen::Vector3d::UnitZ();         ///< outward surface normal
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();          ///< N, force of the phantom on the tube
  double gap_m = 0.0;                                     ///< m, < 0 penetrating
  bool sliding = false;                                   ///< on the friction cone
};

/// What the solver carries from step to step.
struct TubeContactState {
  robot::StaticsState statics;
  std::vector<TubeContact> contacts;  ///< last step's, their forces the warm start
  /// Last step's backbone in the phantom frame P, for the slip of each contact.
  std::vector<double> prev_s_m;
  std::vector<Eigen::Vector3d> prev_p_P;
  robot::Joints prev_q = robot::Joints::Zero();
  bool has_prev = false;
  /// For the next solve only: the contacts stick nowhere (no slip since the
  /// last step), so friction holds nothing it held before.
  bool release_friction = false;
  long failures = 0;  ///< steps whose statics did not converge (the last good shape kept)
};

struct TubeContactResult {
  /// The statics converged and no capsule penetrates deeper than max_penetration_mm.
  bool converged = false;
  std::string failure;
  /// Sum of the contact forces on the tube in the base frame, N: what the
  /// tubes carry to the plate; its -z part pushes the translation stages back.
  Eigen::Vector3d base_force_B = Eigen::Vector3d::Zero();
  std::vector<robot::BackbonePoint> backbone;  ///< the loaded shape, base frame
  std::vector<TubeContact> contacts;           ///< with a force, or penetrating
  CollisionResult collision;                   ///< the final shape's check (penetration, for the log)
  double max_penetration_m = 0.0;
  int outer_iterations = 0;
};

/// Which shapes past a snap a solve catches on the phantom (engine/README.md,
/// "Caught snaps") instead of refusing them.
enum class SnapCatch {
  kThroughSolid,  ///< a clear shape the tube reaches only through the solid
  kAlsoInto,      ///< and, from a tube that touched nothing, a shape inside the phantom
};

/// The loaded shape at joints q against the phantom where `collider` holds it.
/// X_W_B: the plant's base. `state` carries the warm start and the slip anchors.
/// A solve whose forces push back along the base's -z harder than
/// `max_axial_force_N` stops there, unconverged (the caller's stages stall).
TubeContactResult SolveTubeContact(const robot::CtcrModel& plant, const TubeContactConfig& config,
                                   const robot::Joints& q, const Eigen::Isometry3d& X_W_B,
                                   const PhantomCollider& collider, TubeContactState* state,
                                   double max_axial_force_N = std::numeric_limits<double>::infinity(),
                                   SnapCatch snap_catch = SnapCatch::kThroughSolid);

/// Sum and largest magnitude of the contact forces on the tube, N.
Eigen::Vector3d TotalForceW(const std::vector<TubeContact>& contacts);
double MaxForceN(const std::vector<TubeContact>& contacts);

}  // namespace ctcr::engine
