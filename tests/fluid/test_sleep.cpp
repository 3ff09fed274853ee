// Sleep (FluidParams::sleep_speed_m_per_s): a still pool with nothing in reach is held
// still, wakes before a capsule, a sink, a moving body or new particles reach it, and
// then stays awake.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "fluid/boundary.h"
#include "tests/fluid/fluid_test_util.h"

namespace ctcr::fluid {
namespace {

constexpr double kDt = 0.004;          // s, the engine's world step
constexpr double kSleepSpeed = 0.02;   // m/s, above a settled pool's jitter (3-9 mm/s, README)
constexpr int kMaxStepsToSleep = 125;  // 0.5 s: a relaxed box pool settles within 0.25 s

FluidParams SleepyParams() {
  FluidParams p = BloodParams();
  p.sleep_speed_m_per_s = kSleepSpeed;
  return p;
}

// A 6 mm box holding a 2 mm deep pool (576 particles), relaxed from its lattice.
testing::BoxScene MakePool(const FluidParams& p) {
  auto sc = testing::MakeBoxScene(p, Eigen::Vector3d(6e-3, 6e-3, 6e-3),
                                  Eigen::Vector3d(6e-3, 6e-3, 2e-3));
  RelaxSeededState(*sc.model, sc.state);
  return sc;
}

// Steps with `in` until the pool sleeps; the step count, or -1 if it never did.
int StepUntilAsleep(testing::BoxScene& sc, const StepInputs& in) {
  for (int k = 0; k < kMaxStepsToSleep; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    EXPECT_EQ(r.status, FluidStatus::kOk) << r.message;
    if (sc.state.asleep) return k + 1;
  }
  return -1;
}

StepInputs WorldStep() {
  StepInputs in;
  in.dt_s = kDt;
  return in;
}

double TopZ(const FluidState& s) { return *std::max_element(s.z.begin(), s.z.end()); }

TEST(Sleep, APoolOnTheWallBarrierSleepsToo) {
  // The barrier (FluidParams::wall_barrier) is elastic where the projection it replaces
  // is not: at 0.05 this pool bounced on it above the sleep speed for the whole 0.5 s.
  FluidParams p = SleepyParams();
  p.wall_barrier = 0.03;
  auto sc = MakePool(p);
  EXPECT_GT(StepUntilAsleep(sc, WorldStep()), 0) << "the pool never slept in " << kMaxStepsToSleep << " steps";
}

TEST(Sleep, AStillPoolSleepsAndThenOnlyItsTimeAdvances) {
  auto sc = MakePool(SleepyParams());
  StepInputs in = WorldStep();
  const int steps = StepUntilAsleep(sc, in);
  ASSERT_GT(steps, 0) << "the pool never slept in " << kMaxStepsToSleep << " steps";
  // It slept no sooner than sleep_after_s of quiet steps.
  EXPECT_GE(steps * kDt, sc.model->params().sleep_after_s - 1e-9);
  for (int64_t i = 0; i < sc.state.size(); ++i) ASSERT_EQ(sc.state.velocity(i).norm(), 0.0) << i;
  const FluidState held = sc.state;
  const std::vector<BodyLoad> loads = sc.state.asleep_loads;
  ASSERT_EQ(loads.size(), 1u);
  for (int k = 0; k < 25; ++k) {
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_TRUE(r.asleep) << "step " << k;
    EXPECT_EQ(r.substeps, 0);
    EXPECT_EQ(r.particle_substeps, 0);
    EXPECT_EQ(r.particles, held.size());
    ASSERT_EQ(r.body_loads.size(), 1u);
    EXPECT_EQ(r.body_loads[0].force_W, loads[0].force_W);  // the loads it slept with
  }
  EXPECT_EQ(sc.state.x, held.x);  // bit for bit
  EXPECT_EQ(sc.state.y, held.y);
  EXPECT_EQ(sc.state.z, held.z);
  EXPECT_NEAR(sc.state.time_s, held.time_s + 25 * kDt, 1e-12);
  EXPECT_EQ(sc.state.step_count, held.step_count + 25);
  EXPECT_EQ(sc.state.substep_count, held.substep_count);
}

TEST(Sleep, OffByDefault) {
  auto sc = MakePool(BloodParams());
  StepInputs in = WorldStep();
  EXPECT_EQ(StepUntilAsleep(sc, in), -1);
}

// A capsule comes down on the pool at 20 mm/s: the pool sleeps while the capsule is far
// beyond reach, and is awake in every step in which the capsule lies within a support
// radius of a particle.
TEST(Sleep, ACapsuleComingDownWakesThePoolBeforeItTouches) {
  auto sc = MakePool(SleepyParams());
  const double h = sc.model->support_radius_m();
  Capsule c;
  c.radius_m = 0.4e-3;
  c.v_W = Eigen::Vector3d(0.0, 0.0, -0.02);
  const double top = TopZ(sc.state);
  auto place = [&](double bottom) {  // the capsule's lowest surface point at `bottom`
    c.a_W = Eigen::Vector3d(3e-3, 3e-3, bottom + c.radius_m);
    c.b_W = c.a_W + Eigen::Vector3d(0.0, 0.0, 5e-3);
  };
  StepInputs in = WorldStep();
  place(top + 4e-3);
  in.capsules = {c};
  ASSERT_GT(StepUntilAsleep(sc, in), 0);
  bool woke = false;
  for (double bottom = top + 4e-3; bottom > top - 1e-3; bottom += c.v_W.z() * kDt) {
    place(bottom);
    in.capsules = {c};
    const StepResult r = Step(*sc.model, sc.state, in);
    ASSERT_EQ(r.status, FluidStatus::kOk) << r.message;
    double nearest = std::numeric_limits<double>::infinity();
    for (int64_t i = 0; i < sc.state.size(); ++i)
      nearest = std::min(nearest, CapsuleDistance(c, sc.state.position(i)));
    if (nearest < h) {
      EXPECT_FALSE(r.asleep) << "a particle " << nearest << " m from the capsule";
    }
    // Far beyond the two support radii (and a step's travel) it wakes at: still asleep.
    if (!woke && bottom - top > 2.0 * h + 0.1e-3 + std::abs(c.v_W.z()) * kDt) {
      EXPECT_TRUE(r.asleep) << "woke with the capsule " << bottom - top << " m above the pool";
    }
    woke = woke || !r.asleep;
    if (woke) {
      EXPECT_GT(r.substeps, 0);
    }
  }
  EXPECT_TRUE(woke);
}

TEST(Sleep, ASinkWhoseDrawReachesThePoolWakesIt) {
  auto sc = MakePool(SleepyParams());
  StepInputs in = WorldStep();
  ASSERT_GT(StepUntilAsleep(sc, in), 0);
  Sink sink;
  sink.position_W = Eigen::Vector3d(3e-3, 3e-3, TopZ(sc.state) + 10e-3);  // far above
  in.sinks = {sink};
  EXPECT_TRUE(Step(*sc.model, sc.state, in).asleep);
  in.sinks[0].position_W.z() = TopZ(sc.state) + 1e-3;  // its draw reaches the pool
  const StepResult r = Step(*sc.model, sc.state, in);
  EXPECT_FALSE(r.asleep);
  EXPECT_GT(r.removed_this_step, 0);
  EXPECT_FALSE(sc.state.asleep);
}

// Once woken, a pool stays awake however still it is: a stirred pool's slow remnants
// are not told apart from a settled pool's noise by their speed (README).
TEST(Sleep, AMovedBodyWakesItForGood) {
  auto sc = MakePool(SleepyParams());
  StepInputs in = WorldStep();
  ASSERT_GT(StepUntilAsleep(sc, in), 0);
  BoundaryPose moved;
  moved.X_W_body.translation() = Eigen::Vector3d(1e-6, 0.0, 0.0);
  in.bodies = {moved};  // moved once, then at rest there
  const StepResult r = Step(*sc.model, sc.state, in);
  EXPECT_FALSE(r.asleep);
  EXPECT_GT(r.substeps, 0);
  EXPECT_EQ(StepUntilAsleep(sc, in), -1);
}

TEST(Sleep, NewParticlesWakeIt) {
  auto sc = MakePool(SleepyParams());
  StepInputs in = WorldStep();
  ASSERT_GT(StepUntilAsleep(sc, in), 0);
  ExchangeParticles(sc.state, {}, {Eigen::Vector3d(3e-3, 3e-3, TopZ(sc.state) + 0.5e-3)});
  EXPECT_FALSE(sc.state.asleep);
  EXPECT_FALSE(Step(*sc.model, sc.state, in).asleep);
}

}  // namespace
}  // namespace ctcr::fluid
