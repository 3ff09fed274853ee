// Suction sink: removal follows the flow cap while submerged, nothing in air.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

TEST(Sink, RemovesFlowCapIntegralWhileSubmerged) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(6e-3, 6e-3, 8e-3), Eigen::Vector3d(6e-3, 6e-3, 4e-3));
  const int64_t n0 = sc.state.size();
  Sink sink;
  sink.position_W = Eigen::Vector3d(3e-3, 3e-3, 2e-3);  // 2 mm under the surface
  sink.axis_W = -Eigen::Vector3d::UnitZ();
  sink.flow_cap_m3_per_s = 2e-7;                        // 0.2 mL/s: 1600 particles/s
  StepInputs in;
  in.dt_s = 0.004;
  in.sinks = {sink};
  const int steps = 15;
  for (int k = 0; k < steps; ++k) {
    const int64_t before = sc.state.size();
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    // The work count sums each sub-step's particles at its start: the first sub-step
    // holds all of them, the later ones at least what is left at the end.
    EXPECT_LE(r.particle_substeps, before * r.substeps);
    EXPECT_GE(r.particle_substeps, before + int64_t(sc.state.size()) * (r.substeps - 1));
    // Never more than Q dt per world step (plus the one particle of carried budget).
    EXPECT_LE(r.removed_this_step, std::floor(sink.flow_cap_m3_per_s * in.dt_s / sc.model->particle_volume_m3()) + 1);
  }
  const double expected = sink.flow_cap_m3_per_s * steps * in.dt_s / sc.model->particle_volume_m3();
  // The budget is whole particles: removal lags the integral by under one particle.
  EXPECT_LE(double(sc.state.removed_count), expected + 1e-9);
  EXPECT_GE(double(sc.state.removed_count), expected - 1.0);
  EXPECT_EQ(sc.state.initial_count, sc.state.size() + sc.state.removed_count);
  EXPECT_EQ(n0, sc.state.size() + sc.state.removed_count);
}

TEST(Sink, RemovesNothingInAir) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(6e-3, 6e-3, 8e-3), Eigen::Vector3d(6e-3, 6e-3, 2e-3));
  const int64_t n0 = sc.state.size();
  Sink sink;
  sink.position_W = Eigen::Vector3d(3e-3, 3e-3, 6e-3);  // 4 mm above the surface
  sink.flow_cap_m3_per_s = 2e-7;
  StepInputs in;
  in.dt_s = 0.004;
  in.sinks = {sink};
  for (int k = 0; k < 10; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    EXPECT_EQ(r.particle_substeps, n0 * r.substeps);
  }
  EXPECT_EQ(sc.state.removed_count, 0);
  EXPECT_EQ(sc.state.size(), n0);
}

}  // namespace
}  // namespace ctcr::fluid
