#include "robot/wdls.h"

#include <gtest/gtest.h>

#include <random>

#include "robot/joint_limits.h"

namespace ctcr::robot {
namespace {

TEST(Wdls, PenaltyGradientMatchesFiniteDifferences) {
  const CtcrModel model;
  const WdlsConfig cfg;
  JointSampler sampler(model);
  std::mt19937_64 rng(2);
  for (int k = 0; k < 200; ++k) {
    const Joints q = sampler.Sample(rng);
    const Joints v1 = PenaltyDescent(model, cfg, q);  // -grad L in mm per mm, as m
    for (int j = 0; j < 3; ++j) EXPECT_EQ(v1[j], 0.0);  // L does not depend on rotations
    for (int j = 3; j < 6; ++j) {
      constexpr double kHm = 1e-7;  // m
      Joints qp = q, qm = q;
      qp[j] += kHm;
      qm[j] -= kHm;
      const double dL_dmm = (TubeEndPenalty(model, cfg, qp) - TubeEndPenalty(model, cfg, qm)) / (2 * kHm * 1e3);
      // Central difference of 1/d: relative error (h/d)^2, plus round-off; a clamp
      // crossing inside +-h (d within 1e-4 mm of the clamp) is not expected here.
      EXPECT_NEAR(v1[j] * 1e3, -dL_dmm, 1e-6 + 1e-6 * std::abs(dL_dmm)) << "joint " << j;
    }
  }
}

TEST(Wdls, StepSolvesTheWeightedNormalEquationsInPaperUnits) {
  const CtcrModel model;
  WdlsConfig cfg;
  std::mt19937_64 rng(4);
  TipJacobian J_B = TipJacobian::Random();
  const Joints q = model.Home();
  Eigen::Matrix<double, 6, 1> v0;
  v0 << 1e-3, -2e-3, 0.5e-3, 0.01, 0.0, -0.02;  // m, rad
  const Joints dq = WdlsStep(model, cfg, J_B, q, v0);
  // Independent evaluation in mm/rad with the paper's formula.
  Eigen::Matrix<double, 6, 6> Sx = Eigen::Matrix<double, 6, 6>::Identity(), Sq = Sx;
  Sx.diagonal().head<3>().setConstant(1e3);
  Sq.diagonal().tail<3>().setConstant(1e3);
  const Eigen::Matrix<double, 6, 6> J = Sx * J_B * Sq.inverse();
  Eigen::Matrix<double, 6, 6> W0 = Eigen::Matrix<double, 6, 6>::Zero(), W1 = W0;
  for (int i = 0; i < 6; ++i) {
    W0(i, i) = cfg.task_weights[i];
    W1(i, i) = cfg.joint_weights[i];
  }
  const Eigen::Matrix<double, 6, 1> v1 = Sq * PenaltyDescent(model, cfg, q);
  const Eigen::Matrix<double, 6, 1> dq_paper =
      (J.transpose() * W0 * J + W1).inverse() * (J.transpose() * W0 * (Sx * v0) + W1 * v1);
  EXPECT_LT((Sq * dq - dq_paper).norm(), 1e-9 * dq_paper.norm());
}

TEST(Wdls, LightDampingTracksTheDesiredMotion) {
  // With W1 -> 0 and no penalty the step is J^-1 v0 for a square, regular J.
  const CtcrModel model;
  WdlsConfig cfg;
  cfg.joint_weights = {1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9};
  cfg.penalty_gain = 0.0;
  const JacobianResult jr = ComputeTipJacobian(model, model.Home(), nullptr);
  ASSERT_TRUE(jr.converged);
  Eigen::Matrix<double, 6, 1> v0 = Eigen::Matrix<double, 6, 1>::Zero();
  v0.head<3>() << 0.5e-3, 0.3e-3, -0.2e-3;
  const Joints dq = WdlsStep(model, cfg, jr.J_B, model.Home(), v0);
  // Orientation rows ask for no rotation; the position part must be met to 1%.
  EXPECT_LT((jr.J_B.topRows<3>() * dq - v0.head<3>()).norm(), 0.01 * v0.head<3>().norm());
}

TEST(Wdls, PenaltyPushesTubeEndsApart) {
  const CtcrModel model;
  const WdlsConfig cfg;
  Joints q = model.Home();
  q[4] = q[5] - 0.002;  // proximal gap middle-outer: 2 mm
  const Joints v1 = PenaltyDescent(model, cfg, q);
  EXPECT_LT(v1[4], 0.0);  // middle retracts, away from the outer's proximal end
}

}  // namespace
}  // namespace ctcr::robot
