// The capsule chain follows the backbone: radii step where tubes end.
#include "engine/tube_body.h"

#include <gtest/gtest.h>

#include "robot/kinematics.h"

namespace ctcr::engine {
namespace {

constexpr double kTol = 1e-12;

TEST(TubeBody, CapsulesSpanTheBackboneWithTheOutermostRadius) {
  const robot::CtcrModel model;
  robot::Joints q = model.Home();
  const robot::FkResult fk = robot::SolveFk(model, q, nullptr);
  ASSERT_TRUE(fk.converged);
  Eigen::Isometry3d X_W_B = Eigen::Isometry3d::Identity();
  X_W_B.translation() = Eigen::Vector3d(0.01, 0.02, 0.03);
  const TubeBodyState body = MakeTubeBody(fk.backbone, X_W_B);
  ASSERT_GE(body.p_W.size(), 2u);
  ASSERT_EQ(body.radius_m.size(), body.p_W.size() - 1);
  EXPECT_NEAR((body.p_W.back() - X_W_B * fk.X_B_tip.translation()).norm(), 0.0, kTol);
  // Radii never grow toward the tip (tubes nest), and the last segment is the inner tube.
  for (std::size_t i = 1; i < body.radius_m.size(); ++i) EXPECT_LE(body.radius_m[i], body.radius_m[i - 1] + kTol);
  EXPECT_NEAR(body.radius_m.back(), 0.5 * model.tube_set().inner.od_mm * 1e-3, kTol);
  EXPECT_NEAR(body.radius_m.front(), 0.5 * model.tube_set().outer.od_mm * 1e-3, kTol);
  const auto caps = CollisionCapsules(body);
  ASSERT_EQ(caps.size(), body.radius_m.size());
  EXPECT_EQ(caps.back().tube, CollisionTube::kInner);
  EXPECT_EQ(caps.front().tube, CollisionTube::kOuter);
  for (std::size_t i = 0; i + 1 < caps.size(); ++i) EXPECT_NEAR(caps[i].s1_m, caps[i + 1].s0_m, kTol);
  // Fluid capsules: a rigid shift over dt gives that velocity.
  Eigen::Isometry3d X2 = X_W_B;
  X2.translation().x() += 1e-4;
  const TubeBodyState moved = MakeTubeBody(fk.backbone, X2);
  const auto fc = FluidCapsules(moved, &body, 0.01);
  for (const auto& c : fc) EXPECT_NEAR((c.v_W - Eigen::Vector3d(0.01, 0, 0)).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace ctcr::engine
