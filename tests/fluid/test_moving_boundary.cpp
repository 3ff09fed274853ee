// Moving boundaries: a capsule pushed through a pool; a container moved and turned.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

// The liquid's momentum against the impulses the step reports on the capsule and the box,
// as a fraction of the capsule's: measured 0.25% (8.8e-9 of 3.5e-6 N s over 0.1 s), the
// wall clearance moving particles without a counted force. A capsule load lost, doubled or
// of the wrong sign is off by 100% or more. (The test counted "more than 20 particles
// faster than a fifth of the capsule", which a push of any strength passes.)
constexpr double kMomentumBalanceTol = 0.02;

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
  Eigen::Vector3d impulse_caps = Eigen::Vector3d::Zero(), impulse_box = Eigen::Vector3d::Zero();
  for (int k = 0; k < 25; ++k) {  // 0.1 s: the capsule moves 5 mm
    c.a_W.x() += speed * in.dt_s;
    c.b_W.x() += speed * in.dt_s;
    in.capsules = {c};
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    impulse_caps += r.capsule_load.force_W * in.dt_s;
    impulse_box += r.body_loads.at(0).force_W * in.dt_s;
    for (int64_t i = 0; i < sc.state.size(); ++i)
      ASSERT_GE(CapsuleDistance(c, sc.state.position(i)), 0.0) << "particle " << i << " inside, step " << k;
  }
  EXPECT_EQ(sc.state.size(), n1);
  // Liquid ahead of the capsule was pushed: particles in its swept slab moved on.
  int moving = 0;
  for (int64_t i = 0; i < sc.state.size(); ++i)
    if (sc.state.vx[i] > 0.2 * speed) ++moving;
  EXPECT_GT(moving, 20);
  // Momentum balance: the liquid starts at rest, so its momentum now is gravity's impulse
  // less those it gave the capsule and the box (the loads the step reports, the force on
  // the tube and on the phantom in the world). The pressure pairs cancel inside.
  Eigen::Vector3d P_W = Eigen::Vector3d::Zero();
  for (int64_t i = 0; i < sc.state.size(); ++i)
    P_W += sc.model->particle_mass_kg() * sc.state.velocity(i);
  const double mass_kg = sc.model->particle_mass_kg() * double(sc.state.size());
  const Eigen::Vector3d g_W(p.gravity_m_per_s2[0], p.gravity_m_per_s2[1], p.gravity_m_per_s2[2]);
  const Eigen::Vector3d expected_W = mass_kg * g_W * (25 * in.dt_s) - impulse_caps - impulse_box;
  EXPECT_LT((P_W - expected_W).norm(), kMomentumBalanceTol * impulse_caps.norm())
      << "liquid " << P_W.transpose() << " N s, loads say " << expected_W.transpose()
      << "; capsule " << impulse_caps.transpose() << ", box " << impulse_box.transpose();
  // The liquid holds the capsule back.
  EXPECT_LT(impulse_caps.x(), 0.0);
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
