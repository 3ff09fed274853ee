// Tip Jacobian (shooting sensitivities) against central differences of the
// full boundary-value solve.
#include "robot/jacobian.h"

#include <gtest/gtest.h>

#include <random>

#include "robot/joint_limits.h"

namespace ctcr::robot {
namespace {

Eigen::Matrix<double, 6, 1> Delta(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Eigen::Matrix<double, 6, 1> d;
  d.head<3>() = b.translation() - a.translation();
  const Eigen::AngleAxisd aa(b.linear() * a.linear().transpose());
  d.tail<3>() = aa.angle() * aa.axis();
  return d;
}

// Reference: each column from two full re-solves at q +- h.
TipJacobian CentralDifferences(const CtcrModel& m, const Joints& q) {
  TipJacobian J;
  for (int j = 0; j < 6; ++j) {
    const double h = j < 3 ? 1e-5 : 1e-6;  // rad, m: h^2 truncation ~1e-10 relative
    Joints qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    const FkResult fp = SolveFk(m, qp, nullptr, FkOutput::kTipOnly);
    const FkResult fm = SolveFk(m, qm, nullptr, FkOutput::kTipOnly);
    EXPECT_TRUE(fp.converged && fm.converged);
    J.col(j) = Delta(fm.X_B_tip, fp.X_B_tip) / (2 * h);
  }
  return J;
}

TEST(Jacobian, MatchesCentralDifferencesOfTheFullSolve) {
  // The reference divides the shooting error by 2h: a default 1e-9 1/m
  // tolerance would add ~1e-5 of noise, so both solve to 1e-13 1/m here.
  FkOptions opt;
  opt.residual_tol_per_m = 1e-13;
  const CtcrModel model(TubeSet{}, opt);
  JointSampler sampler(model);
  std::mt19937_64 rng(21);
  // Both sides are central differences with O(h^2) error, the library's at
  // fixed base torsions (sensitivities), the reference's through full
  // re-solves; 1e-6 of the column scale plus a floor for near-zero columns.
  constexpr double kRelTol = 1e-6;
  constexpr double kAbsTolPos = 1e-8;   // m per unit joint
  constexpr double kAbsTolRot = 1e-6;   // rad per unit joint
  for (int k = 0; k < 30; ++k) {
    const Joints q = sampler.Sample(rng);
    FkState st;
    const JacobianResult jr = ComputeTipJacobian(model, q, &st);
    ASSERT_TRUE(jr.converged);
    const TipJacobian Jcd = CentralDifferences(model, q);
    for (int j = 0; j < 6; ++j) {
      const double pos_scale = Jcd.col(j).head<3>().norm(), rot_scale = Jcd.col(j).tail<3>().norm();
      EXPECT_LT((jr.J_B.col(j).head<3>() - Jcd.col(j).head<3>()).norm(), kRelTol * pos_scale + kAbsTolPos)
          << "column " << j << "\nq: " << q.transpose() << "\nJ:\n" << jr.J_B << "\nJcd:\n" << Jcd;
      EXPECT_LT((jr.J_B.col(j).tail<3>() - Jcd.col(j).tail<3>()).norm(), kRelTol * rot_scale + kAbsTolRot)
          << "column " << j << "\nq: " << q.transpose();
    }
    // The Jacobian's pose is the FK pose.
    const FkResult fk = SolveFk(model, q, nullptr, FkOutput::kTipOnly);
    EXPECT_LT((jr.X_B_tip.translation() - fk.X_B_tip.translation()).norm(), 1e-9);
  }
}

TEST(Jacobian, StraightOuterTubeRotationDoesNotMoveTheTip) {
  // Table I: the outer tube is straight, so alpha_outer leaves the tip where it is.
  const CtcrModel model;
  const JacobianResult jr = ComputeTipJacobian(model, model.Home(), nullptr);
  ASSERT_TRUE(jr.converged);
  EXPECT_LT(jr.J_B.col(2).norm(), 1e-9);
  // ... while beta_inner advances the tip by about one metre per metre.
  EXPECT_NEAR(jr.J_B.col(3).head<3>().norm(), 1.0, 0.05);
}

}  // namespace
}  // namespace ctcr::robot
