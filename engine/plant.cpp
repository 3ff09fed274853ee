#include "engine/plant.h"

#include <numbers>

namespace ctcr::engine {

namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMmToM = 1e-3;
}  // namespace

Eigen::Isometry3d NominalBasePose(const RobotMountConfig& mount) {
  // R_W_B = Ry(pi + tilt): base +z points down and, for tilt > 0, toward -x,
  // so the base sits on the +x side of its aim point.
  const Eigen::Matrix3d R_W_B =
      Eigen::AngleAxisd(std::numbers::pi + mount.tilt_deg * kDegToRad, Eigen::Vector3d::UnitY())
          .toRotationMatrix();
  const Eigen::Vector3d p_W_aim(mount.aim_point_mm[0], mount.aim_point_mm[1], mount.aim_point_mm[2]);
  Eigen::Isometry3d X_W_B = Eigen::Isometry3d::Identity();
  X_W_B.linear() = R_W_B;
  X_W_B.translation() = p_W_aim * kMmToM - R_W_B.col(2) * (mount.plate_distance_mm * kMmToM);
  return X_W_B;
}

robot::TubeSet PlantTubeSet(const robot::TubeSet& nominal, const PlantPerturbation& p) {
  robot::TubeSet t = nominal;
  for (robot::TubeParams* tube : {&t.inner, &t.middle, &t.outer}) {
    tube->youngs_modulus_GPa *= p.stiffness_scale;
    tube->kappa_per_mm *= p.precurvature_scale;
  }
  return t;
}

Eigen::Isometry3d PlantBasePose(const Eigen::Isometry3d& X_W_B_nominal, const PlantPerturbation& p) {
  Eigen::Isometry3d X_Bn_B = Eigen::Isometry3d::Identity();
  X_Bn_B.linear() = Eigen::AngleAxisd(p.base_yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_Bn_B.translation() =
      Eigen::Vector3d(p.base_offset_mm[0], p.base_offset_mm[1], p.base_offset_mm[2]) * kMmToM;
  return X_W_B_nominal * X_Bn_B;
}

}  // namespace ctcr::engine
