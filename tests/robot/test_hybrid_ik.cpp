// Hybrid IK (Algorithm 1) on the model: reachable targets are reached,
// unreachable ones give the closest valid joints, limits always hold.
#include "robot/hybrid_ik.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "robot/joint_limits.h"

namespace ctcr::robot {
namespace {

constexpr double kReachTolM = 0.1e-3;     // issue 3: reached within 0.1 mm
constexpr double kRequiredSuccess = 0.99; // issue 3: at least 99% of targets
// The small default run (400 targets, 40000-sample table) reaches 100%; it
// guards one miss at most (99.75%). The full-size run (99.80%) holds the
// issue's 99%. Misses are targets whose solution lies near the inner/middle
// distal-end coincidence (a kink of the tip in beta).
constexpr double kCurrentFloor = 0.9975;
// A solve that says it converged is within IkConfig's tolerance (0.02 mm) of the target,
// measured by an independent FK of the joints it returns.
const double kConvergedTolM = IkConfig{}.tolerance_mm * 1e-3;
// The reported residual is the FK distance of the returned joints, to rounding.
constexpr double kResidualMatchM = 1e-9;
// 1-5 mm controller steps without the table: 172 of the 200 (86%) converge on the pinned
// build; the floor lets two more miss (floating point of other builds), not a regression
// of three (the bound was 80%, which 12 more misses passed).
constexpr int kSmallStepConvergedFloor = 170;

std::shared_ptr<const LookupTable> Table(const CtcrModel& model, int n_samples = 40000) {
  LookupTableConfig cfg;
  cfg.num_samples = n_samples;  // 40000: ~0.4 s to build; 100000 is the library default
  cfg.seed = 5;
  return std::make_shared<const LookupTable>(LookupTable::Build(model, cfg));
}

// Targets are tips of random valid joints (so they are reachable), solved from home.
void RunReachability(int n_targets, double required, int table_samples, IkConfig config = {}) {
  const CtcrModel model;
  const HybridIk ik(model, config, Table(model, table_samples));
  JointSampler sampler(model);
  std::mt19937_64 rng(2024);
  int reached = 0, used_table = 0;
  for (int k = 0; k < n_targets; ++k) {
    const Joints q_goal = sampler.Sample(rng);
    IkRequest req;
    req.p_B_target = SolveFk(model, q_goal, nullptr, FkOutput::kTipOnly).X_B_tip.translation();
    req.q_current = model.Home();
    FkState st;
    const IkResult res = ik.Solve(req, &st);
    ASSERT_TRUE(IsValid(model, res.q)) << "target " << req.p_B_target.transpose();
    const FkResult fk = SolveFk(model, res.q, nullptr, FkOutput::kTipOnly);
    const double err = (fk.X_B_tip.translation() - req.p_B_target).norm();
    EXPECT_NEAR(res.residual, err, 1e-9);  // the reported residual is the true one
    if (res.converged) {
      EXPECT_LE(err, kReachTolM);
    }
    if (res.converged && err <= kReachTolM) ++reached;
    used_table += res.used_table;
  }
  const double rate = static_cast<double>(reached) / n_targets;
  std::printf("reached %d / %d (%.2f%%), table used in %d\n", reached, n_targets, 100 * rate, used_table);
  EXPECT_GE(rate, required);
}

// 400 targets (~1 s) in test_hybrid_ik; the full 2000 (issue 3) run as the
// CTest test_hybrid_ik_2000, which selects HybridIkSlow below.
TEST(HybridIk, ReachesRandomReachableTargetsFromHome) { RunReachability(400, kCurrentFloor, 40000); }

// A lookup that finds no sample closer than the tip is no jump: it must not spend
// the budget. With 3 jumps the 400 targets are all reached (100%); when failed
// lookups counted, 5 were missed (98.75%), and 2 with the default 8.
TEST(HybridIk, ALookupThatDoesNotJumpLeavesTheBudget) {
  IkConfig config;
  config.max_table_jumps = 3;
  RunReachability(400, kCurrentFloor, 40000, config);
}

// Full size: 2000 targets with the default (100000-sample) table.
TEST(HybridIkSlow, Reaches99PercentOf2000Targets) { RunReachability(2000, kRequiredSuccess, 100000); }

TEST(HybridIk, SmallControllerStepsConvergeQuicklyWithoutTheTable) {
  // The controller asks for the current tip plus 1-5 mm.
  const CtcrModel model;
  const HybridIk ik(model, IkConfig{}, nullptr);
  std::mt19937_64 rng(8);
  JointSampler sampler(model);
  int converged = 0, total = 0;
  std::vector<int> iterations;
  for (int k = 0; k < 200; ++k) {
    const Joints q0 = sampler.Sample(rng);
    FkState st;
    const FkResult fk = SolveFk(model, q0, &st, FkOutput::kTipOnly);
    Eigen::Vector3d dir(UniformUnit(rng) - 0.5, UniformUnit(rng) - 0.5, UniformUnit(rng) - 0.5);
    IkRequest req;
    req.p_B_target = fk.X_B_tip.translation() + dir.normalized() * (1e-3 + 4e-3 * UniformUnit(rng));
    req.q_current = q0;
    const IkResult res = ik.Solve(req, &st);
    EXPECT_TRUE(IsValid(model, res.q));
    EXPECT_FALSE(res.used_table);
    const double err =
        (SolveFk(model, res.q, nullptr, FkOutput::kTipOnly).X_B_tip.translation() - req.p_B_target)
            .norm();
    EXPECT_NEAR(res.residual, err, kResidualMatchM) << "step " << k;
    if (res.converged) {
      EXPECT_LE(err, kConvergedTolM) << "step " << k << " says converged";
    }
    ++total;
    converged += res.converged;
    if (res.converged) iterations.push_back(res.iterations);
  }
  std::sort(iterations.begin(), iterations.end());
  const int median = iterations[iterations.size() / 2], p90 = iterations[iterations.size() * 9 / 10];
  std::printf("converged %d / %d, iterations median %d, 90th percentile %d, max %d\n", converged, total,
              median, p90, iterations.back());
  // A 1-5 mm step is a few WDLS iterations (each ~0.9 of the error away) for
  // most starts; near singular or limit poses it is slower.
  EXPECT_LE(median, 10);
  EXPECT_LE(p90, 40);
  // Random steps near the workspace boundary can be unreachable; most are not.
  EXPECT_GE(converged, kSmallStepConvergedFloor) << "of " << total;
}

TEST(HybridIk, UnreachableTargetsReturnTheClosestValidJoints) {
  const CtcrModel model;
  const auto table = Table(model);
  const HybridIk ik(model, IkConfig{}, table);
  const Eigen::Vector3d targets[] = {{0.0, 0.0, 0.30}, {0.08, 0.0, 0.06}, {0.0, -0.05, -0.02}};
  for (const auto& target : targets) {
    IkRequest req;
    req.p_B_target = target;
    req.q_current = model.Home();
    const IkResult res = ik.Solve(req, nullptr);
    EXPECT_FALSE(res.converged);
    ASSERT_TRUE(IsValid(model, res.q));
    // At least as close as the closest of the 40000 table samples (global search)...
    double best_sample = 1e9;
    for (Eigen::Index k = 0; k < table->samples().rows(); ++k)
      best_sample = std::min(best_sample, (table->samples().row(k).tail<3>().transpose() - target).norm());
    EXPECT_LE(res.residual, best_sample + 0.1e-3) << "target " << target.transpose();
    // ... and locally optimal: no small valid joint move gets much closer. The solver
    // stops once 10 iterations gain less than 0.1% of the residual (hybrid_ik.cpp), so a
    // neighbour may be closer by about that much; twice it, plus 0.05 mm, leaves room for
    // builds whose floating point differs (-O2 with sanitizers measured 0.061 mm at 59 mm).
    const double local_margin_m = 2.0 * 1e-3 * res.residual + 0.05e-3;
    for (int j = 0; j < 6; ++j)
      for (double s : {-1.0, 1.0}) {
        Joints q = res.q;
        q[j] += s * (j < 3 ? 0.02 : 0.2e-3);
        q = ProjectToLimits(model, q);
        const double r = (SolveFk(model, q, nullptr, FkOutput::kTipOnly).X_B_tip.translation() - target).norm();
        EXPECT_GE(r, res.residual - local_margin_m) << "joint " << j << " target " << target.transpose();
      }
  }
}

// Joints far outside the limits are projected before the first step: the solve from them
// is the solve from their projection, bit for bit, and it reaches a target near there.
// (It checked only that the joints came back within the limits, which a final projection
// alone gives.)
TEST(HybridIk, WildStartJointsAreProjectedFirst) {
  const CtcrModel model;
  const HybridIk ik(model, IkConfig{}, nullptr);
  IkRequest req;
  req.q_current << 20.0, -20.0, 0.0, 0.5, -0.5, 0.1;  // far outside the limits
  const Joints q_projected = ProjectToLimits(model, req.q_current);
  ASSERT_TRUE(IsValid(model, q_projected));
  // A reachable target a few mm from the projected start (alphas at +-4 pi, the betas at
  // -40, -40, 0 mm): the tip of joints near it, every tube turned and slid a little.
  Joints q_goal = q_projected;
  q_goal.head<3>() += Eigen::Vector3d(-0.3, 0.3, 0.3);
  q_goal.tail<3>() += Eigen::Vector3d(-3e-3, -2e-3, -1e-3);
  q_goal = ProjectToLimits(model, q_goal);
  req.p_B_target = SolveFk(model, q_goal, nullptr, FkOutput::kTipOnly).X_B_tip.translation();
  const double start_distance_m =
      (SolveFk(model, q_projected, nullptr, FkOutput::kTipOnly).X_B_tip.translation() -
       req.p_B_target).norm();
  ASSERT_GT(start_distance_m, 1e-3) << "the target must need a solve";
  const IkResult res = ik.Solve(req, nullptr);
  ASSERT_TRUE(IsValid(model, res.q));
  EXPECT_TRUE(res.converged);
  EXPECT_LE(res.residual, kConvergedTolM);
  IkRequest from_projected = req;
  from_projected.q_current = q_projected;
  const IkResult ref = ik.Solve(from_projected, nullptr);
  EXPECT_EQ(res.q, ref.q);
  EXPECT_EQ(res.iterations, ref.iterations);
  EXPECT_EQ(res.residual, ref.residual);
  EXPECT_GT(res.iterations, 0);
}

TEST(HybridIk, BadConfigThrows) {
  IkConfig cfg;
  cfg.tolerance_mm = 0.0;
  EXPECT_THROW(HybridIk(CtcrModel{}, cfg), std::invalid_argument);
}

}  // namespace
}  // namespace ctcr::robot
