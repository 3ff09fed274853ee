#pragma once
// Rigid boundaries of the fluid: signed-distance bodies (the phantom) and
// moving capsules (the tube body).

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

namespace ctcr::fluid {

/// Signed distance in m of a body-frame point to the solid's surface:
/// negative inside the solid, positive in the cavity / air.
using SignedDistanceFn = std::function<double(const Eigen::Vector3d& p_B)>;

/// A rigid body given once; FluidModel bakes its SDF on a grid over the AABB.
/// Outside the AABB the distance is extrapolated from the nearest face of the
/// box (so liquid that leaves the box is not held by this body).
struct RigidBoundaryDesc {
  std::string name = "phantom";
  SignedDistanceFn sdf_B;              // body-frame SDF (m), negative inside the solid
  Eigen::Vector3d aabb_min_B = Eigen::Vector3d::Zero();  // m, body frame
  Eigen::Vector3d aabb_max_B = Eigen::Vector3d::Zero();  // m, body frame
  double grid_spacing_m = 0.0;         // m; 0 = spacing / 2 (spacing above 2e7 nodes)
};

/// Pose and velocity of a rigid boundary, given every engine step (end-of-step values).
struct BoundaryPose {
  Eigen::Isometry3d X_W_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s, velocity of the body origin
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();  // rad/s, angular velocity
};

/// A moving capsule (a segment of the tube body), world frame.
struct Capsule {
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  // m, segment end
  Eigen::Vector3d b_W = Eigen::Vector3d::Zero();  // m, segment end
  double radius_m = 0.0;                          // m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s, velocity of the capsule
};

/// Signed distance of p_W to a capsule's surface (m, negative inside).
inline double CapsuleDistance(const Capsule& c, const Eigen::Vector3d& p_W,
                              Eigen::Vector3d* n_W = nullptr) {
  const Eigen::Vector3d ab = c.b_W - c.a_W;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p_W - c.a_W).dot(ab) / len2 : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  const Eigen::Vector3d d = p_W - (c.a_W + t * ab);
  const double r = d.norm();
  if (n_W) *n_W = r > 1e-15 ? Eigen::Vector3d(d / r) : Eigen::Vector3d::UnitZ();
  return r - c.radius_m;
}

}  // namespace ctcr::fluid
