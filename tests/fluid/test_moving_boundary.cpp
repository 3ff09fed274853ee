// Moving boundaries: a capsule pushed through a pool; a container moved and turned.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

TEST(MovingBoundary, CapsuleDisplacesLiquidAndNoParticleCrossesIt) {
  FluidParams p = BloodParams();
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(10e-3, 4e-3, 6e-3), Eigen::Vector3d(10e-3, 4e-3, 3e-3));
  const int64_t n0 = sc.state.size();
  const double speed = 0.05;  // m/s along +x
  Capsule c{Eigen::Vector3d(2e-3, 2e-3, 0.8e-3), Eigen::Vector3d(2e-3, 2e-3, 5e-3), 0.6e-3,
            Eigen::Vector3d(speed, 0, 0)};
  StepInputs in;
  in.dt_s = 0.004;
  // Start with the capsule in air above the pool path? No: it starts in the pool,
  // so first clear the particles the seeding put inside it.
  {
    std::vector<Eigen::Vector3d> keep;
    for (int64_t i = 0; i < sc.state.size(); ++i)
      if (CapsuleDistance(c, sc.state.position(i)) > 0.25 * p.particle_spacing_m) keep.push_back(sc.state.position(i));
    sc.state = MakeState(*sc.model, keep);
  }
  const int64_t n1 = sc.state.size();
  ASSERT_LT(n1, n0);
  double mean_x0 = 0;
  for (int64_t i = 0; i < n1; ++i) mean_x0 += sc.state.x[i];
  mean_x0 /= n1;
  for (int k = 0; k < 25; ++k) {  // 0.1 s: the capsule moves 5 mm
    c.a_W.x() += speed * in.dt_s;
    c.b_W.x() += speed * in.dt_s;
    in.capsules = {c};
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    for (int64_t i = 0; i < sc.state.size(); ++i)
      ASSERT_GE(CapsuleDistance(c, sc.state.position(i)), 0.0) << "particle " << i << " inside, step " << k;
  }
  EXPECT_EQ(sc.state.size(), n1);
  // Liquid ahead of the capsule was pushed: particles in its swept slab moved on.
  int moving = 0;
  for (int64_t i = 0; i < sc.state.size(); ++i)
    if (sc.state.vx[i] > 0.2 * speed) ++moving;
  EXPECT_GT(moving, 20);
}

TEST(MovingBoundary, TranslatedAndRotatedContainerKeepsItsLiquid) {
  FluidParams p = BloodParams();
  // Open box 6 x 6 x 6 mm, half full, centred on the body origin.
  const Eigen::Vector3d lo(-3e-3, -3e-3, 0), hi(3e-3, 3e-3, 6e-3);
  BoxCavitySdf box{lo, hi, true};
  RigidBoundaryDesc d{"cup", box, lo - Eigen::Vector3d::Constant(2e-3), hi + Eigen::Vector3d::Constant(2e-3), 0.0};
  FluidModel model(p, {d});
  SeedRequest rq{box, lo, Eigen::Vector3d(3e-3, 3e-3, 3e-3)};
  rq.spacing_m = p.particle_spacing_m;
  FluidState st = MakeState(model, SeedLattice(rq).positions_W);
  const int64_t n0 = st.size();
  StepInputs in;
  in.dt_s = 0.004;
  BoundaryPose pose;
  const double v = 0.02, w = 1.0;  // m/s along x, rad/s about z
  pose.v_W = Eigen::Vector3d(v, 0, 0);
  pose.w_W = Eigen::Vector3d(0, 0, w);
  for (int k = 0; k < 25; ++k) {  // 0.1 s: 2 mm and 5.7 degrees
    const double t = (k + 1) * in.dt_s;
    pose.X_W_body = Eigen::Translation3d(v * t, 0, 0) * Eigen::AngleAxisd(w * t, Eigen::Vector3d::UnitZ());
    in.bodies = {pose};
    const StepResult r = Step(model, st, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    const Eigen::Isometry3d X_body_W = pose.X_W_body.inverse();
    for (int64_t i = 0; i < st.size(); ++i)
      ASSERT_GE(box(X_body_W * st.position(i)), 0.0) << "particle " << i << " left the cup, step " << k;
  }
  EXPECT_EQ(st.size(), n0);
}

}  // namespace
}  // namespace ctcr::fluid
