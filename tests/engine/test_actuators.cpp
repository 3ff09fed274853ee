// Actuators approach targets at bounded speed and land exactly.
#include "engine/actuators.h"

#include <gtest/gtest.h>

namespace ctcr::engine {
namespace {

TEST(Actuators, MoveAtMostSpeedTimesDtAndLandExactly) {
  robot::Joints q = robot::Joints::Zero();
  robot::Joints target;
  target << 1.0, -0.5, 0.0, -0.01, 0.002, 0.0;
  robot::Joints speed;
  speed << 1.0, 1.0, 1.0, 0.01, 0.01, 0.01;  // rad/s, m/s
  const double dt = 0.1;
  robot::Joints next = StepActuators(q, target, speed, dt);
  EXPECT_DOUBLE_EQ(next[0], 0.1);
  EXPECT_DOUBLE_EQ(next[1], -0.1);
  EXPECT_DOUBLE_EQ(next[2], 0.0);
  EXPECT_DOUBLE_EQ(next[3], -0.001);
  EXPECT_DOUBLE_EQ(next[4], 0.001);
  for (int k = 0; k < 200; ++k) next = StepActuators(next, target, speed, dt);
  EXPECT_EQ(next, target);  // exact, not approximately
}

}  // namespace
}  // namespace ctcr::engine
