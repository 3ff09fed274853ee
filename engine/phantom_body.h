#pragma once
// The phantom as a dynamic Bullet rigid body (engine/README.md, "The phantom's mount"):
// its mass and inertia from the closed mesh and a density, gravity on, held either by a
// compliant clamp (a spring-damper to an anchor that phantom_motion drives) or free on a
// table. It takes external loads (the fluid's on its walls, the tube's contact
// reactions) for the next step and gives back its pose, its velocity and what its
// mount bears (the virtual load cell). Bullet stays inside phantom_body.cpp: Bullet's
// body frame is the centre of mass on principal axes; everything here speaks of the
// phantom frame P.

#include <Eigen/Geometry>
#include <memory>

#include "engine/mass_properties.h"
#include "engine/world_config.h"
#include "scenes/triangle_mesh.h"

namespace ctcr::engine {

class PhantomBody {
 public:
  /// mesh_P: the phantom surface in its frame P (m); X_W_P0: its pose at t = 0, where
  /// the clamp holds it against gravity (the spring is preloaded with its weight) or
  /// where it rests on the table; g_W: gravity, m/s^2; dt_s: the world step.
  /// @throws std::invalid_argument on a bad config (names the key), a mesh without a
  /// positive volume, or a mount too stiff for dt (more than 1000 sub-steps).
  PhantomBody(const scenes::TriangleMesh& mesh_P, const Eigen::Isometry3d& X_W_P0,
              const PhantomBodyConfig& body, const PhantomMotionConfig& motion,
              const Eigen::Vector3d& g_W, double dt_s);
  ~PhantomBody();
  PhantomBody(const PhantomBody&) = delete;
  PhantomBody& operator=(const PhantomBody&) = delete;

  /// The loads it bears at rest at X_W_P0 besides its weight (the seeded liquid's: force,
  /// N, and torque about the P origin, N m, world axes): the clamp is preloaded with them,
  /// so under them it hangs at X_W_P0, and it starts asleep there (unless it may not sleep)
  /// until the loads stray from them. Call before the first step.
  void SetRestLoad(const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W);
  /// Adds a force F_W (N) at the world point p_W (m) for the next StepTo (held constant
  /// over that step); forces add up until it runs, which clears them.
  void AddForce(const Eigen::Vector3d& p_W, const Eigen::Vector3d& F_W);
  /// Adds a force (N) and a torque about the P origin (N m), world axes, for the next step.
  void AddWrench(const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W);
  /// Advances to time t_s (one world step, in fixed Bullet sub-steps), applying the
  /// loads added since the last step. @throws std::invalid_argument if t_s is not after
  /// the last step's time.
  void StepTo(double t_s);

  /// Pose of P in the world, from Bullet.
  Eigen::Isometry3d X_W_P() const;
  /// Velocity of the P origin, m/s, and the angular velocity, rad/s, world frame.
  Eigen::Vector3d v_W() const;
  Eigen::Vector3d w_W() const;
  /// Velocity of the centre of mass, m/s, and its position, m, world frame.
  Eigen::Vector3d v_W_com() const;
  Eigen::Vector3d p_W_com() const;
  /// The force the mount (the clamp, or the table: normal and friction) exerted on the
  /// phantom, averaged over the last step, N, world frame. Asleep: the static balance of
  /// gravity and the applied loads. The load cell reads its vertical component.
  Eigen::Vector3d MountReaction_W() const { return reaction_W_; }

  const MassProperties& mass_properties() const;
  /// Bullet sub-steps per world step (from the mount's natural frequencies).
  int substeps() const;
  /// True while held still (PhantomBodyConfig::sleep_speed_mm_per_s).
  bool asleep() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::Vector3d reaction_W_ = Eigen::Vector3d::Zero();
};

}  // namespace ctcr::engine
