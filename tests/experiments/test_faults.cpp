// The fault injector of `trial: faults:`: off it is the identity, on it is seeded and
// deterministic, and each fault does what its key says, at the rate asked.
#include "experiments/faults.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tools/config/config.h"

namespace ctcr::experiments {
namespace {

constexpr int kSize = 64;            // px, a small frame
constexpr double kPeriod = 1.0 / 30;  // s, the default camera rate
constexpr int kTicks = 3000;         // 100 s of frames
// Binomial counts over kTicks: 5 standard deviations (a false failure ~1 in 10^6).
double CountTolerance(double p) { return 5.0 * std::sqrt(kTicks * p * (1.0 - p)); }

controller::Frame MakeFrame(int tick) {
  controller::Frame f;
  f.width = f.height = kSize;
  f.rgb.assign(3 * kSize * kSize, 100);
  f.depth_m.assign(kSize * kSize, 0.1f);
  f.stamp_s = tick * kPeriod;
  return f;
}

robot::Joints Q(int tick) { return robot::Joints::Constant(0.001 * tick); }

TEST(Faults, NoneByDefaultAndOffIsTheIdentity) {
  const FaultConfig off;
  EXPECT_FALSE(off.Any());
  // The plan key reads into the same struct, every fault off.
  EXPECT_FALSE(config::LoadYamlString<FaultConfig>("max_late_periods: 2\n").Any());
  FaultInjector inj(off, 1);
  for (int t = 0; t < 100; ++t) {
    const FaultDelivery d = inj.Tick(MakeFrame(t), Eigen::Vector2d(30, 30), Q(t));
    ASSERT_TRUE(d.frame.has_value());
    EXPECT_EQ(d.frame->stamp_s, MakeFrame(t).stamp_s);
    EXPECT_EQ(d.frame->rgb, MakeFrame(t).rgb);
    EXPECT_EQ(d.frame->depth_m, MakeFrame(t).depth_m);
    EXPECT_EQ(d.q_measured, Q(t));
  }
  const FaultCounts& c = inj.counts();
  EXPECT_EQ(c.dropped_frames + c.late_frames + c.depth_hole_frames + c.tip_hole_frames +
                c.noisy_frames + c.frozen_joint_frames,
            0);
}

FaultConfig Everything() {
  FaultConfig c;
  c.drop_fraction = 0.1;
  c.late_fraction = 0.1;
  c.depth_hole_fraction = 0.05;
  c.tip_hole_radius_px = 5;
  c.burst_start_s = 10;
  c.burst_duration_s = 1;
  c.freeze_start_s = 20;
  c.freeze_duration_s = 0.5;
  return c;
}

TEST(Faults, TheSameSeedGivesTheSameFaults) {
  FaultInjector a(Everything(), 7), b(Everything(), 7), other(Everything(), 8);
  int differ = 0;
  for (int t = 0; t < 600; ++t) {
    const FaultDelivery da = a.Tick(MakeFrame(t), Eigen::Vector2d(30, 30), Q(t));
    const FaultDelivery db = b.Tick(MakeFrame(t), Eigen::Vector2d(30, 30), Q(t));
    const FaultDelivery dc = other.Tick(MakeFrame(t), Eigen::Vector2d(30, 30), Q(t));
    ASSERT_EQ(da.frame.has_value(), db.frame.has_value()) << t;
    if (da.frame) {
      EXPECT_EQ(da.frame->stamp_s, db.frame->stamp_s);
      EXPECT_EQ(da.frame->depth_m, db.frame->depth_m);
      EXPECT_EQ(da.frame->rgb, db.frame->rgb);
    }
    differ += da.frame.has_value() != dc.frame.has_value() ||
              (da.frame && dc.frame && da.frame->depth_m != dc.frame->depth_m);
  }
  EXPECT_EQ(a.counts().dropped_frames, b.counts().dropped_frames);
  EXPECT_GT(differ, 0) << "another seed, other faults";
}

TEST(Faults, DroppedFramesAtTheirRate) {
  FaultConfig c;
  c.drop_fraction = 0.1;
  FaultInjector inj(c, 3);
  int delivered = 0;
  for (int t = 0; t < kTicks; ++t) delivered += inj.Tick(MakeFrame(t), {}, Q(t)).frame.has_value();
  EXPECT_EQ(delivered + inj.counts().dropped_frames, kTicks);
  EXPECT_NEAR(inj.counts().dropped_frames, 0.1 * kTicks, CountTolerance(0.1));
}

// A late tick hands over a frame 1 to max_late_periods periods old: the controller
// decides on old pixels, or sees a stale stamp where it had that frame already.
TEST(Faults, LateFramesAreOneToThreePeriodsOld) {
  FaultConfig c;
  c.late_fraction = 0.1;
  FaultInjector inj(c, 4);
  int seen[4] = {0, 0, 0, 0};
  for (int t = 0; t < kTicks; ++t) {
    const FaultDelivery d = inj.Tick(MakeFrame(t), {}, Q(t));
    ASSERT_TRUE(d.frame.has_value());
    const int age = static_cast<int>(std::lround((MakeFrame(t).stamp_s - d.frame->stamp_s) / kPeriod));
    ASSERT_GE(age, 0);
    ASSERT_LE(age, c.max_late_periods);
    ++seen[age];
  }
  EXPECT_EQ(seen[1] + seen[2] + seen[3], inj.counts().late_frames);
  EXPECT_NEAR(inj.counts().late_frames, 0.1 * kTicks, CountTolerance(0.1));
  for (int age = 1; age <= 3; ++age) EXPECT_GT(seen[age], 0) << age;
}

TEST(Faults, DepthHolesAndTheHoleAtTheTip) {
  FaultConfig c;
  c.depth_hole_fraction = 0.05;
  c.tip_hole_radius_px = 6;
  FaultInjector inj(c, 5);
  const Eigen::Vector2d tip(20.3, 40.7);
  const FaultDelivery d = inj.Tick(MakeFrame(0), tip, Q(0));
  ASSERT_TRUE(d.frame.has_value());
  int holes_outside_disc = 0, outside = 0;
  for (int v = 0; v < kSize; ++v)
    for (int u = 0; u < kSize; ++u) {
      const bool hole = d.frame->depth_m[v * kSize + u] == 0.0f;
      if ((Eigen::Vector2d(u, v) - tip).norm() <= c.tip_hole_radius_px) {
        EXPECT_TRUE(hole) << u << "," << v;
      } else {
        ++outside;
        holes_outside_disc += hole;
      }
    }
  // 5% of the pixels drawn with replacement: 1 - exp(-0.05) of them are holes.
  const double expected = (1.0 - std::exp(-0.05)) * outside;
  EXPECT_NEAR(holes_outside_disc, expected, 5.0 * std::sqrt(expected));
  EXPECT_EQ(inj.counts().depth_hole_frames, 1);
  EXPECT_EQ(inj.counts().tip_hole_frames, 1);
  EXPECT_EQ(d.frame->rgb, MakeFrame(0).rgb);  // depth only
  // The tip out of view: no disc, no count.
  inj.Tick(MakeFrame(1), std::nullopt, Q(1));
  EXPECT_EQ(inj.counts().tip_hole_frames, 1);
}

TEST(Faults, TheNoiseBurstAndTheFrozenJointsKeepToTheirWindows) {
  FaultConfig c;
  c.burst_start_s = 1.0;
  c.burst_duration_s = 0.5;
  c.freeze_start_s = 2.0;
  c.freeze_duration_s = 0.5;
  FaultInjector inj(c, 6);
  int noisy = 0, frozen = 0;
  std::optional<robot::Joints> q_frozen;
  for (int t = 0; t < 120; ++t) {
    const controller::Frame f = MakeFrame(t);
    const FaultDelivery d = inj.Tick(f, {}, Q(t));
    ASSERT_TRUE(d.frame.has_value());
    const bool in_burst = f.stamp_s >= 1.0 && f.stamp_s < 1.5;
    if (in_burst) {
      ++noisy;
      EXPECT_NE(d.frame->rgb, f.rgb) << t;
      EXPECT_NE(d.frame->depth_m, f.depth_m) << t;
    } else {
      EXPECT_EQ(d.frame->rgb, f.rgb) << t;
    }
    const bool in_freeze = f.stamp_s >= 2.0 && f.stamp_s < 2.5;
    if (in_freeze) {
      ++frozen;
      if (!q_frozen) q_frozen = Q(t);
      EXPECT_EQ(d.q_measured, *q_frozen) << t;
    } else {
      EXPECT_EQ(d.q_measured, Q(t)) << t;
    }
  }
  EXPECT_EQ(inj.counts().noisy_frames, noisy);
  EXPECT_EQ(inj.counts().frozen_joint_frames, frozen);
  EXPECT_EQ(frozen, 15);  // 0.5 s at 30 Hz
}

}  // namespace
}  // namespace ctcr::experiments
