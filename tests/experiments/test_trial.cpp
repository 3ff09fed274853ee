// The runner's view of a trial (trial.h): simulated time as world steps.
#include "experiments/trial.h"

#include <gtest/gtest.h>

namespace ctcr::experiments {
namespace {

// Issue 40: records showed 15.135999999998777 s, a sum of 3,784 steps of 4 ms.
TEST(Trial, StepsToSecondsGivesTheDecimalTime) {
  EXPECT_EQ(StepsToSeconds(3784, 0.004), 15.136);
  EXPECT_EQ(StepsToSeconds(475, 0.004), 1.9);  // 475 x 0.004 is 1.9000000000000001
  EXPECT_EQ(StepsToSeconds(0, 0.004), 0.0);
  EXPECT_EQ(StepsToSeconds(30000, 0.004), 120.0);
  // A step that is no whole number of Hz: steps x dt.
  EXPECT_EQ(StepsToSeconds(3, 0.0015), 3 * 0.0015);
}

TEST(Trial, StateWorkAddsStepCountsWhereThereAreSome) {
  StateWork a;
  EXPECT_FALSE(a.world_steps.has_value());
  a += StateWork{.world_steps = 1};
  a += StateWork{.world_steps = 1};
  a += StateWork{};  // one without a count adds none
  EXPECT_EQ(a.world_steps, 2);
}

}  // namespace
}  // namespace ctcr::experiments
