// Same input, any thread count, any machine: bit-identical state.
#include <gtest/gtest.h>

#include <cstdint>

#include "fluid/state_digest.h"
#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

FluidState RunWithThreads(int threads) {
  FluidParams p = BloodParams();
  p.thread_count = threads;
  p.min_particles_for_threads = 0;  // 512 particles: on the workers all the same
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 4e-3, 6e-3), Eigen::Vector3d(4e-3, 4e-3, 4e-3));
  StepInputs in;
  in.dt_s = 0.004;
  Sink sink;
  sink.position_W = Eigen::Vector3d(1e-3, 2e-3, 1e-3);
  in.sinks = {sink};
  for (int k = 0; k < 10; ++k) Step(*sc.model, sc.state, in);
  return std::move(sc.state);
}

TEST(Determinism, BitIdenticalWithOneAndTwoThreads) {
  const FluidState a = RunWithThreads(1), b = RunWithThreads(2);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.substep_count, 10);
  EXPECT_EQ(a.removed_count, b.removed_count);
  EXPECT_EQ(a.x, b.x);  // exact comparison of every double
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.vy, b.vy);
  EXPECT_EQ(a.vz, b.vz);
  EXPECT_EQ(a.pressure_pa, b.pressure_pa);
}

// The build pins the instruction set and turns multiply-add contraction off
// (cmake/ProjectOptions.cmake), so this state is the same on every x86-64 machine;
// under -march=native it was not (fluid README, "Reproducible on every machine").
// Recorded at the commit that made the sink fade its captures over 4 sub-steps
// (FluidParams::sink_fade_substeps; 0xf319ab4f401533f2 before). A change that alters
// results on purpose records the new digest here, and reruns the reference tables
// (experiments/reference/), which this digest stands for.
constexpr uint64_t kBoxDigest = 0xbdc7a4a7100eb6e5ull;

TEST(Determinism, SameStateOnEveryMachine) {
  const uint64_t digest = StateDigest(RunWithThreads(2));
  EXPECT_EQ(digest, kBoxDigest) << std::hex << "digest 0x" << digest;
}

}  // namespace
}  // namespace ctcr::fluid
