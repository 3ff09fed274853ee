#pragma once
// The phantom as a Bullet rigid body: static by default, or kinematic and
// moved by a scripted motion. The world reads the body's transform back each
// step and hands it to the fluid, FCL and the renderer. Bullet stays inside
// phantom_body.cpp.

#include <Eigen/Geometry>
#include <memory>

#include "engine/world_config.h"
#include "scenes/triangle_mesh.h"

namespace ctcr::engine {

class PhantomBody {
 public:
  /// mesh_P: the phantom surface in its frame P (m); X_W_P0: its pose at t = 0.
  PhantomBody(const scenes::TriangleMesh& mesh_P, const Eigen::Isometry3d& X_W_P0,
              const PhantomMotionConfig& motion, double dt_s);
  ~PhantomBody();
  PhantomBody(const PhantomBody&) = delete;
  PhantomBody& operator=(const PhantomBody&) = delete;

  /// Advances the Bullet world to time t_s (one fixed step of dt).
  void StepTo(double t_s);
  /// Pose of P in the world, read from Bullet.
  Eigen::Isometry3d X_W_P() const;
  /// Linear velocity of the P origin, m/s (from the scripted motion).
  Eigen::Vector3d v_W() const { return v_W_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Eigen::Vector3d v_W_ = Eigen::Vector3d::Zero();
};

}  // namespace ctcr::engine
