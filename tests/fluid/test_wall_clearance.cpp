// The wall clearance: a particle the step would leave nearer a wall than
// wall_clearance_factor spacings is put back at that distance, and
// StepResult::wall_projections counts it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// m: the baked box distance is trilinear in float nodes; a flat floor reads exact
// to their rounding (1e-7 of a few mm).
constexpr double kBakedDistanceTolM = 1e-8;
// The wall barrier at 0.03 cut the wall projections of fluid_probe's 8 mm column 11x and of
// the Bowl 4x (fluid/MEASUREMENTS.md, 2026-12-22 07:15), this 4 mm column's 4.3x: at least 3x.
constexpr int64_t kBarrierProjectionCut = 3;

// A still particle 0.03 mm above the floor of a 6 mm box, and one at its centre: no
// gravity, no adhesion, and too few neighbours for any pressure, so only the
// clearance moves anything.
struct Pair {
  testing::BoxScene scene;
  double clear_m = 0.0;
};
Pair MakePair(double clearance_factor) {
  FluidParams p = WaterParams();
  p.particle_spacing_m = 5e-4;
  p.gravity_m_per_s2 = {0.0, 0.0, 0.0};
  p.adhesion = 0.0;
  p.wall_clearance_factor = clearance_factor;
  Pair s{testing::MakeBoxScene(p, Eigen::Vector3d::Constant(6e-3), Eigen::Vector3d::Constant(1e-3)),
         clearance_factor * p.particle_spacing_m};
  // In place of the seeded block.
  s.scene.state = MakeState(*s.scene.model, {Eigen::Vector3d(3e-3, 3e-3, 3e-5),
                                             Eigen::Vector3d(3e-3, 3e-3, 3e-3)});
  return s;
}

// One 1 ms step of the pair: its one sub-step's result, and the heights (m) of the low
// and the high particle after it (particles are sorted by grid cell: told apart by height).
struct Stepped {
  StepResult r;
  double z_low = 0.0, z_high = 0.0;
};
Stepped StepPair(Pair& s) {
  StepInputs in;
  in.dt_s = 1e-3;
  Stepped out{Step(*s.scene.model, s.scene.state, in)};
  EXPECT_EQ(out.r.status, FluidStatus::kOk) << out.r.message;
  EXPECT_EQ(out.r.substeps, 1);
  EXPECT_EQ(s.scene.state.size(), 2);
  if (s.scene.state.size() == 2) {
    out.z_low = std::min(s.scene.state.z[0], s.scene.state.z[1]);
    out.z_high = std::max(s.scene.state.z[0], s.scene.state.z[1]);
  }
  return out;
}

TEST(WallClearance, PutsAParticleBackAtTheClearanceAndCountsIt) {
  Pair s = MakePair(0.15);
  const Stepped st = StepPair(s);
  EXPECT_EQ(st.r.wall_projections, 1);
  EXPECT_NEAR(st.z_low, s.clear_m, kBakedDistanceTolM);
  EXPECT_EQ(st.z_high, 3e-3);
}

TEST(WallClearance, WithoutAClearanceNothingIsMovedOrCounted) {
  Pair s = MakePair(0.0);
  const Stepped st = StepPair(s);
  EXPECT_EQ(st.r.wall_projections, 0);
  EXPECT_EQ(st.z_low, 3e-5);
  EXPECT_EQ(st.z_high, 3e-3);
}

// The 4 x 4 x 8 mm column, 3 mm deep, relaxed from its lattice (0.5 mm spacing), over
// `steps` 4 ms world steps: each step's result.
std::vector<StepResult> StepColumn(FluidParams p, int steps) {
  p.particle_spacing_m = 5e-4;
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(4e-3, 4e-3, 8e-3), Eigen::Vector3d(4e-3, 4e-3, 3e-3));
  RelaxSeededState(*sc.model, sc.state);
  StepInputs in;
  in.dt_s = 4e-3;
  std::vector<StepResult> out;
  for (int k = 0; k < steps; ++k) {
    out.push_back(Step(*sc.model, sc.state, in));
    EXPECT_EQ(out.back().status, FluidStatus::kOk) << out.back().message;
  }
  return out;
}

// Its wall projections over world steps 25-34, once it has settled under gravity (0.1 s).
int64_t ProjectionsOfASettledColumn(double wall_barrier) {
  FluidParams p = BloodParams();
  p.wall_barrier = wall_barrier;
  const std::vector<StepResult> steps = StepColumn(p, 35);
  int64_t total = 0;
  for (size_t k = 25; k < steps.size(); ++k) total += steps[k].wall_projections;
  return total;
}

TEST(WallClearance, TheWallBarrierHoldsTheWallLayerInsteadOfIt) {
  const int64_t plain = ProjectionsOfASettledColumn(0.0), barrier = ProjectionsOfASettledColumn(0.03);
  std::printf("wall projections over 10 settled steps: %lld without the barrier, %lld with\n",
              static_cast<long long>(plain), static_cast<long long>(barrier));
  EXPECT_LT(barrier * kBarrierProjectionCut, plain);
}

TEST(WallClearance, CountsEverySubStepOfAStep) {
  // The settled lattice of the hydrostatic tests rests partly on the clearance: the
  // count over a step is the sum over its sub-steps, at most one per particle each.
  const std::vector<StepResult> steps = StepColumn(WaterParams(), 10);
  int64_t total = 0;
  for (size_t k = 0; k < steps.size(); ++k) {
    const StepResult& r = steps[k];
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    EXPECT_LE(r.wall_projections, r.particle_substeps) << "step " << k;
    total += r.wall_projections;
  }
  EXPECT_GT(total, 0);  // gravity presses the floor layer onto the clearance
}

}  // namespace
}  // namespace ctcr::fluid
