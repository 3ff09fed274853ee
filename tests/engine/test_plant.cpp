// Robot mount and plant perturbation.
#include "engine/plant.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace ctcr::engine {
namespace {

constexpr double kTol = 1e-12;  // exact geometry in double precision

TEST(Plant, NominalBaseAimsAtItsPointFromThePlusXSide) {
  RobotMountConfig m;
  m.tilt_deg = 30.0;
  m.plate_distance_mm = 100.0;
  m.aim_point_mm = {1.0, 2.0, -3.0};
  const Eigen::Isometry3d X_W_B = NominalBasePose(m);
  const Eigen::Vector3d z_W = X_W_B.linear().col(2);
  EXPECT_NEAR(z_W.z(), -std::cos(std::numbers::pi / 6), kTol);  // pointing down
  EXPECT_LT(z_W.x(), 0.0);                                        // toward -x
  EXPECT_GT(X_W_B.translation().x(), 1e-3);                      // base on the +x side
  const Eigen::Vector3d p_W_aim = X_W_B * Eigen::Vector3d(0, 0, 0.1);
  EXPECT_NEAR((p_W_aim - Eigen::Vector3d(1e-3, 2e-3, -3e-3)).norm(), 0.0, kTol);
  EXPECT_NEAR((X_W_B.linear().transpose() * X_W_B.linear() - Eigen::Matrix3d::Identity()).norm(), 0, kTol);
}

TEST(Plant, PerturbationScalesTubesAndMovesTheBase) {
  PlantPerturbation p;
  p.stiffness_scale = 1.1;
  p.precurvature_scale = 0.9;
  p.base_offset_mm = {1.0, 0.0, 0.0};
  p.base_yaw_deg = 90.0;
  const robot::TubeSet nominal;
  const robot::TubeSet t = PlantTubeSet(nominal, p);
  EXPECT_NEAR(t.inner.youngs_modulus_GPa, 1.1 * nominal.inner.youngs_modulus_GPa, kTol);
  EXPECT_NEAR(t.middle.kappa_per_mm, 0.9 * nominal.middle.kappa_per_mm, kTol);
  const Eigen::Isometry3d X = PlantBasePose(Eigen::Isometry3d::Identity(), p);
  EXPECT_NEAR((X.translation() - Eigen::Vector3d(1e-3, 0, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((X.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, kTol);
  // No perturbation: the plant is the nominal robot.
  EXPECT_TRUE(PlantBasePose(Eigen::Isometry3d::Identity(), PlantPerturbation{}).isApprox(Eigen::Isometry3d::Identity()));
}

}  // namespace
}  // namespace ctcr::engine
