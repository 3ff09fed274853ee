// The world as a whole: mass accounting, suction in air and in liquid, the
// tube as a moving boundary, a moving phantom, a bleeding point, the wall film, determinism.
#include "engine/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>
#include <limits>
#include <string>

#include "engine/phantom_body.h"
#include "robot/hybrid_ik.h"
#include "robot/joint_limits.h"

namespace ctcr::engine {
namespace {

// Coarse liquid (1 mm spacing, ~1.5k particles in the Bowl) keeps this test
// in seconds; the physics checked here does not depend on resolution.
constexpr double kCoarseSpacingMm = 1.0;
// A particle may sit this far inside a wall or tube after a step: the solver
// keeps particles a quarter spacing off walls, and the wall/capsule surface
// is resolved by its baked grid to about a tenth of a spacing.
constexpr double kPenetrationTolM = 0.1e-3;

WorldConfig CoarseConfig() {
  WorldConfig c;
  c.resolution = "spacing";
  c.particle_spacing_mm = kCoarseSpacingMm;
  return c;
}

// Joints that put the plant's tip at p_W (plant == nominal here).
robot::Joints JointsForTip(const World& w, const Eigen::Vector3d& p_W) {
  robot::HybridIk ik(w.nominal_model());
  robot::IkRequest req;
  req.p_B_target = w.X_W_B_nominal().inverse() * p_W;
  req.q_current = w.joints();
  robot::FkState fk;
  const robot::IkResult r = ik.Solve(req, &fk);
  EXPECT_TRUE(r.converged) << "residual " << r.residual;
  return r.q;
}

// No particle inside the phantom's solid, none higher than z_max_m in its frame (m).
void ExpectLiquidInThePhantom(const World& w, const scenes::Phantom& phantom, double z_max_m) {
  const Eigen::Isometry3d X_P_W = w.X_W_phantom().inverse();
  const auto& s = w.fluid_state();
  for (std::int64_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p_P = X_P_W * s.position(i);
    ASSERT_GT(phantom.SignedDistance(p_P), -kPenetrationTolM) << "particle " << i << " in a wall";
    ASSERT_LT(p_P.z(), z_max_m) << "particle " << i << " above z " << z_max_m * 1e3 << " mm";
  }
}

void RunUntilAtTarget(World& w, double max_s) {
  while (!w.AtTarget() && w.time_s() < max_s) w.Step();
}

// Targets that bring the tip to p_W without touching the phantom on the way:
// the tubes turn first with the tip above it, then insert. Straight to the
// joints, the slew would drag the tip across the top face, which stops it.
std::vector<robot::Joints> ApproachTip(const World& w, const Eigen::Vector3d& p_W) {
  const robot::Joints q_target = JointsForTip(w, p_W);
  robot::Joints q_turned = w.joints();
  q_turned.head<3>() = q_target.head<3>();
  return {q_turned, q_target};
}

void MoveTipTo(World& w, const Eigen::Vector3d& p_W, double max_s) {
  for (const robot::Joints& q : ApproachTip(w, p_W)) {
    w.SetJointTargets(q);
    RunUntilAtTarget(w, max_s);
  }
}

TEST(World, HomeTipIsAboveTheLiquidAndSuctionInAirRemovesNothing) {
  const auto scenario = scenes::LoadScenario("bowl");
  World w(CoarseConfig(), scenario, 0);
  const LiquidAccount start = w.liquid();
  ASSERT_GT(start.initial_particles, 500);
  EXPECT_GT(w.p_W_tip().z(), 0.0) << "home tip should be above the phantom's top face";
  for (int i = 0; i < 50; ++i) {
    const WorldStepInfo& info = w.Step();
    ASSERT_EQ(info.fluid.status, fluid::FluidStatus::kOk) << info.fluid.message;
  }
  EXPECT_EQ(w.liquid().removed_particles, 0);
  EXPECT_EQ(w.liquid().present_particles, start.initial_particles);
}

// How far removal may fall short of the flow cap's integral since the first removal:
// the integral's extra step (1.7 particles here), the captures still fading out
// (sink_fade_substeps: 1 at the end here, up to a step's flow), and the budget's fraction
// (< 1). Measured 4.6 short of 378.6 (2026-12-25); 8 leaves about two steps' flow of
// slack. A sink that gets 5% less flow, or a capture zone that runs dry for 3% of the
// time, fails; the bound was half the cap (the fluid's own sink test holds it to one
// particle, where it counts captures, not removals).
constexpr double kFlowShortfallParticles = 8.0;

TEST(World, SuctionInLiquidHoldsItsFlowCapAndMassIsExact) {
  const auto scenario = scenes::LoadScenario("bowl");
  World w(CoarseConfig(), scenario, 0);
  const LiquidAccount start = w.liquid();
  // Lower the tip to 5 mm below the top face, in the liquid (level ~ -1.9 mm).
  const Eigen::Vector3d p_W_target = w.X_W_phantom() * Eigen::Vector3d(0, 0, -5e-3);
  const std::vector<robot::Joints> approach = ApproachTip(w, p_W_target);
  w.SetJointTargets(approach[0]);
  double t_first_removal = -1.0;
  std::int64_t removed_at_first = 0;
  while (w.time_s() < 8.0) {
    if (w.AtTarget()) w.SetJointTargets(approach[1]);
    const WorldStepInfo& info = w.Step();
    ASSERT_EQ(info.fluid.status, fluid::FluidStatus::kOk) << info.fluid.message;
    const LiquidAccount a = w.liquid();
    ASSERT_EQ(a.initial_particles, a.present_particles + a.removed_particles);  // every step
    if (t_first_removal < 0 && a.removed_particles > 0) {
      t_first_removal = w.time_s();
      removed_at_first = a.removed_particles;
    }
    if (a.removed_particles > a.initial_particles / 4) break;
  }
  ASSERT_GT(t_first_removal, 0.0) << "the tip never removed liquid";
  const LiquidAccount end = w.liquid();
  // Never more than the flow cap allows (plus the one particle of a fractional budget).
  const double cap_particles =
      w.flow_cap_m3_per_s() * (w.time_s() - t_first_removal + w.dt_s()) / end.particle_volume_m3;
  EXPECT_LE(end.removed_particles - removed_at_first, cap_particles + 1.0);
  // And, submerged in a full bowl, at it: the sink is flow limited, so it removes the cap's
  // flow but for what the count's window leaves out (kFlowShortfallParticles).
  EXPECT_GE(end.removed_particles - removed_at_first, cap_particles - kFlowShortfallParticles);
  EXPECT_GT(w.liquid().removed_fraction(), 0.0);
  (void)start;
}

TEST(World, TubeDisplacesLiquidAndNoParticleEntersItOrTheWalls) {
  const auto scenario = scenes::LoadScenario("bowl");
  WorldConfig c = CoarseConfig();
  c.suction.enabled = false;
  World w(c, scenario, 0);
  const Eigen::Vector3d p_W_target = w.X_W_phantom() * Eigen::Vector3d(0, 0, -6e-3);
  MoveTipTo(w, p_W_target, 6.0);
  for (int i = 0; i < 50; ++i) w.Step();
  ASSERT_LT((w.p_W_tip() - p_W_target).norm(), 1e-3);
  EXPECT_EQ(w.actuator_stalls(), 0);
  const auto caps = FluidCapsules(w.tube_body(), nullptr, 0.0);
  const auto& s = w.fluid_state();
  const Eigen::Isometry3d X_P_W = w.X_W_phantom().inverse();
  scenes::Phantom phantom(scenario.phantom);
  double worst_tube = 1.0, worst_wall = 1.0;
  for (std::int64_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = s.position(i);
    for (const auto& cap : caps) worst_tube = std::min(worst_tube, fluid::CapsuleDistance(cap, p));
    worst_wall = std::min(worst_wall, phantom.SignedDistance(X_P_W * p));
  }
  EXPECT_GT(worst_tube, -kPenetrationTolM);
  EXPECT_GT(worst_wall, -kPenetrationTolM);
  EXPECT_EQ(w.liquid().present_particles, w.liquid().initial_particles);
}

// The mount settles within ms (74 Hz, half critically damped), and the pool's
// own weight on it is steady to ~0.2% of the pool (15 mN): 5% of a ~0.1 N push.
constexpr double kLoadCellPushRelTol = 0.05;

// The tip driven 2 mm below the bowl's floor (10 mm below the top face) stops
// at it at every step, pressing with a force; without contact it sinks in.
TEST(World, TipDrivenIntoTheFloorStopsAtIt) {
  const auto scenario = scenes::LoadScenario("bowl");
  for (const bool contact : {true, false}) {
    WorldConfig c = CoarseConfig();
    c.particle_spacing_mm = 3.0;  // the liquid plays no part: a few dozen particles
    c.contact.enabled = contact;
    World w(c, scenario, 0);
    const std::vector<robot::Joints> approach = ApproachTip(w, w.X_W_phantom() * Eigen::Vector3d(0, 0, -12e-3));
    double worst = 0.0, max_force = 0.0;
    for (const robot::Joints& q : approach) {
      w.SetJointTargets(q);
      for (int k = 0; k < 1000 && !w.AtTarget(); ++k) {
        const WorldStepInfo& info = w.Step();
        if (info.collision.in_contact) worst = std::max(worst, info.collision.deepest.penetration_m);
        max_force = std::max(max_force, MaxForceN(info.contacts));
      }
    }
    if (contact) {
      EXPECT_LE(worst, 0.05e-3);
      EXPECT_GT(max_force, 0.01);  // N: it presses
      // Held there, the push reaches the phantom's mount: the load cell reads
      // the pool and the phantom plus the tube's push (its reaction on the tube, up).
      for (int k = 0; k < 50; ++k) w.Step();
      const double weighed = w.load_cell_N();
      const double push_N = w.contact_force_W().z();
      ASSERT_GT(push_N, 0.01);
      robot::Joints q_out = w.joints();  // retract, tubes as they are turned
      q_out.tail<3>() = w.nominal_model().Home().tail<3>();
      w.SetJointTargets(q_out);
      double free_N = 0.0;
      for (int k = 0; k < 1000 && (!w.AtTarget() || k < 100); ++k) free_N = (w.Step(), w.load_cell_N());
      ASSERT_EQ(MaxForceN(w.last_step().contacts), 0.0);
      EXPECT_NEAR(weighed - free_N, push_N, kLoadCellPushRelTol * push_N);
      EXPECT_GT(w.p_W_tip().z(), (w.X_W_phantom() * Eigen::Vector3d(0, 0, -10.05e-3)).z());
    } else {
      EXPECT_GT(worst, 1e-3);
      EXPECT_EQ(max_force, 0.0);
    }
  }
}

// The clearance a sample records is the body's least distance to the phantom.
// Known answer: the phantom's analytic SDF sampled along every capsule axis, less
// the capsule's radius. Sampling only overestimates the least distance, by at most
// the sag of a sampled arc, and the phantom's render mesh lies within its chord sag
// of the SDF surface.
constexpr double kClearanceSamplesPerCapsule = 64;
constexpr double kClearanceTolM = 0.05e-3;  // mesh chord sag + sampling, m

// The clearance does not involve the liquid: the coarsest spacing allowed keeps
// the fluid to a few dozen particles and the test to seconds.
constexpr double kFewParticlesSpacingMm = 3.0;

TEST(World, ClearanceIsTheBodysLeastDistanceToThePhantom) {
  const auto scenario = scenes::LoadScenario("bowl");
  WorldConfig c = CoarseConfig();
  c.particle_spacing_mm = kFewParticlesSpacingMm;
  World w(c, scenario, 0);
  const Eigen::Vector3d p_W_target = w.X_W_phantom() * Eigen::Vector3d(0, 0, -6e-3);
  MoveTipTo(w, p_W_target, 6.0);
  ASSERT_FALSE(w.last_step().collision.in_contact);
  // A step checks contacts only; the clearance is the world's to compute on demand.
  EXPECT_TRUE(std::isinf(w.last_step().collision.min_clearance_m));
  const Eigen::Isometry3d X_P_W = w.X_W_phantom().inverse();
  scenes::Phantom phantom(scenario.phantom);
  double sampled = std::numeric_limits<double>::infinity();
  for (const TubeCapsule& c : CollisionCapsules(w.tube_body()))
    for (int k = 0; k <= kClearanceSamplesPerCapsule; ++k) {
      const Eigen::Vector3d p = c.p_W_a + (k / kClearanceSamplesPerCapsule) * (c.p_W_b - c.p_W_a);
      sampled = std::min(sampled, phantom.SignedDistance(X_P_W * p) - c.radius_m);
    }
  ASSERT_GT(sampled, 0.0);
  ASSERT_LT(sampled, 10e-3);  // the tip is in the cavity, near its walls
  EXPECT_NEAR(w.ClearanceM(), sampled, kClearanceTolM);
}

TEST(World, MovingPhantomKeepsItsLiquid) {
  const auto scenario = scenes::LoadScenario("bowl");
  WorldConfig c = CoarseConfig();
  c.phantom_motion.amplitude_mm = {3.0, 0.0, 0.0};
  c.phantom_motion.period_s = 2.0;
  World w(c, scenario, 0);
  scenes::Phantom phantom(scenario.phantom);
  const Eigen::Isometry3d X_W_P0 = w.X_W_phantom();
  // A quarter period: the phantom is at its full 3 mm excursion.
  while (w.time_s() < 0.5) {
    const WorldStepInfo& info = w.Step();
    ASSERT_EQ(info.fluid.status, fluid::FluidStatus::kOk) << info.fluid.message;
  }
  EXPECT_NEAR((w.X_W_phantom().translation() - X_W_P0.translation()).norm(), 3e-3, 1e-5);  // it moved
  ExpectLiquidInThePhantom(w, phantom, 2e-3);
}

// The settled pool's weight reaches the phantom's mount through the fluid's wall loads
// (one step late): the load cell less the phantom's own weight is the liquid's m g. On
// the clamp as trials run it (the phantom and then the pool fall asleep: the cell reads
// the static balance), and kept awake on the clamp and on the table, where the cell
// reads Bullet's spring and contact impulses under a pool that never sleeps.
TEST(World, LoadCellWeighsThePhantomAndItsSettledPool) {
  const auto scenario = scenes::LoadScenario("bowl");
  for (const std::string mount : {"clamped", "clamped awake", "table awake"}) {
    WorldConfig c = CoarseConfig();
    c.suction.enabled = false;
    c.phantom.mount = mount.substr(0, mount.find(' '));
    if (mount.find("awake") != std::string::npos) c.phantom.sleep_speed_mm_per_s = 0.0;
    World w(c, scenario, 0);
    const double g = 9.81;
    const double m_phantom = w.phantom_body().mass_properties().mass_kg;
    // Before the first step: the phantom and the seeded pool, which it rests under.
    const double seeded = double(w.liquid().present_particles) * w.fluid_model().particle_mass_kg() * g;
    EXPECT_NEAR(w.load_cell_N(), m_phantom * g + seeded, 1e-12) << mount;
    double cell = 0.0, wall = 0.0;
    int n = 0;
    while (w.time_s() < 1.0 - 1e-9) {  // settles within ~0.3 s
      const WorldStepInfo& info = w.Step();
      ASSERT_EQ(info.fluid.status, fluid::FluidStatus::kOk) << info.fluid.message;
      if (w.time_s() > 0.6) {
        cell += w.load_cell_N();
        wall += -info.fluid.body_loads[0].force_W.z();
        ++n;
      }
    }
    cell /= n;
    wall /= n;
    const double liquid = double(w.liquid().present_particles) * w.fluid_model().particle_mass_kg() * g;
    std::printf("%s: pool weight %.4f mN: fluid's wall load %.4f mN (%.5f), load cell less phantom %.4f mN "
                "(%.5f); fluid asleep %d, phantom asleep %d\n",
                mount.c_str(), liquid * 1e3, wall * 1e3, wall / liquid, (cell - m_phantom * g) * 1e3,
                (cell - m_phantom * g) / liquid, int(w.last_step().fluid.asleep), int(w.phantom_body().asleep()));
    constexpr double kPoolWeightRel = 0.02;  // the bound (the fluid's own hydrostatic test: 2 %)
    EXPECT_NEAR(wall / liquid, 1.0, kPoolWeightRel) << mount;
    EXPECT_NEAR((cell - m_phantom * g) / liquid, 1.0, kPoolWeightRel) << mount;
    EXPECT_EQ(w.phantom_body().asleep(), mount == "clamped") << mount;
  }
}

// A bleeding point on the Bowl's wall, 0.9 mm above the pool, pouring down the wall at
// 0.05 mL/s for 0.4 s: 20 particles of 1 mm^3 (its one mouth point is free again after
// ~10 ms, a particle is due every 20 ms), none after it stops, all in the cavity, and
// the account counts them: initial (with the emitted) = present + removed.
TEST(World, BleedingAddsItsRateWhileOnAndTheAccountCountsIt) {
  const auto scenario = scenes::LoadScenario("bowl");
  WorldConfig c = CoarseConfig();
  c.suction.enabled = false;
  c.bleeding.enabled = true;
  c.bleeding.position_mm = {8.5, 0.0, -1.0};
  c.bleeding.direction = {-0.3, 0.0, -1.0};
  c.bleeding.rate_mL_per_s = 0.05;
  c.bleeding.start_s = 0.0;
  c.bleeding.stop_s = 0.4;
  World w(c, scenario, 0);
  const LiquidAccount start = w.liquid();
  while (w.time_s() < 0.6 - 1e-9) {
    const WorldStepInfo& info = w.Step();
    ASSERT_EQ(info.fluid.status, fluid::FluidStatus::kOk) << info.fluid.message;
    const LiquidAccount a = w.liquid();
    ASSERT_EQ(a.initial_particles, a.present_particles + a.removed_particles);
    if (w.time_s() > c.bleeding.stop_s + w.dt_s()) {
      EXPECT_EQ(info.fluid.emitted_this_step, 0);
    }
  }
  const double expected = c.bleeding.rate_mL_per_s * 1e-6 * c.bleeding.stop_s / start.particle_volume_m3;
  const std::int64_t emitted = w.liquid().initial_particles - start.initial_particles;
  EXPECT_LE(double(emitted), expected + 1e-9);
  EXPECT_GE(double(emitted), expected - 1.0);
  ExpectLiquidInThePhantom(w, scenes::Phantom(scenario.phantom), 0.0);
}

TEST(World, WetWallsDrainIntoThePoolAndTheAccountHoldsTheFilm) {
  auto scenario = scenes::LoadScenario("bowl");
  scenario.liquid_volume_mL = 0.5;  // a third of the fill: more wet wall above the pool
  WorldConfig c = CoarseConfig();
  c.suction.enabled = false;
  c.film.enabled = true;
  c.film.initial_thickness_um = 100.0;  // drains at ~1 cm/s (30 um: 1 mm/s)
  World w(c, scenario, 0);
  const LiquidAccount start = w.liquid();
  const double film0_mL = start.film_mL();
  EXPECT_GT(film0_mL, 0.01);  // measured 0.026 mL: 100 um over ~260 mm^2 of wall
  const scenes::Phantom phantom(scenario.phantom);
  for (const auto& q : w.film_state().p_B) ASSERT_NEAR(phantom.SignedDistance(q), 0.0, 0.05e-3);
  const auto entered = [](const LiquidAccount& a) { return a.initial_parcels(); };
  const auto held = [](const LiquidAccount& a) {
    return a.parcels_per_particle * (a.present_particles + a.removed_particles) + a.film_parcels + a.film_removed_parcels;
  };
  while (w.time_s() < 1.0 - 1e-9) {
    const WorldStepInfo& info = w.Step();
    ASSERT_EQ(info.fluid.status, fluid::FluidStatus::kOk) << info.fluid.message;
    const LiquidAccount a = w.liquid();
    ASSERT_EQ(entered(a), held(a)) << "t " << w.time_s();
    ASSERT_EQ(a.initial_particles, start.initial_particles);  // the fill; the film counts apart
  }
  const LiquidAccount end = w.liquid();
  EXPECT_LT(end.film_mL(), 0.8 * film0_mL);  // drained into the pool...
  EXPECT_GT(w.film_state().returned_particles, 0);  // ...which took it back as particles
  // Stranded particles joined the film (the fill's loose ones at the wall), not in a loop.
  EXPECT_LE(w.film_state().absorbed_particles, w.film_state().returned_particles);
  EXPECT_DOUBLE_EQ(end.initial_mL(), start.initial_mL());
  EXPECT_EQ(end.removed_fraction(), 0.0);
  // The camera sees the film that is still thick enough: a second liquid set.
  const render::RenderScene scene = w.MakeRenderScene();
  ASSERT_EQ(scene.liquids.size(), 2u);
  EXPECT_GT(scene.liquids[1].p_W.size(), 0u);
  ExpectLiquidInThePhantom(w, phantom, 0.0);
}

TEST(World, BleedingPointInTheSolidOrStoppingBeforeItStartsIsRejected) {
  const auto scenario = scenes::LoadScenario("bowl");
  WorldConfig c = CoarseConfig();
  c.bleeding.enabled = true;
  c.bleeding.position_mm = {12.0, 0.0, -5.0};  // in the block, outside the 10 mm hemisphere
  try {
    World w(c, scenario, 0);
    FAIL() << "a mouth inside the solid was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bleeding.position_mm"), std::string::npos) << e.what();
  }
  c.bleeding.position_mm = {0.0, 0.0, -5.0};
  c.bleeding.start_s = 2.0;
  c.bleeding.stop_s = 1.0;
  EXPECT_THROW(World(c, scenario, 0), std::invalid_argument);
}

