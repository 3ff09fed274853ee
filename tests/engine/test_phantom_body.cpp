// engine/phantom_body: the phantom as a Bullet rigid body on its mount: it hangs at its
// pose under its weight, a steady push moves it by F/k, the impulses of gravity, mount
// and applied loads balance its momentum, it rests on a table, sleeps and wakes, and two
// runs are bit-identical.
#include "engine/phantom_body.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "scenes/phantom.h"
#include "scenes/scenario.h"

namespace ctcr::engine {
namespace {

constexpr double kDt = 0.004;  // the world step
const Eigen::Vector3d kG(0, 0, -9.81);
// The bound for the mount's static deflection (Bullet's explicit spring has its
// equilibrium at exactly F/k; float positions resolve 2 nm at 30 mm, 0.02 % of 10 um).
constexpr double kDeflectionRel = 0.02;
// Bullet keeps positions in float: at ~20 mm from the origin one ulp is 2 nm, and an
// unloaded hanging phantom settles within a few ulps of its preloaded rest pose.
constexpr double kRestPoseM = 2e-8;
// The mount's reaction sums float impulses over sub-steps: relative float precision
// (1.2e-7) times a few terms.
constexpr double kFloatRel = 1e-5;

scenes::TriangleMesh BowlMesh() {
  static const scenes::TriangleMesh mesh = scenes::Phantom(scenes::LoadScenario("bowl").phantom).Mesh(1e-3);
  return mesh;
}

PhantomBodyConfig Awake() {  // sleep off: every step integrates
  PhantomBodyConfig c;
  c.sleep_speed_mm_per_s = 0.0;
  return c;
}

Eigen::Isometry3d Placement() {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(3e-3, -3e-3, 0.0);
  return X;
}

TEST(PhantomBody, HangsAtItsPoseAndTheMountBearsItsWeight) {
  PhantomBody b(BowlMesh(), Placement(), Awake(), {}, kG, kDt);
  const double m = b.mass_properties().mass_kg;
  ASSERT_GT(m, 0.040);  // ~46 g: 24.9 cm^3 at 1850 kg/m^3
  ASSERT_LT(m, 0.050);
  // 74 Hz at 1e4 N/m: omega dt = 1.9, so several sub-steps.
  EXPECT_GE(b.substeps(), int(std::ceil(std::sqrt(1e4 / m) * kDt / 0.25)));
  double t = 0;
  for (int k = 0; k < 125; ++k) b.StepTo(t += kDt);
  EXPECT_LT((b.X_W_P().translation() - Placement().translation()).norm(), kRestPoseM);
  EXPECT_LT(Eigen::AngleAxisd(b.X_W_P().linear() * Placement().linear().transpose()).angle(), 1e-6);
  EXPECT_NEAR(b.MountReaction_W().z() / (m * 9.81), 1.0, kFloatRel);
  EXPECT_LT(b.MountReaction_W().head<2>().norm(), kFloatRel * m * 9.81);
}

// The seeded liquid's load, off the axis: the clamp is preloaded with it, so under it the
// phantom stays at its pose; with sleep on it starts asleep there.
TEST(PhantomBody, RestLoadIsPreloadedAndItStartsAsleepUnderIt) {
  const Eigen::Vector3d F(0, 0, -0.02), tau = Eigen::Vector3d(4e-3, 1e-3, 0).cross(F);  // 2 g at 4 mm
  PhantomBody b(BowlMesh(), Placement(), Awake(), {}, kG, kDt);
  b.SetRestLoad(F, tau);
  EXPECT_FALSE(b.asleep());
  double t = 0;
  for (int k = 0; k < 125; ++k) {
    b.AddWrench(F, tau);
    b.StepTo(t += kDt);
  }
  EXPECT_LT((b.X_W_P().translation() - Placement().translation()).norm(), kRestPoseM);
  EXPECT_LT(Eigen::AngleAxisd(b.X_W_P().linear() * Placement().linear().transpose()).angle(), 1e-6);
  EXPECT_NEAR(b.MountReaction_W().z(), b.mass_properties().mass_kg * 9.81 - F.z(), kFloatRel * 0.5);
  // Without the preload the same load tilts it by tau / k_angular.
  PhantomBody c(BowlMesh(), Placement(), Awake(), {}, kG, kDt);
  t = 0;
  for (int k = 0; k < 125; ++k) {
    c.AddWrench(F, tau);
    c.StepTo(t += kDt);
  }
  EXPECT_GT(Eigen::AngleAxisd(c.X_W_P().linear() * Placement().linear().transpose()).angle(),
            0.5 * tau.norm());
  PhantomBody d(BowlMesh(), Placement(), PhantomBodyConfig{}, {}, kG, kDt);
  d.SetRestLoad(F, tau);
  EXPECT_TRUE(d.asleep());
}

// A steady push through the centre of mass, and a steady torque, against the defaults.
TEST(PhantomBody, SteadyPushMovesItByForceOverStiffness) {
  const PhantomBodyConfig cfg = Awake();
  for (int axis = 0; axis < 3; ++axis) {
    PhantomBody b(BowlMesh(), Placement(), cfg, {}, kG, kDt);
    const Eigen::Vector3d p0 = b.p_W_com();
    const Eigen::Vector3d F = 0.5 * Eigen::Vector3d::Unit(axis);  // 50 um at 1e4 N/m
    double t = 0;
    for (int k = 0; k < 250; ++k) {  // 1 s: the 74 Hz mode at damping ratio 0.5 is gone in 0.05 s
      b.AddForce(b.p_W_com(), F);
      b.StepTo(t += kDt);
    }
    const Eigen::Vector3d d = b.p_W_com() - p0;
    const double expected = F.norm() / cfg.mount_stiffness_N_per_m;
    std::printf("axis %d: moved %.4f um, F/k %.4f um\n", axis, d[axis] * 1e6, expected * 1e6);
    EXPECT_NEAR(d[axis] / expected, 1.0, kDeflectionRel) << "axis " << axis;
    EXPECT_LT((d - d[axis] * Eigen::Vector3d::Unit(axis)).norm(), kDeflectionRel * expected);
  }
  // Torque about the centre of mass: turns it by tau / k_angular (Euler angles = axis
  // angle to second order at 0.01 rad).
  PhantomBody b(BowlMesh(), Placement(), cfg, {}, kG, kDt);
  const Eigen::Vector3d tau(0, 0, 0.01);  // N m: 0.01 rad at 1 N m/rad
  const Eigen::Vector3d p_com = b.p_W_com();
  double t = 0;
  for (int k = 0; k < 250; ++k) {
    // The torque about the P origin that is tau about the centre of mass.
    b.AddWrench(Eigen::Vector3d::Zero(), tau);
    b.StepTo(t += kDt);
  }
  const Eigen::AngleAxisd turn(b.X_W_P().linear() * Placement().linear().transpose());
  const double expected = tau.norm() / cfg.mount_angular_stiffness_N_m_per_rad;
  std::printf("turned %.6f rad, tau/k %.6f rad\n", turn.angle() * turn.axis().z(), expected);
  EXPECT_NEAR(turn.angle() * turn.axis().z() / expected, 1.0, kDeflectionRel);
  EXPECT_LT((b.p_W_com() - p_com).norm(), kDeflectionRel * 0.5 / cfg.mount_stiffness_N_per_m);
}

// Over a segment of ringing under a varying off-centre load: the impulse of gravity, the
// mount's reaction and the applied force equals the change of momentum m (v_end - v_start),
// on the clamp and on the table (where the load makes it slide and rock).
TEST(PhantomBody, ImpulsesBalanceTheChangeOfMomentum) {
  for (const std::string mount : {"clamped", "table"}) {
    PhantomBodyConfig cfg = Awake();
    cfg.mount = mount;
    PhantomBody b(BowlMesh(), Placement(), cfg, {}, kG, kDt);
    const double m = b.mass_properties().mass_kg;
    double t = 0;
    auto force = [](double t) {
      return Eigen::Vector3d(0.3 * std::sin(40 * t), 0.2 * std::cos(25 * t), -0.4 * std::sin(60 * t));
    };
    for (int k = 0; k < 10; ++k) {  // into the transient
      b.AddForce(b.p_W_com() + Eigen::Vector3d(8e-3, 0, 5e-3), force(t));
      b.StepTo(t += kDt);
    }
    const Eigen::Vector3d v0 = b.v_W_com();
    Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
    double scale = 0.0;  // what float round-off is relative to, N s
    const int steps = 100;
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector3d F = force(t);
      b.AddForce(b.p_W_com() + Eigen::Vector3d(8e-3, 0, 5e-3), F);
      b.StepTo(t += kDt);
      impulse += (m * kG + b.MountReaction_W() + F) * kDt;
      scale += (m * kG.norm() + b.MountReaction_W().norm() + F.norm()) * kDt +
               m * b.v_W_com().norm() * b.substeps();
    }
    const Eigen::Vector3d dp = m * (b.v_W_com() - v0);
    // Bullet integrates in float: each impulse (gravity, applied, each spring's) is rounded
    // once, and each sub-step rounds the velocity once per solver iteration (10) and once
    // for the forces. Twenty roundings of half an ulp each bound it with room to spare.
    constexpr double kRoundings = 20.0;
    const double tol = kRoundings * FLT_EPSILON * scale;
    std::printf("%s: momentum change %.4e N s, impulse %.4e N s, mismatch %.3e N s (tolerance %.3e)\n",
                mount.c_str(), dp.norm(), impulse.norm(), (dp - impulse).norm(), tol);
    ASSERT_GT(dp.norm(), 10 * tol) << mount;  // the segment moves: the check has something to check
    EXPECT_LT((dp - impulse).norm(), tol) << mount;
  }
}

TEST(PhantomBody, RestsOnTheTableWhichBearsItsWeightAndHoldsAPushBelowFriction) {
  PhantomBodyConfig cfg = Awake();
  cfg.mount = "table";
  PhantomBody b(BowlMesh(), Placement(), cfg, {}, kG, kDt);
  const double m = b.mass_properties().mass_kg;
  double t = 0, reaction = 0;
  const int steps = 250;
  for (int k = 0; k < steps; ++k) {
    b.StepTo(t += kDt);
    if (k >= steps - 50) reaction += b.MountReaction_W().z() / 50;
  }
  // Rigid contact by Baumgarte projection: the block sinks by g h^2 / erp = 3 um
  // (phantom_body.cpp) before the projection holds it; three times that for rocking.
  constexpr double kTableSinkM = 10e-6;
  // The contact impulses sum to the weight on average; Bullet's projection adds a
  // correction of the sink's rate, ~1e-3 of it.
  constexpr double kTableWeightRel = 5e-3;
  std::printf("on the table: sank %.3f um, table bears %.5f of the weight\n",
              (Placement().translation() - b.X_W_P().translation()).z() * 1e6, reaction / (m * 9.81));
  EXPECT_LT((b.X_W_P().translation() - Placement().translation()).norm(), kTableSinkM);
  EXPECT_NEAR(reaction / (m * 9.81), 1.0, kTableWeightRel);
  // A sideways push at half the friction limit, through the centre of mass: it sticks.
  const Eigen::Vector3d p0 = b.p_W_com();
  for (int k = 0; k < steps; ++k) {
    b.AddForce(b.p_W_com(), Eigen::Vector3d(0.5 * cfg.table_friction * m * 9.81, 0, 0));
    b.StepTo(t += kDt);
  }
  EXPECT_LT((b.p_W_com() - p0).norm(), kTableSinkM);
  // At 1.5 times the limit it slides (0.25 g for 0.1 s: 12 mm; too little to tip it, its
  // centre of mass 13 mm above a 15 mm half base).
  for (int k = 0; k < 25; ++k) {
    b.AddForce(b.p_W_com(), Eigen::Vector3d(1.5 * cfg.table_friction * m * 9.81, 0, 0));
    b.StepTo(t += kDt);
  }
  EXPECT_GT(b.p_W_com().x() - p0.x(), 1e-4);
}

TEST(PhantomBody, SleepsUnderSteadyLoadsAndWakesWhenTheyChange) {
  const PhantomBodyConfig cfg;  // defaults: sleeps
  PhantomBody b(BowlMesh(), Placement(), cfg, {}, kG, kDt);
  double t = 0;
  for (int k = 0; k < 50 && !b.asleep(); ++k) b.StepTo(t += kDt);
  ASSERT_TRUE(b.asleep());
  const Eigen::Isometry3d X = b.X_W_P();
  b.AddForce(b.p_W_com(), Eigen::Vector3d(0, 0, -0.5 * cfg.wake_load_N));  // below the wake load
  b.StepTo(t += kDt);
  EXPECT_TRUE(b.asleep());
  EXPECT_EQ(b.X_W_P().matrix(), X.matrix());
  EXPECT_EQ(b.v_W(), Eigen::Vector3d::Zero());
  // Asleep, the mount bears gravity and the applied load: the static balance.
  EXPECT_NEAR(b.MountReaction_W().z(), b.mass_properties().mass_kg * 9.81 + 0.5 * cfg.wake_load_N, 1e-12);
  b.AddForce(b.p_W_com(), Eigen::Vector3d(0, 0, -0.5));
  b.StepTo(t += kDt);
  EXPECT_FALSE(b.asleep());
  EXPECT_LT(b.X_W_P().translation().z(), X.translation().z());
}

TEST(PhantomBody, SameInputsGiveBitIdenticalPoses) {
  auto run = [] {
    PhantomBodyConfig cfg;
    PhantomMotionConfig motion;
    motion.amplitude_mm = {1.0, 0.0, 0.5};
    motion.period_s = 0.5;
    PhantomBody b(BowlMesh(), Placement(), cfg, motion, kG, kDt);
    std::vector<Eigen::Matrix4d> poses;
    double t = 0;
    for (int k = 0; k < 100; ++k) {
      b.AddForce(b.p_W_com() + Eigen::Vector3d(5e-3, 0, 0), Eigen::Vector3d(0, 0.01 * std::sin(k), 0));
      b.StepTo(t += kDt);
      poses.push_back(b.X_W_P().matrix());
    }
    return poses;
  };
  EXPECT_EQ(run(), run());
}

// The driven mount: the anchor follows phantom_motion and the body follows the anchor,
// lagging by its spring's deflection under the motion's acceleration.
TEST(PhantomBody, ScriptedMotionDrivesTheAnchor) {
  PhantomMotionConfig motion;
  motion.amplitude_mm = {3.0, 0.0, 0.0};
  motion.period_s = 2.0;
  PhantomBody b(BowlMesh(), Placement(), PhantomBodyConfig{}, motion, kG, kDt);
  double t = 0;
  while (t < 0.5 - 1e-9) b.StepTo(t += kDt);  // a quarter period: the full excursion
  // m A omega^2 / k = 46 g x 3 mm x pi^2 / 1e4 N/m = 0.14 um, and the ring-down of the
  // start (velocity jump of A omega = 9 mm/s at 74 Hz: 19 um, decayed by e^-116).
  constexpr double kFollowM = 0.5e-6;
  EXPECT_NEAR(b.X_W_P().translation().x() - Placement().translation().x(), 3e-3, kFollowM);
}

TEST(PhantomBody, BadMountsAreRejectedNamingTheKey) {
  PhantomBodyConfig cfg;
  cfg.mount = "table";
  PhantomMotionConfig motion;
  motion.amplitude_mm = {1.0, 0.0, 0.0};
  EXPECT_THROW(PhantomBody(BowlMesh(), Placement(), cfg, motion, kG, kDt), std::invalid_argument);
  cfg.mount = "clamped";
  cfg.mount_stiffness_N_per_m = 1e7;  // 2.3 kHz: ~300 sub-steps, accepted
  EXPECT_NO_THROW(PhantomBody(BowlMesh(), Placement(), cfg, {}, kG, kDt));
  cfg.density_kg_per_m3 = 200.0;  // a light block on the stiffest angular spring: 18 kHz
  cfg.mount_angular_stiffness_N_m_per_rad = 1e4;
  try {
    PhantomBody b(BowlMesh(), Placement(), cfg, {}, kG, kDt);
    FAIL() << "a mount needing over 1000 sub-steps was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mount_angular_stiffness_N_m_per_rad"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ctcr::engine
