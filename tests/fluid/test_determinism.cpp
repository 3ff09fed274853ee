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
  ASSERT_GT(a.removed_count, 0) << "the sink's removal is part of what is compared";
  EXPECT_EQ(a.removed_count, b.removed_count);
  EXPECT_EQ(a.x, b.x);  // exact comparison of every double
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.vy, b.vy);
  EXPECT_EQ(a.vz, b.vz);
  EXPECT_EQ(a.pressure_pa, b.pressure_pa);
}

// Everything a world step takes in at once, a tube's capsule moving through the pool, a
// sink at its tip and a source: the state and the loads on the box and on the capsules
// (impulses summed in chunk order) are bit-identical on 1 and 2 threads.
struct EverythingRun {
  FluidState state;
  std::vector<StepResult> results;
};

EverythingRun RunEverythingWithThreads(int threads) {
  FluidParams p = BloodParams();
  p.thread_count = threads;
  p.min_particles_for_threads = 0;
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(8e-3, 4e-3, 6e-3), Eigen::Vector3d(4e-3, 4e-3, 4e-3));
  StepInputs in;
  in.dt_s = 0.004;
  Capsule tube;
  tube.radius_m = 0.6e-3;
  tube.v_W = Eigen::Vector3d(0.02, 0.0, 0.0);  // 2 cm/s along x
  Sink sink;
  sink.capture_radius_m = 1.0e-3;
  Source src;
  src.position_W = Eigen::Vector3d(6e-3, 2e-3, 5e-3);  // above the empty half of the box
  src.rate_m3_per_s = 2.0e-7;
  in.sources = {src};
  EverythingRun run;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Vector3d x(1.0e-3 + k * in.dt_s * tube.v_W.x(), 2e-3, 0.0);
    tube.a_W = x + Eigen::Vector3d(0, 0, 1.2e-3);
    tube.b_W = x + Eigen::Vector3d(0, 0, 8e-3);
    sink.position_W = tube.a_W - Eigen::Vector3d(0, 0, tube.radius_m);
    sink.axis_W = -Eigen::Vector3d::UnitZ();
    in.capsules = {tube};
    in.sinks = {sink};
    run.results.push_back(Step(*sc.model, sc.state, in));
  }
  run.state = std::move(sc.state);
  return run;
}

TEST(Determinism, BitIdenticalWithACapsuleASinkAndASource) {
  const EverythingRun a = RunEverythingWithThreads(1), b = RunEverythingWithThreads(2);
  ASSERT_GT(a.state.removed_count, 0) << "the sink must remove for the test to compare it";
  ASSERT_GT(a.state.emitted_count, 0) << "the source must emit for the test to compare it";
  ASSERT_GT(a.results.back().capsule_load.force_W.norm(), 0.0) << "the capsule must be loaded";
  EXPECT_EQ(a.state.removed_count, b.state.removed_count);
  EXPECT_EQ(a.state.emitted_count, b.state.emitted_count);
  EXPECT_EQ(StateDigest(a.state), StateDigest(b.state));
  EXPECT_EQ(a.state.pressure_pa, b.state.pressure_pa);
  ASSERT_EQ(a.results.size(), b.results.size());
  for (size_t k = 0; k < a.results.size(); ++k) {
    const StepResult& x = a.results[k];
    const StepResult& y = b.results[k];
    ASSERT_EQ(x.body_loads.size(), y.body_loads.size());
    for (size_t i = 0; i < x.body_loads.size(); ++i) {
      EXPECT_EQ(x.body_loads[i].force_W, y.body_loads[i].force_W) << k;
      EXPECT_EQ(x.body_loads[i].torque_W, y.body_loads[i].torque_W) << k;
    }
    EXPECT_EQ(x.capsule_load.force_W, y.capsule_load.force_W) << k;
    EXPECT_EQ(x.capsule_load.torque_W, y.capsule_load.torque_W) << k;
    EXPECT_EQ(x.solver_iterations, y.solver_iterations) << k;
    EXPECT_EQ(x.divergence_iterations, y.divergence_iterations) << k;
    EXPECT_EQ(x.max_density_error, y.max_density_error) << k;
  }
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
