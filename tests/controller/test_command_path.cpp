// controller/command_path: decisions into joint targets; the way home.
#include "controller/command_path.h"

#include <gtest/gtest.h>

#include "robot/joint_limits.h"

namespace ctcr::controller {
namespace {

Eigen::Matrix<double, 6, 1> RadMm(double ai, double am, double ao, double bi, double bm, double bo) {
  Eigen::Matrix<double, 6, 1> v;
  v << ai, am, ao, bi, bm, bo;
  return v;
}

// Home is two legs: retract at the measured rotations, then turn.
TEST(CommandPath, GoingHomeRetractsFirstThenTurns) {
  const robot::CtcrModel model;
  const robot::HybridIk ik(model);
  const robot::Joints q_home = model.Home();
  CommandRequest r;
  r.command.kind = CommandKind::kGoHome;
  r.q_home = q_home;
  r.q_hold = q_home;
  r.q_measured = robot::JointsFromRadMm(RadMm(1.0, -2.0, 0.5, -30, -12, -2));
  ASSERT_TRUE(robot::IsValid(model, r.q_measured));
  const CommandResult leg1 = ToJointTargets(ik, r, nullptr);
  ASSERT_TRUE(leg1.ok);
  EXPECT_EQ(leg1.q_target.head<3>(), r.q_measured.head<3>());  // rotations stay
  EXPECT_EQ(leg1.q_target.tail<3>(), q_home.tail<3>());        // translations home
  r.q_measured = leg1.q_target;
  const CommandResult leg2 = ToJointTargets(ik, r, nullptr);
  EXPECT_EQ(leg2.q_target, q_home);
  // Already retracted but for a reading 50 um off: the turn comes at once.
  r.q_measured.tail<3>() = q_home.tail<3>() + Eigen::Vector3d::Constant(50e-6);
  EXPECT_EQ(ToJointTargets(ik, r, nullptr).q_target, q_home);
}

}  // namespace
}  // namespace ctcr::controller
