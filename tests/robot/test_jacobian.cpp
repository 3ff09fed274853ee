// Tip Jacobian (shooting sensitivities) against central differences of the
// full boundary-value solve, and on joint limits against one-sided ones.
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

// Reference at a joint limit: each column one-sided, into the valid side,
// from full re-solves at q + h and q + 2h with the stencil
// (-3 f(0) + 4 f(h) - f(2h)) / 2h (truncation h^2 f'''(0) / 3). Used for every
// column, also those whose both sides are valid (the tip is smooth there).
TipJacobian OneSidedDifferences(const CtcrModel& m, const Joints& q) {
  const FkResult f0 = SolveFk(m, q, nullptr, FkOutput::kTipOnly);
  EXPECT_TRUE(f0.converged);
  TipJacobian J;
  for (int j = 0; j < 6; ++j) {
    double h = j < 3 ? 1e-5 : 1e-6;  // rad, m: as in CentralDifferences
    Joints probe = q;
    probe[j] += 2 * h;
    if (!IsValid(m, probe)) h = -h;
    Joints q1 = q, q2 = q;
    q1[j] += h;
    q2[j] += 2 * h;
    EXPECT_TRUE(IsValid(m, q1) && IsValid(m, q2)) << "column " << j << " has no valid side";
    const FkResult f1 = SolveFk(m, q1, nullptr, FkOutput::kTipOnly);
    const FkResult f2 = SolveFk(m, q2, nullptr, FkOutput::kTipOnly);
    EXPECT_TRUE(f1.converged && f2.converged);
    J.col(j) = (4 * Delta(f0.X_B_tip, f1.X_B_tip) - Delta(f0.X_B_tip, f2.X_B_tip)) / (2 * h);
  }
  return J;
}

TEST(Jacobian, OneSidedAtJointLimitsMatchesOneSidedFullSolves) {
  FkOptions opt;
  opt.residual_tol_per_m = 1e-13;  // as above: the reference divides solver error by h
  const CtcrModel model(TubeSet{}, opt);
  // Three poses on limits, so that ComputeTipJacobian takes its one-sided
  // branch. Home (-40, -20, 0) mm: beta_outer = 0, column 5 only backward.
  // Reference row (-30, -30, 0) mm, alpha (pi, 0, 0): the inner and middle
  // proximal ends coincide too, columns 3 (backward) and 4 (forward). Distal
  // ends of inner and middle coinciding at 72 mm, (-67, -10, 0) mm: columns 3
  // (forward) and 4 (backward), where the tip has a kink.
  Eigen::Matrix<double, 6, 1> proximal, distal;
  proximal << 3.141592653589793, 0, 0, -30, -30, 0;
  distal << 0.3, -0.4, 0, -67, -10, 0;
  const Joints poses[] = {model.Home(), JointsFromRadMm(proximal), JointsFromRadMm(distal)};
  // Both are second-order stencils with O(h^2) error (h = 1e-6 m in the
  // library), agreeing to ~1e-8 of the column scale (measured); 1e-6 of it
  // plus the floors of the test above leaves a wide margin, and stays far
  // below a central difference across the distal kink (off by ~50%).
  constexpr double kRelTol = 1e-6;
  constexpr double kAbsTolPos = 1e-8;   // m per unit joint
  constexpr double kAbsTolRot = 1e-6;   // rad per unit joint
  for (const Joints& q : poses) {
    ASSERT_TRUE(IsValid(model, q));
    const JacobianResult jr = ComputeTipJacobian(model, q, nullptr);
    ASSERT_TRUE(jr.converged);
    const TipJacobian Jos = OneSidedDifferences(model, q);
    for (int j = 0; j < 6; ++j) {
      const double pos_scale = Jos.col(j).head<3>().norm(), rot_scale = Jos.col(j).tail<3>().norm();
      EXPECT_LT((jr.J_B.col(j).head<3>() - Jos.col(j).head<3>()).norm(), kRelTol * pos_scale + kAbsTolPos)
          << "column " << j << "\nq: " << q.transpose() << "\nJ:\n" << jr.J_B << "\nJos:\n" << Jos;
      EXPECT_LT((jr.J_B.col(j).tail<3>() - Jos.col(j).tail<3>()).norm(), kRelTol * rot_scale + kAbsTolRot)
          << "column " << j << "\nq: " << q.transpose();
    }
  }
  // The distal pose has teeth: there a central difference straddling the
  // limit is wrong, so a library that skipped the one-sided branch would fail.
  const TipJacobian Jcd = CentralDifferences(model, poses[2]);
  const TipJacobian Jos = OneSidedDifferences(model, poses[2]);
  for (int j : {3, 4}) EXPECT_GT((Jcd.col(j) - Jos.col(j)).norm(), 0.1 * Jos.col(j).norm()) << "column " << j;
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
