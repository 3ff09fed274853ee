#include "robot/joint_limits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "robot/kinematics.h"

namespace ctcr::robot {
namespace {

TEST(JointLimits, HomeAndReferenceJointsAreValid) {
  const CtcrModel model;
  EXPECT_TRUE(IsValid(model, model.Home()));
  Eigen::Matrix<double, 6, 1> v;
  v << 0.5, -1, 2, -57, -40, -20;
  EXPECT_TRUE(IsValid(model, JointsFromRadMm(v)));
}

// Each case breaks exactly one constraint of IsValid and keeps every other
// one with a margin far above kJointLimitTolerance, so dropping any single
// check from IsValid fails its case. Home betas are (-40, -20, 0) mm; tube
// lengths 139, 82, 42 mm, so the home ends are 99, 62, 42 mm.
TEST(JointLimits, EachConstraintIsEnforced) {
  const CtcrModel model;
  const Joints home = model.Home();
  ASSERT_TRUE(IsValid(model, home));
  auto with = [&](int j, double v) {
    Joints q = home;
    q[j] = v;
    return q;
  };
  auto betas_mm = [&](double bi, double bm, double bo) {  // alphas of home
    Joints q = home;
    q[3] = bi * 1e-3;
    q[4] = bm * 1e-3;
    q[5] = bo * 1e-3;
    return q;
  };
  // Ordering of the proximal ends.
  EXPECT_FALSE(IsValid(model, betas_mm(-19.9, -20, 0)));   // beta_inner > beta_middle
  EXPECT_FALSE(IsValid(model, betas_mm(-40, 0.5, 0)));     // beta_middle > beta_outer (ends 99, 82.5, 42)
  EXPECT_FALSE(IsValid(model, betas_mm(-40, -20, 1)));     // beta_outer > 0 (ends 99, 62, 43)
  // Ordering of the distal ends: end_k = beta_k + L_k.
  EXPECT_FALSE(IsValid(model, betas_mm(-50, -50, -43)));   // end_outer -1 mm < 0 (ends 89, 32)
  EXPECT_FALSE(IsValid(model, betas_mm(-50, -45, 0)));     // end_middle 37 mm < end_outer 42 mm (end_inner 89)
  EXPECT_FALSE(IsValid(model, betas_mm(-80, -20, 0)));     // end_inner 59 mm < end_middle 62 mm
  // Alpha range, one bound each, and a non-finite alpha (only allFinite
  // rejects it: every comparison with NaN is false).
  EXPECT_FALSE(IsValid(model, with(0, model.alpha_max_rad() + 0.1)));
  EXPECT_FALSE(IsValid(model, with(1, model.alpha_min_rad() - 0.1)));
  EXPECT_FALSE(IsValid(model, with(2, std::nan(""))));
  // Strokes: the joints (-31, -20, 0) mm meet every ordering constraint.
  TubeSet t;
  t.inner.stroke_mm = t.middle.stroke_mm = t.outer.stroke_mm = 30.0;  // strokes nest
  t.home_beta_mm = {-30.0, -20.0, 0.0};
  const CtcrModel short_strokes(t);
  EXPECT_TRUE(IsValid(short_strokes, betas_mm(-30, -20, 0)));
  EXPECT_FALSE(IsValid(short_strokes, betas_mm(-31, -20, 0)));  // beyond the inner stroke
}

TEST(JointLimits, ProjectionIsValidAndIdentityOnValidJoints) {
  const CtcrModel model;
  JointSampler sampler(model);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 1000; ++k) {
    const Joints q = sampler.Sample(rng);
    EXPECT_EQ(ProjectToLimits(model, q), q);
    Joints wild;
    for (int j = 0; j < 6; ++j) wild[j] = (UniformUnit(rng) - 0.5) * (j < 3 ? 60.0 : 0.4);
    const Joints p = ProjectToLimits(model, wild);
    EXPECT_TRUE(IsValid(model, p)) << wild.transpose();
    EXPECT_EQ(ProjectToLimits(model, p), p);  // idempotent
  }
  Joints nan = model.Home();
  nan[4] = std::nan("");
  EXPECT_TRUE(IsValid(model, ProjectToLimits(model, nan)));
}

// A shifted rotation must be a whole number of turns: round-off of k * 2 pi, rad.
constexpr double kTurnRoundOff = 1e-12;
// Same shape, same tip: FK of the two copies agree to the shooting solver's accuracy, m.
constexpr double kSameTipTol = 1e-9;

TEST(JointLimits, NearestEquivalentRotationsAreWholeTurnsNearTheReference) {
  const CtcrModel model;
  JointSampler sampler(model);
  std::mt19937_64 rng(3);
  const double turn = 2.0 * std::numbers::pi;
  for (int k = 0; k < 200; ++k) {
    const Joints q = sampler.Sample(rng);
    const Joints ref = sampler.Sample(rng);
    const Joints e = NearestEquivalentRotations(model, q, ref);
    ASSERT_TRUE(IsValid(model, e));
    EXPECT_EQ(e.tail<3>(), q.tail<3>());  // betas untouched
    for (int i = 0; i < 3; ++i) {
      const double turns = (e[i] - q[i]) / turn;
      EXPECT_NEAR(turns, std::round(turns), kTurnRoundOff);
      // No other copy inside the range is nearer the reference.
      for (double other : {e[i] - turn, e[i] + turn}) {
        if (other < model.alpha_min_rad() || other > model.alpha_max_rad()) continue;
        EXPECT_LE(std::abs(e[i] - ref[i]), std::abs(other - ref[i]) + kTurnRoundOff) << i;
      }
    }
    if (k < 10) {
      const FkResult a = SolveFk(model, q, nullptr, FkOutput::kTipOnly);
      const FkResult b = SolveFk(model, e, nullptr, FkOutput::kTipOnly);
      ASSERT_TRUE(a.converged && b.converged);
      EXPECT_LT((a.X_B_tip.translation() - b.X_B_tip.translation()).norm(), kSameTipTol);
    }
  }
}

TEST(JointLimits, NearestEquivalentRotationsStayInsideANarrowRange) {
  TubeSet t;
  t.alpha_min_rad = -1.0;  // narrower than a turn: no shifted copy exists
  t.alpha_max_rad = 1.0;
  const CtcrModel model(t);
  Joints q = model.Home(), ref = model.Home();
  q[0] = 0.9;
  ref[0] = 0.9 - 2.0 * std::numbers::pi;  // outside the range; its copy would be too
  EXPECT_EQ(NearestEquivalentRotations(model, q, ref)[0], 0.9);
}

TEST(JointLimits, SamplerIsValidDeterministicAndUniform) {
  const CtcrModel model;
  JointSampler sampler(model);
  std::mt19937_64 a(42), b(42);
  constexpr int kN = 20000;
  // Box coordinates t = (beta_o, beta_m - beta_o, beta_i - beta_m) are uniform
  // on [lo, 0]: mean lo/2, std |lo|/sqrt(12); test the mean to 5 sigma of its estimate.
  const double lo[3] = {-model.tube(2).length_m, model.tube(2).length_m - model.tube(1).length_m,
                        model.tube(1).length_m - model.tube(0).length_m};
  double mean_t[3] = {0, 0, 0}, mean_alpha = 0.0;
  for (int k = 0; k < kN; ++k) {
    const Joints q = sampler.Sample(a);
    ASSERT_EQ(q, sampler.Sample(b));
    ASSERT_TRUE(IsValid(model, q));
    mean_t[0] += q[5] / kN;
    mean_t[1] += (q[4] - q[5]) / kN;
    mean_t[2] += (q[3] - q[4]) / kN;
    mean_alpha += q[0] / kN;
  }
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(mean_t[i], lo[i] / 2, 5 * std::abs(lo[i]) / std::sqrt(12.0 * kN));
  const double span = model.alpha_max_rad() - model.alpha_min_rad();
  EXPECT_NEAR(mean_alpha, 0.5 * (model.alpha_min_rad() + model.alpha_max_rad()), 5 * span / std::sqrt(12.0 * kN));
}

TEST(JointLimits, SamplerRespectsShortStrokes) {
  TubeSet t;
  t.inner.stroke_mm = 60.0;
  t.middle.stroke_mm = 30.0;
  t.outer.stroke_mm = 10.0;
  t.home_beta_mm = {-30.0, -20.0, 0.0};
  const CtcrModel model(t);
  JointSampler sampler(model);
  std::mt19937_64 rng(9);
  for (int k = 0; k < 2000; ++k) {
    const Joints q = sampler.Sample(rng);
    ASSERT_TRUE(IsValid(model, q));
    EXPECT_GE(q[5], -0.010 - 1e-12);
  }
}

}  // namespace
}  // namespace ctcr::robot