TEST(World, BitIdenticalAcrossRunsAndThreadCounts) {
  const auto scenario = scenes::LoadScenario("two_spheres");
  auto run = [&](int threads) {
    WorldConfig c = CoarseConfig();
    c.fluid.thread_count = threads;
    c.fluid.min_particles_for_threads = 0;  // 434 particles: on the workers all the same
    World w(c, scenario, 1);
    robot::Joints q = w.joints();
    q[0] += 0.3;
    q[3] -= 0.004;
    w.SetJointTargets(robot::ProjectToLimits(w.nominal_model(), q));
    std::vector<Eigen::Matrix4d> poses;  // the phantom's, under the fluid's loads
    for (int i = 0; i < 60; ++i) {
      w.Step();
      poses.push_back(w.X_W_phantom().matrix());
    }
    return std::make_tuple(w.fluid_state().x, w.joints(), poses);
  };
  const auto a = run(2), b = run(2), c1 = run(1);
  EXPECT_EQ(std::get<0>(a), std::get<0>(b));
  EXPECT_EQ(std::get<0>(a), std::get<0>(c1));
  EXPECT_EQ(std::get<1>(a), std::get<1>(c1));
  EXPECT_EQ(std::get<2>(a), std::get<2>(b));
  EXPECT_EQ(std::get<2>(a), std::get<2>(c1));
}

}  // namespace
}  // namespace ctcr::engine
