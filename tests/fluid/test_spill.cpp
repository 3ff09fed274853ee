// Spill (FluidParams::spill_depth_m): a particle that falls past the lowest corner of
// every body's box by the spill depth leaves, counted apart from the sink's removal, so
// that initial + emitted == present + removed + spilled; liquid in the cavity stays.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// A lone particle falls freely: the fluid integrates it semi-implicitly (v then x), which
// runs ahead of the exact parabola by at most one sub-step's drop; the removal is checked
// at the end of a world step, so it comes within one world step of the exact crossing.
constexpr double kWorldStepS = 0.004;
constexpr int kStepSlack = 1;

struct SpillScene {
  testing::BoxScene box;
  double box_bottom_z_m = 0.0;  // the lowest corner of the body's baked box
  int64_t pool = 0;             // particles in the cavity
};

// A pool in a 6 mm box and one particle at rest 5 mm beside the box's solid.
SpillScene MakeScene(const FluidParams& p) {
  SpillScene s;
  const Eigen::Vector3d size(6e-3, 6e-3, 6e-3);
  s.box = testing::MakeBoxScene(p, size, Eigen::Vector3d(6e-3, 6e-3, 2e-3));
  s.pool = s.box.state.size();
  const double margin = 2.0 * p.support_radius();  // MakeBoxScene's baked solid margin
  s.box_bottom_z_m = -margin;
  std::vector<Eigen::Vector3d> all;
  for (int64_t i = 0; i < s.pool; ++i) all.push_back(s.box.state.position(i));
  all.push_back(Eigen::Vector3d(size.x() + margin + 5e-3, 3e-3, 4e-3));
  s.box.state = MakeState(*s.box.model, all);
  return s;
}

TEST(Spill, AParticleThatFallsOffTheBodyLeavesAtTheSpillDepth) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = 1e-3;
  p.spill_depth_m = 0.01;
  SpillScene s = MakeScene(p);
  const double z0 = 4e-3, g = 9.81;
  const double drop = z0 - (s.box_bottom_z_m - p.spill_depth_m);
  const int expected_step = int(std::ceil(std::sqrt(2.0 * drop / g) / kWorldStepS));
  StepInputs in;
  in.dt_s = kWorldStepS;
  int spilled_at = -1;
  for (int k = 1; k <= expected_step + 10 && spilled_at < 0; ++k) {
    const StepResult r = Step(*s.box.model, s.box.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    ASSERT_EQ(s.box.state.initial_count,
              s.box.state.size() + s.box.state.removed_count + s.box.state.spilled_count);
    if (r.spilled_this_step > 0) {
      EXPECT_EQ(r.spilled_this_step, 1);
      spilled_at = k;
    }
  }
  ASSERT_GT(spilled_at, 0) << "the falling particle never spilled";
  EXPECT_GE(spilled_at, expected_step - kStepSlack);
  EXPECT_LE(spilled_at, expected_step + kStepSlack);
  EXPECT_EQ(s.box.state.spilled_count, 1);
  EXPECT_EQ(s.box.state.size(), s.pool);  // the pool in the cavity is all there
  for (int64_t i = 0; i < s.box.state.size(); ++i) EXPECT_GT(s.box.state.z[i], s.box_bottom_z_m);
}

TEST(Spill, TheBoxIsTakenAtTheBodysPose) {
  // The body lifted by 20 mm: its box's bottom is 20 mm higher, so the particle
  // (beside it, starting 4 mm above the unlifted box) spills sooner.
  FluidParams p = BloodParams();
  p.particle_spacing_m = 1e-3;
  SpillScene s = MakeScene(p);
  BoundaryPose lifted;
  lifted.X_W_body.translation() = Eigen::Vector3d(0, 0, 0.02);
  StepInputs in;
  in.dt_s = kWorldStepS;
  in.bodies = {lifted};
  // The lifted pool falls to the cavity floor, the particle below the box's bottom.
  std::vector<Eigen::Vector3d> moved;
  for (int64_t i = 0; i < s.box.state.size(); ++i) moved.push_back(s.box.state.position(i) + Eigen::Vector3d(0, 0, 0.02));
  moved.back().z() = 4e-3;
  s.box.state = MakeState(*s.box.model, moved);
  const double drop = 4e-3 - (0.02 + s.box_bottom_z_m - p.spill_depth_m);
  ASSERT_LT(drop, 0.0);  // already below it: the first step takes it
  const StepResult r = Step(*s.box.model, s.box.state, in);
  ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
  EXPECT_EQ(r.spilled_this_step, 1);
  EXPECT_EQ(s.box.state.size(), s.pool);
}

TEST(Spill, NothingSpillsWithoutGravity) {
  FluidParams p = BloodParams();
  p.particle_spacing_m = 1e-3;
  SpillScene s = MakeScene(p);
  StepInputs in;
  in.dt_s = kWorldStepS;
  in.gravity_scale = 0.0;
  s.box.state.vz.back() = -5.0;  // thrown down: 20 mm per step, past the depth at once
  for (int k = 0; k < 5; ++k) ASSERT_EQ(Step(*s.box.model, s.box.state, in).spilled_this_step, 0);
  EXPECT_EQ(s.box.state.spilled_count, 0);
}

}  // namespace
}  // namespace ctcr::fluid
