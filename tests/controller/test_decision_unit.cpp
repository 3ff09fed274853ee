// Every transition of the decision unit, driven by scripted observations.
#include "controller/decision_unit.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ctcr::controller {
namespace {

// Directions are unit vectors built from doubles; 1e-12 is round-off only.
constexpr double kDirTol = 1e-12;

Observation AtHome() {
  Observation o;
  o.frame_status = FrameStatus::kFresh;
  o.at_home = true;
  o.p_B_tip = Eigen::Vector3d(0.0125, 0.0, 0.097);
  o.down_B = Eigen::Vector3d::UnitX();
  return o;
}

Observation WithLiquid(Observation o, Eigen::Vector3d p_B_target) {
  o.liquid_found = true;
  o.target_has_depth = true;
  o.p_B_target = p_B_target;
  return o;
}

/// At home, the liquid at the target InState's memories hold.
Observation LiquidSeenFromHome() { return WithLiquid(AtHome(), Eigen::Vector3d(0.016, 0.0, 0.095)); }

/// Tip in the liquid with `around` liquid pixels and the given ring visibility.
Observation InLiquid(bool green, bool yellow, int around = 200) {
  Observation o = LiquidSeenFromHome();
  o.at_home = false;
  o.p_B_tip = Eigen::Vector3d(0.0162, 0.0, 0.095);
  o.green_visible = green;
  o.yellow_visible = yellow;
  o.liquid_px_around_tip = around;
  o.local_surface_found = true;
  o.p_B_local_surface = Eigen::Vector3d(0.016, 0.0, 0.095);
  return o;
}

DecisionMemory InState(ControlState s) {
  DecisionMemory m;
  m.state = s;
  if (s == ControlState::kSuctionLiquid || s == ControlState::kMoveToLiquid) {
    m.have_target = true;
    m.p_B_target = Eigen::Vector3d(0.016, 0.0, 0.095);
  }
  return m;
}

TEST(DecisionUnit, StateNamesRoundTrip) {
  for (ControlState s : {ControlState::kHoming, ControlState::kMoveToLiquid,
                         ControlState::kSuctionLiquid, ControlState::kFinishSuction}) {
    ASSERT_TRUE(ControlStateFromString(ToString(s)).has_value());
    EXPECT_EQ(*ControlStateFromString(ToString(s)), s);
  }
  EXPECT_FALSE(ControlStateFromString("Homing").has_value());
  EXPECT_STREQ(ToString(ControlState::kMoveToLiquid), "move_to_liquid");
}

TEST(DecisionUnit, HomingGoesHomeUntilThere) {
  DecisionConfig c;
  DecisionMemory m;
  Observation o = AtHome();
  o.at_home = false;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kHoming);
  EXPECT_EQ(out.command.kind, CommandKind::kGoHome);
  // Repeating go-home is one action, not many.
  Decide(c, o, m);
  EXPECT_EQ(m.actions, 1);
}

TEST(DecisionUnit, HomingToMoveToLiquidWhenLiquidSeen) {
  DecisionConfig c;
  DecisionMemory m;
  const Eigen::Vector3d p_B_target(0.016, 0.0, 0.085);
  const DecisionOutput out = Decide(c, WithLiquid(AtHome(), p_B_target), m);
  EXPECT_EQ(out.state, ControlState::kMoveToLiquid);
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_NEAR(out.command.step_m, c.move_step_mm * 1e-3, 1e-15);
  // Toward the approach point hover_height above the target.
  const Eigen::Vector3d approach = p_B_target - Eigen::Vector3d::UnitX() * c.hover_height_mm * 1e-3;
  const Eigen::Vector3d expect = (approach - AtHome().p_B_tip).normalized();
  EXPECT_NEAR((out.command.direction_B - expect).norm(), 0.0, kDirTol);
}

TEST(DecisionUnit, LiquidWithDepthHoleAtHomeHolds) {
  DecisionConfig c;
  DecisionMemory m;
  Observation o = WithLiquid(AtHome(), Eigen::Vector3d::Zero());
  o.target_has_depth = false;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kHoming);
  EXPECT_EQ(out.command.kind, CommandKind::kHold);
  EXPECT_EQ(m.confirm_count, 0) << "a depthless liquid region is still liquid";
}

TEST(DecisionUnit, FinishOnlyAfterConfirmFramesAtHome) {
  DecisionConfig c;
  c.confirm_frames = 4;
  DecisionMemory m;
  for (int i = 0; i < c.confirm_frames - 1; ++i) {
    EXPECT_EQ(Decide(c, AtHome(), m).state, ControlState::kHoming) << i;
    // Missing and stale frames do not count toward the confirmation.
    Observation missing = AtHome();
    missing.frame_status = FrameStatus::kMissing;
    EXPECT_EQ(Decide(c, missing, m).state, ControlState::kHoming);
    missing.frame_status = FrameStatus::kStale;
    EXPECT_EQ(Decide(c, missing, m).state, ControlState::kHoming);
  }
  const DecisionOutput out = Decide(c, AtHome(), m);
  EXPECT_EQ(out.state, ControlState::kFinishSuction);
  EXPECT_EQ(out.command.kind, CommandKind::kHold);
  // Final: liquid appearing later changes nothing.
  EXPECT_EQ(Decide(c, WithLiquid(AtHome(), {0.016, 0, 0.09}), m).state,
            ControlState::kFinishSuction);
}

TEST(DecisionUnit, ImplausibleFrameResetsConfirmation) {
  DecisionConfig c;
  c.confirm_frames = 3;
  DecisionMemory m;
  Decide(c, AtHome(), m);
  Decide(c, AtHome(), m);
  Observation bad = AtHome();
  bad.frame_status = FrameStatus::kImplausible;
  Decide(c, bad, m);
  EXPECT_EQ(Decide(c, AtHome(), m).state, ControlState::kHoming);
  EXPECT_EQ(Decide(c, AtHome(), m).state, ControlState::kHoming);
  EXPECT_EQ(Decide(c, AtHome(), m).state, ControlState::kFinishSuction);
}

TEST(DecisionUnit, LiquidAtHomeResetsConfirmation) {
  DecisionConfig c;
  c.confirm_frames = 2;
  DecisionMemory m;
  Decide(c, AtHome(), m);
  EXPECT_EQ(Decide(c, WithLiquid(AtHome(), {0.016, 0, 0.09}), m).state,
            ControlState::kMoveToLiquid);
  EXPECT_EQ(m.confirm_count, 0);
}

TEST(DecisionUnit, MoveToLiquidArrivesAndStartsSuction) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  Observation o = WithLiquid(AtHome(), m.p_B_target);
  o.at_home = false;
  // Tip at the approach point (within tolerance).
  o.p_B_tip = m.p_B_target - o.down_B * c.hover_height_mm * 1e-3 +
              Eigen::Vector3d(0, 0, 0.5 * c.arrive_tolerance_mm * 1e-3);
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kSuctionLiquid);
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_NEAR((out.command.direction_B - o.down_B).norm(), 0.0, kDirTol);
  EXPECT_NEAR(out.command.step_m, c.suction_down_step_mm * 1e-3, 1e-15);
}

TEST(DecisionUnit, MoveToLiquidStepIsClippedToRemainingDistance) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  Observation o = WithLiquid(AtHome(), m.p_B_target);
  const Eigen::Vector3d approach = m.p_B_target - o.down_B * c.hover_height_mm * 1e-3;
  const double left_m = 1.5 * c.arrive_tolerance_mm * 1e-3;  // above tolerance, below a step
  o.p_B_tip = approach + Eigen::Vector3d(0, left_m, 0);
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kMoveToLiquid);
  EXPECT_NEAR(out.command.step_m, left_m, 1e-15);
}

TEST(DecisionUnit, MoveToLiquidReplansWhenLiquidMoves) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d moved =
      m.p_B_target + Eigen::Vector3d(0, 0, 2.0 * c.replan_distance_mm * 1e-3);
  Observation o = WithLiquid(AtHome(), moved);
  o.at_home = false;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(m.replans, 1);
  EXPECT_NE(out.reason.find("re-planned"), std::string::npos) << out.reason;
  EXPECT_EQ(m.p_B_target, moved);
  // A displacement below the threshold is not a re-plan.
  Observation o2 = WithLiquid(AtHome(), moved + Eigen::Vector3d(0, 0, 0.5 * c.replan_distance_mm * 1e-3));
  Decide(c, o2, m);
  EXPECT_EQ(m.replans, 1);
}

TEST(DecisionUnit, MoveToLiquidKeepsTargetThroughDepthHole) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d kept = m.p_B_target;
  Observation o = WithLiquid(AtHome(), Eigen::Vector3d(1, 1, 1));
  o.target_has_depth = false;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kMoveToLiquid);
  EXPECT_EQ(m.p_B_target, kept);
  EXPECT_EQ(out.command.kind, CommandKind::kStep);
}

TEST(DecisionUnit, MoveToLiquidHomesWhenLiquidGone) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  Observation o = AtHome();
  o.at_home = false;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kHoming);
  EXPECT_EQ(out.command.kind, CommandKind::kGoHome);
  EXPECT_EQ(m.homing_count, 1);
}

// two_spheres-p2-s2 (0.5 mm reference of 2026-12-18): as the tube neared one
// remnant it hid it, the other became the target, and so on for 18 s. A target
// behind the tube stays the target, also when no other liquid is in view.
TEST(DecisionUnit, MoveToLiquidKeepsATargetTheTubeHides) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d kept = m.p_B_target;
  const Eigen::Vector3d other = kept + Eigen::Vector3d(0, 0.014, 0);
  Observation o = WithLiquid(AtHome(), other);  // the other remnant is all that is seen
  o.at_home = false;
  o.p_B_tip = kept + Eigen::Vector3d(-0.004, 0.002, 0);
  o.target_hidden = true;
  DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kMoveToLiquid);
  EXPECT_EQ(m.p_B_target, kept);
  EXPECT_EQ(m.replans, 0);
  EXPECT_NE(out.reason.find("hidden"), std::string::npos) << out.reason;
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  // The step heads for the hidden target's approach point, not the other remnant.
  const Eigen::Vector3d approach = kept - o.down_B * (c.hover_height_mm * 1e-3);
  EXPECT_NEAR(out.command.direction_B.dot((approach - o.p_B_tip).normalized()), 1.0, kDirTol);
  // Nothing in view at all: still the hidden target, not homing.
  Observation none = o;
  none.liquid_found = false;
  none.target_has_depth = false;
  EXPECT_EQ(Decide(c, none, m).state, ControlState::kMoveToLiquid);
  EXPECT_EQ(m.homing_count, 0);
  // Seen again elsewhere and not hidden: the re-plan rule applies as before.
  o.target_hidden = false;
  Decide(c, o, m);
  EXPECT_EQ(m.replans, 1);
  EXPECT_EQ(m.p_B_target, other);
}

// The tube that hid its target as it arrived also hides the liquid around its tip: the
// visit goes down to the surface where the target was seen before it counts as done
// (two_spheres-p2-s2: each remnant visited twice, one step below the approach point).
TEST(DecisionUnit, AVisitToAHiddenTargetGoesDownToItsSurfaceFirst) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d target = m.p_B_target;
  Observation o = AtHome();
  o.at_home = false;
  o.target_hidden = true;
  o.p_B_tip = target - o.down_B * (c.hover_height_mm * 1e-3);  // at the approach point
  ASSERT_EQ(Decide(c, o, m).state, ControlState::kSuctionLiquid);
  // No liquid around the tip, 3 mm above the target's surface: down, not done.
  Observation s = o;
  s.green_visible = true;
  s.liquid_px_around_tip = 0;
  for (double above_mm : {2.5, 1e-4}) {  // whole steps, also a hair above the surface
    s.p_B_tip = target - s.down_B * (above_mm * 1e-3);
    const DecisionOutput out = Decide(c, s, m);
    ASSERT_EQ(out.state, ControlState::kSuctionLiquid) << out.reason;
    ASSERT_EQ(out.command.kind, CommandKind::kStep);
    EXPECT_NEAR(out.command.direction_B.dot(s.down_B), 1.0, kDirTol);
    EXPECT_DOUBLE_EQ(out.command.step_m, c.suction_down_step_mm * 1e-3);
  }
  // At the surface and still none: the visit failed, as before.
  s.p_B_tip = target;
  const DecisionOutput done = Decide(c, s, m);
  EXPECT_EQ(done.state, ControlState::kHoming);
  EXPECT_EQ(m.failed_visits_B.size(), 1u);
  // A tip that does not move down: the steps end after what the hover height takes.
  DecisionMemory stuck = InState(ControlState::kMoveToLiquid);
  ASSERT_EQ(Decide(c, o, stuck).state, ControlState::kSuctionLiquid);
  s.p_B_tip = target - s.down_B * 2.5e-3;
  const int steps = static_cast<int>(std::ceil(c.hover_height_mm / c.suction_down_step_mm)) + 1;
  for (int k = 0; k < steps; ++k) ASSERT_EQ(Decide(c, s, stuck).state, ControlState::kSuctionLiquid);
  EXPECT_EQ(Decide(c, s, stuck).state, ControlState::kHoming);
  // A target in view on arrival: an empty window ends the visit at once.
  DecisionMemory v = InState(ControlState::kMoveToLiquid);
  Observation seen = WithLiquid(o, target);
  seen.target_hidden = false;
  ASSERT_EQ(Decide(c, seen, v).state, ControlState::kSuctionLiquid);
  s.p_B_tip = target - s.down_B * 2.5e-3;
  EXPECT_EQ(Decide(c, s, v).state, ControlState::kHoming);
}

TEST(DecisionUnit, MoveToLiquidGivesUpUnreachableTarget) {
  DecisionConfig c;
  c.max_move_steps = 3;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  Observation o = WithLiquid(AtHome(), m.p_B_target);
  o.at_home = false;
  o.p_B_tip = m.p_B_target + Eigen::Vector3d(0, 0.01, 0);  // never gets closer
  for (int i = 0; i < c.max_move_steps; ++i)
    EXPECT_EQ(Decide(c, o, m).state, ControlState::kMoveToLiquid);
  EXPECT_EQ(Decide(c, o, m).state, ControlState::kHoming);
}

// Two remnants 10 mm apart that take turns as the target, each hidden by the tube
// as it nears (terrain_flat-p0-s1 with no-slip walls chased them for 70 s): the
// re-plans do not restart the step budget, so the visit fails and is noted.
TEST(DecisionUnit, MoveToLiquidGivesUpATargetThatKeepsJumping) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d a = m.p_B_target, b = a + Eigen::Vector3d(0, 0.01, 0);
  int steps = 0;
  DecisionOutput out;
  do {
    Observation o = WithLiquid(AtHome(), steps % 2 == 0 ? b : a);
    o.at_home = false;
    o.p_B_tip = a + Eigen::Vector3d(0, 0.005, 0);  // between them, never arriving
    out = Decide(c, o, m);
    ++steps;
  } while (out.state == ControlState::kMoveToLiquid && steps < 10 * c.max_move_steps);
  EXPECT_EQ(out.state, ControlState::kHoming) << out.reason;
  EXPECT_EQ(steps, c.max_move_steps + 1);
  EXPECT_EQ(m.replans, c.max_move_steps + 1);
  EXPECT_EQ(m.failed_visits_B.size(), 1u);
}

/// Liquid at p_B_target seen from home (the episode's first distance); returns the
/// observation, with the tip still at home, for the steps that follow.
Observation MoveFromHome(const DecisionConfig& c, DecisionMemory& m, const Eigen::Vector3d& p_B_target) {
  Observation o = WithLiquid(AtHome(), p_B_target);
  EXPECT_EQ(Decide(c, o, m).state, ControlState::kMoveToLiquid);
  o.at_home = false;
  return o;
}

TEST(DecisionUnit, MoveToLiquidGivesUpATipThatComesNoCloser) {
  DecisionConfig c;
  DecisionMemory m;
  Observation o = MoveFromHome(c, m, Eigen::Vector3d(0.016, 0.0, 0.085));
  DecisionOutput out;
  // The tip jitters by less than an eighth of a step (IK cannot get closer).
  const Eigen::Vector3d p_B_stuck = o.p_B_tip;
  int steps = 0;
  do {
    o.p_B_tip = p_B_stuck + Eigen::Vector3d(0.0, (steps % 2 ? 0.2 : -0.2) * 1e-3, 0.0);
    out = Decide(c, o, m);
    ++steps;
  } while (out.state == ControlState::kMoveToLiquid && steps < c.max_move_steps);
  EXPECT_EQ(out.state, ControlState::kHoming) << out.reason;
  EXPECT_EQ(steps, c.max_stuck_move_steps + 1);
  EXPECT_NE(out.reason.find("unreachable"), std::string::npos) << out.reason;
  EXPECT_EQ(m.failed_visits_B.size(), 1u);
}

TEST(DecisionUnit, MoveToLiquidKeepsASlowButSteadyApproach) {
  DecisionConfig c;
  DecisionMemory m;
  const Eigen::Vector3d p_B_target(0.016, 0.0, 0.085);
  Observation o = MoveFromHome(c, m, p_B_target);
  // 0.15 of a step closer each step, from nearer than home (the first distance):
  // progress for 30 steps, more than max_stuck_move_steps.
  const Eigen::Vector3d p_B_approach = p_B_target - o.down_B * (c.hover_height_mm * 1e-3);
  const Eigen::Vector3d p_B_start = p_B_approach + Eigen::Vector3d(0.0, 0.0, 0.011);
  ASSERT_LT((p_B_start - p_B_approach).norm(), (AtHome().p_B_tip - p_B_approach).norm());
  constexpr int kSteps = 30;
  ASSERT_GT(kSteps, c.max_stuck_move_steps);
  for (int steps = 0; steps < kSteps; ++steps) {
    o.p_B_tip = p_B_start - Eigen::Vector3d(0.0, 0.0, 0.15 * c.move_step_mm * 1e-3 * steps);
    ASSERT_GT((o.p_B_tip - p_B_approach).norm(), c.arrive_tolerance_mm * 1e-3);
    const DecisionOutput out = Decide(c, o, m);
    ASSERT_EQ(out.state, ControlState::kMoveToLiquid) << steps << ": " << out.reason;
  }
  EXPECT_TRUE(m.failed_visits_B.empty());
}

TEST(DecisionUnit, SuctionGreenVisibleMovesDown) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(true, true);
  o.p_B_tip = o.p_B_local_surface - o.down_B * 1e-3;  // above the surface
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kSuctionLiquid);
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_NEAR((out.command.direction_B - o.down_B).norm(), 0.0, kDirTol);
  EXPECT_NEAR(out.command.step_m, c.suction_down_step_mm * 1e-3, 1e-15);
}

TEST(DecisionUnit, SuctionHoldThatRemovesNothingGivesTheRegionUp) {
  DecisionConfig c;
  c.max_stalled_hold_frames = 5;
  c.stall_lifts = 2;  // not for a hold that drained its pool: no lift below
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  // Shrinking liquid keeps the hold going however long it takes.
  for (int px = 200; px > 100; px -= 5) {
    const DecisionOutput out = Decide(c, InLiquid(false, true, px), m);
    ASSERT_EQ(out.state, ControlState::kSuctionLiquid) << out.reason;
    ASSERT_EQ(out.command.kind, CommandKind::kHold);
  }
  // Then it stops shrinking: after max_stalled_hold_frames the region is done.
  int frames = 0;
  DecisionOutput out;
  do {
    out = Decide(c, InLiquid(false, true, 100), m);
    ++frames;
  } while (out.state == ControlState::kSuctionLiquid && frames < 100);
  EXPECT_EQ(out.state, ControlState::kHoming);
  // The first frame at 100 px still shrank (from 105); then N frames without change.
  EXPECT_EQ(frames, c.max_stalled_hold_frames + 1);
  EXPECT_NE(out.reason.find("suction stalled"), std::string::npos) << out.reason;
}

// A tip buried in the floor (only the yellow ring shows; the liquid around it
// flickers by 3% but does not drain) holds, stalls, and is lifted stall_lift_mm; with the green ring seen again it holds there rather than
// going back down; after stall_lifts lifts the visit counts as stalled.
TEST(DecisionUnit, StalledHoldLiftsAndGoesNoDeeperBeforeGivingUp) {
  DecisionConfig c;
  c.max_stalled_hold_frames = 3;
  c.stall_lifts = 2;
  c.stall_lift_mm = 0.5;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(false, true, 100);
  const Eigen::Vector3d p_B_start = o.p_B_tip;
  auto down_of = [&](const Eigen::Vector3d& p) { return o.down_B.dot(p - p_B_start); };
  int lifts = 0;
  DecisionOutput out;
  for (int frame = 0; frame < 200; ++frame) {
    o.liquid_px_around_tip = frame % 7 == 0 ? 100 : 97;  // a sealed mouth's flicker, not draining
    out = Decide(c, o, m);
    if (out.command.kind == CommandKind::kStep) {
      const double along_down = out.command.direction_B.dot(o.down_B) * out.command.step_m;
      if (out.state == ControlState::kSuctionLiquid) {
        ASSERT_LT(along_down, 0.0) << "a capped visit never descends: " << out.reason;
        EXPECT_NEAR(along_down, -c.stall_lift_mm * 1e-3, 1e-15);
        EXPECT_NE(out.reason.find("lift " + std::to_string(++lifts) + " of 2"), std::string::npos)
            << out.reason;
      }
      o.p_B_tip += out.command.direction_B * out.command.step_m;
      o.green_visible = true;  // lifted out of the floor, the ring shows again
    }
    if (out.state == ControlState::kHoming) break;
    if (out.command.kind == CommandKind::kHold && lifts > 0) {
      EXPECT_NE(out.reason.find("the depth a stalled hold left"), std::string::npos)
          << out.reason;
    }
  }
  EXPECT_EQ(lifts, c.stall_lifts);
  ASSERT_EQ(out.state, ControlState::kHoming);
  EXPECT_NE(out.reason.find("suction stalled"), std::string::npos) << out.reason;
  EXPECT_EQ(m.failed_visits_B.size(), 1u) << "the lifts do not make the visit a success";
  EXPECT_LT(down_of(o.p_B_tip), 0.0) << "the homing lift went up too";

  // The next visit starts without a cap: the green ring sends the tip down again.
  m.have_target = true;
  m.p_B_target = o.p_B_target;
  m.state = ControlState::kMoveToLiquid;
  Observation above = o;
  above.p_B_tip = o.p_B_target - o.down_B * (c.hover_height_mm * 1e-3);
  out = Decide(c, above, m);
  ASSERT_EQ(out.state, ControlState::kSuctionLiquid) << out.reason;
  above.p_B_tip += out.command.direction_B * out.command.step_m;
  out = Decide(c, above, m);
  ASSERT_EQ(out.command.kind, CommandKind::kStep) << out.reason;
  EXPECT_GT(out.command.direction_B.dot(o.down_B), 0.0) << out.reason;
}

// Lifts go on while they help: a sealed hold is lifted; the hold after that lift
// drains (100 -> 60 px) and stalls, so it is lifted again; the next hold drains
// nothing, and with the visit's pool drained that is its end: home, 2 lifts of 5.
TEST(DecisionUnit, StallLiftsGoOnWhileTheyHelp) {
  DecisionConfig c;
  c.max_stalled_hold_frames = 3;
  c.stall_lifts = 5;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(false, true, 100);
  int lifts = 0, frames_since_lift = 0;
  DecisionOutput out;
  for (int frame = 0; frame < 200; ++frame, ++frames_since_lift) {
    o.liquid_px_around_tip =
        lifts == 0 ? 100 : lifts == 1 ? std::max(60, 100 - 5 * frames_since_lift) : 60;
    out = Decide(c, o, m);
    if (out.state == ControlState::kHoming) break;
    if (out.command.kind == CommandKind::kStep) {
      ASSERT_LT(out.command.direction_B.dot(o.down_B), 0.0) << out.reason;
      ++lifts;
      frames_since_lift = 0;
      o.p_B_tip += out.command.direction_B * out.command.step_m;
    }
  }
  EXPECT_EQ(lifts, 2);
  ASSERT_EQ(out.state, ControlState::kHoming);
  EXPECT_NE(out.reason.find("suction stalled"), std::string::npos) << out.reason;
}

// Liquid seen from home that max_visits_without_progress visits in a row leave no
// smaller (by min_progress_fraction of the first view) ends the suction; a visit
// that shrinks it starts the count again. MayFinish says so before the finishing frame.
TEST(DecisionUnit, VisitsThatLeaveTheLiquidSeenFromHomeNoSmallerFinish) {
  DecisionConfig c;
  c.max_visits_without_progress = 3;
  c.min_progress_fraction = 0.05;
  Observation home = LiquidSeenFromHome();
  // px seen at home before each visit, progress being 5% of the first view (50 px):
  // 980 is none; 900 and 400 are; 375, 360 and 355 are not (over 5% of the fewest
  // for the first, but less than 50 px below 400), and the third ends it.
  const std::vector<int> px = {1000, 980, 900, 400, 375, 360, 355};
  DecisionMemory m = InState(ControlState::kHoming);
  for (std::size_t i = 0; i < px.size(); ++i) {
    home.liquid_px = px[i];
    m.state = ControlState::kHoming;  // the previous visit ended
    const bool may_finish = MayFinish(c, m);
    const DecisionOutput out = Decide(c, home, m);
    if (i + 1 < px.size()) {
      ASSERT_EQ(out.state, ControlState::kMoveToLiquid) << i << ": " << out.reason;
    } else {
      ASSERT_EQ(out.state, ControlState::kFinishSuction) << out.reason;
      EXPECT_TRUE(may_finish) << "MayFinish said no before the finishing frame";
      EXPECT_NE(out.reason.find("3 visits in a row left the liquid seen from home at 355 px "
                                "(fewest 400)"),
                std::string::npos)
          << out.reason;
    }
  }
  // Off (0), the same visits go on for ever.
  c.max_visits_without_progress = 0;
  DecisionMemory off = InState(ControlState::kHoming);
  home.liquid_px = 1000;
  for (int visit = 0; visit < 50; ++visit) {
    off.state = ControlState::kHoming;
    EXPECT_FALSE(MayFinish(c, off));
    ASSERT_EQ(Decide(c, home, off).state, ControlState::kMoveToLiquid) << visit;
  }
}

// The first view from home comes before any visit: it is what the visits are judged
// against, not a visit that made no progress. With a view that never shrinks, the
// suction ends after max_visits_without_progress visits, not one fewer; with 1, after
// the first visit (and MayFinish says so only then).
TEST(DecisionUnit, TheFirstViewFromHomeIsNoVisitWithoutProgress) {
  const Observation home = LiquidSeenFromHome();
  for (int k : {1, 3}) {
    DecisionConfig c;
    c.max_visits_without_progress = k;
    DecisionMemory m = InState(ControlState::kHoming);
    for (int visits = 0; visits < k; ++visits) {
      m.state = ControlState::kHoming;
      EXPECT_FALSE(MayFinish(c, m)) << k << ": after " << visits << " visits";
      ASSERT_EQ(Decide(c, home, m).state, ControlState::kMoveToLiquid)
          << k << ": after " << visits << " visits";
    }
    m.state = ControlState::kHoming;
    EXPECT_TRUE(MayFinish(c, m)) << k;
    const DecisionOutput out = Decide(c, home, m);
    ASSERT_EQ(out.state, ControlState::kFinishSuction) << k << ": " << out.reason;
    EXPECT_EQ(out.reason.rfind(std::to_string(k) + " visits in a row", 0), 0u) << out.reason;
  }
}

// Liquid seen from home whose depth stays a hole cannot be located: after
// max_depthless_home_frames such fresh frames in a row the suction ends (it held for
// ever before); a frame with depth, or one without liquid, starts the count again.
TEST(DecisionUnit, LiquidWhoseDepthStaysAHoleAtHomeEndsTheSuction) {
  DecisionConfig c;
  c.max_depthless_home_frames = 3;
  Observation depthless = LiquidSeenFromHome();
  depthless.target_has_depth = false;
  DecisionMemory m = InState(ControlState::kHoming);
  for (int i = 0; i + 1 < c.max_depthless_home_frames; ++i) {
    EXPECT_FALSE(MayFinish(c, m)) << i;
    const DecisionOutput out = Decide(c, depthless, m);
    ASSERT_EQ(out.state, ControlState::kHoming) << i << ": " << out.reason;
    EXPECT_EQ(out.command.kind, CommandKind::kHold);
  }
  // A frame without liquid breaks the run; so does one with depth (it starts a visit).
  DecisionMemory broken = m;
  ASSERT_EQ(Decide(c, AtHome(), broken).state, ControlState::kHoming);
  ASSERT_EQ(Decide(c, depthless, broken).state, ControlState::kHoming) << "count started again";
  DecisionMemory visit = m;
  ASSERT_EQ(Decide(c, LiquidSeenFromHome(), visit).state,
            ControlState::kMoveToLiquid);
  EXPECT_EQ(visit.depthless_streak, 0);
  EXPECT_TRUE(MayFinish(c, m));
  const DecisionOutput out = Decide(c, depthless, m);
  ASSERT_EQ(out.state, ControlState::kFinishSuction) << out.reason;
  EXPECT_NE(out.reason.find("depth a hole in 3 fresh frames in a row"), std::string::npos)
      << out.reason;
}

DecisionConfig GiveUpConfig() {
  DecisionConfig c;
  c.max_stalled_hold_frames = 3;
  c.max_failed_visits = 2;
  return c;
}

/// Starts a new Suction visit at p_B_target.
void Revisit(DecisionMemory& m, const Eigen::Vector3d& p_B_target) {
  m.state = ControlState::kSuctionLiquid;
  m.have_target = true;
  m.p_B_target = p_B_target;
}

/// Runs one stalled Suction visit at the memory's target until it homes.
DecisionOutput StallUntilHoming(const DecisionConfig& c, DecisionMemory& m) {
  DecisionOutput out;
  for (int frames = 0; frames < 1000; ++frames) {
    out = Decide(c, InLiquid(false, true, 100), m);
    if (out.state != ControlState::kSuctionLiquid) break;
  }
  return out;
}

TEST(DecisionUnit, RepeatedlyFailedPlaceIsGivenUpAndFinishes) {
  const DecisionConfig c = GiveUpConfig();
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  const Eigen::Vector3d p_B_place = m.p_B_target;
  // First failed visit: counted, not yet given up.
  DecisionOutput out = StallUntilHoming(c, m);
  ASSERT_EQ(out.state, ControlState::kHoming);
  EXPECT_EQ(m.failed_visits_B.size(), 1u);
  EXPECT_TRUE(m.given_up_B.empty());
  // Back to the same place (within the radius): the second failure gives it up.
  Revisit(m, p_B_place + Eigen::Vector3d(0.0, 0.5 * c.give_up_radius_mm * 1e-3, 0.0));
  out = StallUntilHoming(c, m);
  ASSERT_EQ(out.state, ControlState::kHoming);
  ASSERT_EQ(m.given_up_B.size(), 1u);
  EXPECT_NE(out.reason.find("given up after 2 failed visits"), std::string::npos) << out.reason;
  // At home the vision skips the place (controller), so only excluded liquid is
  // left: Finish Suction after the confirm frames, and the reason says why.
  Observation home = AtHome();
  home.excluded_regions = 1;
  for (int i = 0; i < c.confirm_frames; ++i) out = Decide(c, home, m);
  EXPECT_EQ(out.state, ControlState::kFinishSuction);
  EXPECT_NE(out.reason.find("given-up places"), std::string::npos) << out.reason;
}

TEST(DecisionUnit, LiquidLostOnTheWayTwiceGivesThePlaceUp) {
  // Terrain Curved / Flat: a few particles seen from home vanish from view on the
  // way (no robot pixel near them); home and back ran to the time cap (coarse Table II).
  const DecisionConfig c = GiveUpConfig();
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d p_B_place = m.p_B_target;
  Observation lost = InLiquid(false, false);
  lost.liquid_found = false;
  DecisionOutput out = Decide(c, lost, m);
  ASSERT_EQ(out.state, ControlState::kHoming);
  EXPECT_EQ(m.failed_visits_B.size(), 1u);
  EXPECT_TRUE(m.given_up_B.empty());
  // Seen again from home at the same place, lost again: given up.
  out = Decide(c, WithLiquid(AtHome(), p_B_place), m);
  ASSERT_EQ(out.state, ControlState::kMoveToLiquid);
  out = Decide(c, lost, m);
  ASSERT_EQ(out.state, ControlState::kHoming);
  ASSERT_EQ(m.given_up_B.size(), 1u);
  EXPECT_NE(out.reason.find("liquid no longer visible; place given up"), std::string::npos)
      << out.reason;
}

TEST(DecisionUnit, SuctionVisitThatNeverReachesLiquidFails) {
  // Coarse Terrain Flat with the wall film: a remnant seen from home that the
  // tube hides at the tip ("0 px around the tip: done") was visited every 7.7 s
  // from 80 s to the 150 s cap, removing nothing.
  const DecisionConfig c = GiveUpConfig();
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  const Eigen::Vector3d p_B_place = m.p_B_target;
  for (int visit = 1; visit <= 2; ++visit) {
    Observation above = InLiquid(false, false, 0);
    above.p_B_target = p_B_place;
    above.p_B_tip = p_B_place - above.down_B * (c.hover_height_mm * 1e-3);
    DecisionOutput out = Decide(c, above, m);  // arrives: Suction
    ASSERT_EQ(out.state, ControlState::kSuctionLiquid) << out.reason;
    out = Decide(c, InLiquid(false, true, 0), m);  // nothing around the tip
    ASSERT_EQ(out.state, ControlState::kHoming);
    EXPECT_NE(out.reason.find("never reached liquid"), std::string::npos) << out.reason;
    EXPECT_EQ(m.failed_visits_B.size(), size_t(visit));
    m.state = ControlState::kMoveToLiquid;  // seen again from home
    m.have_target = true;
    m.p_B_target = p_B_place;
  }
  EXPECT_EQ(m.given_up_B.size(), 1u);
  // A visit that had liquid around the tip and cleared it is no failure.
  DecisionMemory ok = InState(ControlState::kMoveToLiquid);
  Observation above = InLiquid(false, false, 0);
  above.p_B_tip = ok.p_B_target - above.down_B * (c.hover_height_mm * 1e-3);
  ASSERT_EQ(Decide(c, above, ok).state, ControlState::kSuctionLiquid);
  ASSERT_EQ(Decide(c, InLiquid(false, true, 200), ok).state, ControlState::kSuctionLiquid);
  const DecisionOutput done = Decide(c, InLiquid(false, true, 0), ok);
  EXPECT_EQ(done.state, ControlState::kHoming);
  EXPECT_EQ(done.reason.find("never reached"), std::string::npos) << done.reason;
  EXPECT_TRUE(ok.failed_visits_B.empty());
}

TEST(DecisionUnit, FailedVisitsAtDifferentPlacesAreNotGivenUp) {
  const DecisionConfig c = GiveUpConfig();
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  const Eigen::Vector3d p_B_first = m.p_B_target;
  StallUntilHoming(c, m);
  Revisit(m, p_B_first + Eigen::Vector3d(0.0, 2.0 * c.give_up_radius_mm * 1e-3, 0.0));
  StallUntilHoming(c, m);
  EXPECT_EQ(m.failed_visits_B.size(), 2u);
  EXPECT_TRUE(m.given_up_B.empty());
}

// The loop of issue 39: a tip in the floor went down (green ring seen) and up (no
// ring: too deep) every 0.1 s for 130 s, nothing removed. No hold lasts, so the
// hold-stall rule never fires; the visit's command cycles end it.
TEST(DecisionUnit, ADownUpCycleThatRemovesNothingFailsTheVisit) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  DecisionOutput out;
  int ups = 0;
  for (int frame = 0; frame < 100; ++frame) {
    out = Decide(c, InLiquid(frame % 2 == 0, false), m);  // down, up, down, up ...
    if (out.state != ControlState::kSuctionLiquid) break;
    ASSERT_EQ(out.command.kind, CommandKind::kStep) << out.reason;
    if (out.command.direction_B.dot(InLiquid(false, false).down_B) < 0.0) ++ups;
  }
  // The frame after the max_suction_cycles-th step up ends the visit: lift, Homing.
  EXPECT_EQ(ups, c.max_suction_cycles);
  EXPECT_EQ(out.state, ControlState::kHoming);
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_LT(out.command.direction_B.dot(InLiquid(false, false).down_B), 0.0);
  EXPECT_NE(out.reason.find("down/up command cycles"), std::string::npos) << out.reason;
  EXPECT_EQ(m.unproductive_visits, 1);
  ASSERT_EQ(m.failed_visits_B.size(), 1u);  // a failed visit at its target
  EXPECT_TRUE(m.given_up_B.empty());
}

// The same pattern while the liquid around the tip keeps draining is a visit at work.
TEST(DecisionUnit, ADownUpCycleThatDrainsTheLiquidGoesOn) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  int around = 400;
  for (int frame = 0; frame < 60; ++frame) {
    if (frame % 2 == 0) around -= c.min_suction_progress_px;  // one new low a cycle
    const DecisionOutput out = Decide(c, InLiquid(frame % 2 == 0, false, around), m);
    ASSERT_EQ(out.state, ControlState::kSuctionLiquid) << "frame " << frame << ": " << out.reason;
  }
  EXPECT_EQ(m.unproductive_visits, 0);
}

// Any pattern of commands: here steps down, waits for their motions and holds,
// none of which lets a hold stall, with nothing removed. The window ends it.
TEST(DecisionUnit, AVisitThatRemovesNothingFailsWhateverItCommands) {
  DecisionConfig c;
  c.max_suction_cycles = 0;  // the window alone
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  auto frame_of = [](int frame) {
    Observation o = InLiquid(frame % 4 == 0, true);
    o.liquid_px = 5000;
    o.motion_done = frame % 4 != 1 && frame % 4 != 2;
    return o;
  };
  DecisionOutput out;
  int frames = 0;
  do {
    out = Decide(c, frame_of(frames), m);
    ++frames;
  } while (out.state == ControlState::kSuctionLiquid &&
           frames < 10 * c.max_unproductive_suction_frames);
  // The first fresh frame sets the visit's lows; each one after it without a new low counts.
  EXPECT_EQ(frames, c.max_unproductive_suction_frames + 1);
  EXPECT_EQ(out.state, ControlState::kHoming);
  EXPECT_NE(out.reason.find("reached no new low in 240 fresh frames"), std::string::npos)
      << out.reason;
  EXPECT_EQ(m.unproductive_visits, 1);
  EXPECT_EQ(m.wait_streak, 0);  // the next Homing waits afresh
  // Missing frames are no frames of the visit: they neither count nor end it.
  DecisionMemory m2 = InState(ControlState::kSuctionLiquid);
  Decide(c, frame_of(0), m2);
  Observation missing = frame_of(0);
  missing.frame_status = FrameStatus::kMissing;
  Decide(c, missing, m2);
  EXPECT_EQ(m2.visit_unproductive_frames, 0);
}

// A pool wider than the window drains with the window full: the liquid in view
// shrinking is progress too (Terrain Curved at 1 mm: 318 such frames).
TEST(DecisionUnit, LiquidShrinkingInViewIsAVisitsProgress) {
  DecisionConfig c;
  c.max_suction_cycles = 0;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  const int first_px = 10000;
  const int frames = 3 * c.max_unproductive_suction_frames;
  for (int frame = 0; frame < frames; ++frame) {
    Observation o = InLiquid(frame % 2 == 0, true);  // down, hold, down, hold ...
    // One new low of more than min_suction_progress_fraction every 100 frames.
    o.liquid_px = first_px - (frame / 100) * static_cast<int>(
                                 1.5 * c.min_suction_progress_fraction * first_px);
    const DecisionOutput out = Decide(c, o, m);
    ASSERT_EQ(out.state, ControlState::kSuctionLiquid) << "frame " << frame << ": " << out.reason;
  }
}

TEST(DecisionUnit, TwoVisitsThatRemoveNothingGiveThePlaceUp) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  for (int visit = 0; visit < 2; ++visit) {
    m.state = ControlState::kSuctionLiquid;
    m.have_target = true;
    m.p_B_target = Eigen::Vector3d(0.016, 0.0, 0.095);
    DecisionOutput out;
    for (int frame = 0; frame < 100 && m.state == ControlState::kSuctionLiquid; ++frame)
      out = Decide(c, InLiquid(frame % 2 == 0, false), m);
    ASSERT_EQ(out.state, ControlState::kHoming);
    if (visit == 1) {
      EXPECT_NE(out.reason.find("place given up"), std::string::npos) << out.reason;
    }
  }
  EXPECT_EQ(m.unproductive_visits, 2);
  EXPECT_EQ(m.given_up_B.size(), 1u);
}

TEST(DecisionUnit, TheVisitWatchCanBeTurnedOff) {
  DecisionConfig c;
  c.max_unproductive_suction_frames = 0;
  c.max_suction_cycles = 0;
  c.max_lost_marker_frames = 1000;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  for (int frame = 0; frame < 1000; ++frame)
    ASSERT_EQ(Decide(c, InLiquid(frame % 2 == 0, false), m).state, ControlState::kSuctionLiquid);
  EXPECT_EQ(m.unproductive_visits, 0);
}

// A depth hole at the tip (issue 39's faults) is said in the decision: the depth limit
// then counts from the target's surface.
TEST(DecisionUnit, SuctionSaysWhenTheDepthAtTheTipIsMissing) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(true, true);
  EXPECT_EQ(Decide(c, o, m).reason.find("depth missing"), std::string::npos);
  o.local_surface_found = false;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_NE(out.reason.find("depth missing at the tip: depth from the target's surface"),
            std::string::npos)
      << out.reason;
  o.green_visible = false;
  EXPECT_NE(Decide(c, o, m).reason.find("depth missing at the tip"), std::string::npos);
}

TEST(DecisionUnit, SuctionOnlyYellowHoldsAndSucks) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  const DecisionOutput out = Decide(c, InLiquid(false, true), m);
  EXPECT_EQ(out.state, ControlState::kSuctionLiquid);
  EXPECT_EQ(out.command.kind, CommandKind::kHold);
}

TEST(DecisionUnit, SuctionNoYellowMovesUpThenHomesWhenLost) {
  DecisionConfig c;
  c.max_lost_marker_frames = 2;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  for (int i = 0; i < c.max_lost_marker_frames; ++i) {
    const DecisionOutput out = Decide(c, InLiquid(false, false), m);
    EXPECT_EQ(out.state, ControlState::kSuctionLiquid);
    ASSERT_EQ(out.command.kind, CommandKind::kStep);
    EXPECT_NEAR((out.command.direction_B + InLiquid(false, false).down_B).norm(), 0.0, kDirTol);
    EXPECT_NEAR(out.command.step_m, c.suction_up_step_mm * 1e-3, 1e-15);
  }
  const DecisionOutput out = Decide(c, InLiquid(false, false), m);
  EXPECT_EQ(out.state, ControlState::kHoming);
  // Leaving the liquid first: a lift against "down".
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_LT(out.command.direction_B.dot(InLiquid(false, false).down_B), 0.0);
}

TEST(DecisionUnit, RingSeenAgainResetsLostCount) {
  DecisionConfig c;
  c.max_lost_marker_frames = 1;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Decide(c, InLiquid(false, false), m);
  Decide(c, InLiquid(false, true), m);
  EXPECT_EQ(Decide(c, InLiquid(false, false), m).state, ControlState::kSuctionLiquid);
}

TEST(DecisionUnit, SuctionDepthLimitHolds) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(true, true);
  o.p_B_tip = o.p_B_local_surface + o.down_B * (c.max_depth_below_surface_mm + 0.1) * 1e-3;
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.command.kind, CommandKind::kHold);
  EXPECT_NE(out.reason.find("limit"), std::string::npos) << out.reason;
}

TEST(DecisionUnit, LocalRegionDoneGoesHomeLiftingFirst) {
  DecisionConfig c;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(false, true, c.min_liquid_px_around_tip - 1);
  DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kHoming);
  ASSERT_EQ(out.command.kind, CommandKind::kStep);
  EXPECT_NEAR((out.command.direction_B + o.down_B).norm(), 0.0, kDirTol);
  EXPECT_NEAR(out.command.step_m, c.homing_lift_mm * 1e-3, 1e-15);
  EXPECT_EQ(m.homing_count, 1);
  // Next decision: the joint move home.
  o.liquid_px_around_tip = 0;
  out = Decide(c, o, m);
  EXPECT_EQ(out.command.kind, CommandKind::kGoHome);
}

TEST(DecisionUnit, LocalRegionDoneGoesStraightOnWithoutRehoming) {
  DecisionConfig c;
  c.rehome_between_regions = false;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(false, true, 0);
  o.p_B_target = Eigen::Vector3d(0.016, 0.0, 0.080);  // another region
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kMoveToLiquid);
  EXPECT_EQ(m.p_B_target, o.p_B_target);
  EXPECT_EQ(m.homing_count, 0);
}

// Going straight on to the next region (no homing between), the hold streak of the
// last region does not carry over: the new region's holds are not stalled at once.
TEST(DecisionUnit, AVisitWithoutHomingCountsItsStalledHoldsAfresh) {
  DecisionConfig c;
  c.rehome_between_regions = false;
  c.max_stalled_hold_frames = 3;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  const Observation hold = InLiquid(false, true, 50);  // yellow only: at depth, holding
  for (int i = 0; i < c.max_stalled_hold_frames; ++i)
    ASSERT_EQ(Decide(c, hold, m).command.kind, CommandKind::kHold) << i;
  Observation done = InLiquid(false, true, 0);
  const Eigen::Vector3d p_B_next(0.016, 0.004, 0.095);
  done.p_B_target = p_B_next;
  ASSERT_EQ(Decide(c, done, m).state, ControlState::kMoveToLiquid);
  Observation arrive = WithLiquid(AtHome(), p_B_next);
  arrive.at_home = false;
  arrive.p_B_tip = p_B_next - arrive.down_B * (c.hover_height_mm * 1e-3);
  ASSERT_EQ(Decide(c, arrive, m).state, ControlState::kSuctionLiquid);
  Observation next = InLiquid(false, true, 50);
  next.p_B_target = p_B_next;
  for (int i = 0; i < c.max_stalled_hold_frames; ++i) {
    const DecisionOutput out = Decide(c, next, m);
    ASSERT_EQ(out.command.kind, CommandKind::kHold) << i << ": " << out.reason;
  }
  const DecisionOutput out = Decide(c, next, m);
  EXPECT_EQ(out.state, ControlState::kHoming);
  EXPECT_NE(out.reason.find("suction stalled"), std::string::npos) << out.reason;
}

TEST(DecisionUnit, WaitsForMotionThenActsAnyway) {
  DecisionConfig c;
  c.max_wait_frames = 2;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(false, false);
  o.motion_done = false;
  for (int i = 0; i < c.max_wait_frames; ++i) {
    const DecisionOutput out = Decide(c, o, m);
    EXPECT_EQ(out.command.kind, CommandKind::kHold);
  }
  EXPECT_EQ(Decide(c, o, m).command.kind, CommandKind::kStep);
  EXPECT_EQ(m.motion_timeouts, 1);
}

// A tip the phantom holds (its stages stall) times out motion after motion in Suction
// Liquid: after max_suction_timeouts in a row the visit fails and the tube goes home.
TEST(DecisionUnit, RepeatedTimeoutsInSuctionEndTheVisit) {
  DecisionConfig c;
  c.max_wait_frames = 2;
  c.max_suction_timeouts = 2;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation o = InLiquid(false, false);
  o.motion_done = false;
  DecisionOutput out;
  for (int timeout = 1; timeout <= c.max_suction_timeouts; ++timeout) {
    for (int i = 0; i < c.max_wait_frames; ++i) ASSERT_EQ(Decide(c, o, m).command.kind, CommandKind::kHold);
    out = Decide(c, o, m);
    if (timeout < c.max_suction_timeouts) {
      EXPECT_EQ(out.state, ControlState::kSuctionLiquid) << out.reason;
    }
  }
  EXPECT_EQ(out.state, ControlState::kHoming);
  EXPECT_NE(out.reason.find("timed out in Suction Liquid"), std::string::npos) << out.reason;
  EXPECT_EQ(m.motion_timeouts, c.max_suction_timeouts);
  // A motion that completes in between starts the count again.
  DecisionMemory m2 = InState(ControlState::kSuctionLiquid);
  for (int i = 0; i <= c.max_wait_frames; ++i) Decide(c, o, m2);
  Observation done = o;
  done.motion_done = true;
  Decide(c, done, m2);
  for (int i = 0; i <= c.max_wait_frames; ++i) out = Decide(c, o, m2);
  EXPECT_EQ(m2.suction_timeouts, 1);
}

// Short waits and three homing timeouts, and a frame away from home whose motion has
// not finished (liquid in view: no other rule may end Homing meanwhile).
DecisionConfig ShortHomingWaits() {
  DecisionConfig c;
  c.max_wait_frames = 2;
  c.max_homing_timeouts = 3;
  return c;
}
Observation StillOnTheWayHome() {
  Observation o = LiquidSeenFromHome();
  o.at_home = false;
  o.motion_done = false;
  return o;
}

// A plant that never gets home: each go-home motion times out after max_wait_frames, and
// the max_homing_timeouts-th ends the suction with its reason, MayFinish saying so first.
TEST(DecisionUnit, AHomeNeverReachedFinishesAfterItsMotionTimeouts) {
  const DecisionConfig c = ShortHomingWaits();
  DecisionMemory m = InState(ControlState::kHoming);
  const Observation o = StillOnTheWayHome();
  const int frames = (c.max_wait_frames + 1) * c.max_homing_timeouts;
  for (int i = 1; i < frames; ++i) {
    const DecisionOutput out = Decide(c, o, m);
    ASSERT_EQ(out.state, ControlState::kHoming) << i << ": " << out.reason;
  }
  EXPECT_EQ(m.homing_timeouts, c.max_homing_timeouts - 1);
  EXPECT_TRUE(MayFinish(c, m));
  const DecisionOutput out = Decide(c, o, m);
  EXPECT_EQ(out.state, ControlState::kFinishSuction);
  EXPECT_EQ(out.command.kind, CommandKind::kHold);
  EXPECT_NE(out.reason.find("home not reached"), std::string::npos) << out.reason;
  EXPECT_EQ(m.motion_timeouts, c.max_homing_timeouts);
}

// Timeouts short of the limit, then home: the suction goes on, and the next Homing
// counts afresh.
TEST(DecisionUnit, AHomeReachedLateGoesOnAndTheNextHomingCountsAfresh) {
  const DecisionConfig c = ShortHomingWaits();
  DecisionMemory m = InState(ControlState::kHoming);
  const Observation away = StillOnTheWayHome();
  for (int i = 0; i < (c.max_wait_frames + 1) * (c.max_homing_timeouts - 1); ++i)
    ASSERT_EQ(Decide(c, away, m).state, ControlState::kHoming) << i;
  EXPECT_EQ(m.homing_timeouts, c.max_homing_timeouts - 1);
  const Observation home = LiquidSeenFromHome();
  EXPECT_EQ(Decide(c, home, m).state, ControlState::kMoveToLiquid);
  // A region done sends it home again: a fresh count.
  DecisionMemory next = InState(ControlState::kSuctionLiquid);
  next.homing_timeouts = c.max_homing_timeouts - 1;
  next.visit_reached_liquid = true;
  ASSERT_EQ(Decide(c, InLiquid(true, true, 0), next).state, ControlState::kHoming);
  EXPECT_EQ(next.homing_timeouts, 0);
  EXPECT_FALSE(MayFinish(c, next));
}

TEST(DecisionUnit, MissingFramesHoldThenHomeAwayFromHome) {
  DecisionConfig c;
  c.max_missing_frames = 3;
  for (ControlState s : {ControlState::kMoveToLiquid, ControlState::kSuctionLiquid}) {
    DecisionMemory m = InState(s);
    Observation o = InLiquid(true, true);
    o.frame_status = FrameStatus::kMissing;
    for (int i = 0; i < c.max_missing_frames; ++i) {
      const DecisionOutput out = Decide(c, o, m);
      EXPECT_EQ(out.state, s);
      EXPECT_EQ(out.command.kind, CommandKind::kHold);
    }
    const DecisionOutput out = Decide(c, o, m);
    EXPECT_EQ(out.state, ControlState::kHoming) << ToString(s);
    EXPECT_NE(out.command.kind, CommandKind::kHold);
  }
}

TEST(DecisionUnit, BadFramesHoldThenHome) {
  DecisionConfig c;
  c.max_bad_frames = 2;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  Observation o = InLiquid(true, true);
  o.frame_status = FrameStatus::kInvalid;
  EXPECT_EQ(Decide(c, o, m).command.kind, CommandKind::kHold);
  o.frame_status = FrameStatus::kImplausible;
  EXPECT_EQ(Decide(c, o, m).command.kind, CommandKind::kHold);
  EXPECT_EQ(Decide(c, o, m).state, ControlState::kHoming);
}

TEST(DecisionUnit, FreshFrameResetsMissingStreak) {
  DecisionConfig c;
  c.max_missing_frames = 1;
  DecisionMemory m = InState(ControlState::kSuctionLiquid);
  Observation missing = InLiquid(false, true);
  missing.frame_status = FrameStatus::kMissing;
  Decide(c, missing, m);
  Decide(c, InLiquid(false, true), m);
  EXPECT_EQ(Decide(c, missing, m).state, ControlState::kSuctionLiquid);
}

TEST(DecisionUnit, HomingWithoutFramesStillGoesHome) {
  DecisionConfig c;
  DecisionMemory m;
  Observation o = AtHome();
  o.at_home = false;
  o.frame_status = FrameStatus::kMissing;
  EXPECT_EQ(Decide(c, o, m).command.kind, CommandKind::kGoHome);
  o.at_home = true;
  EXPECT_EQ(Decide(c, o, m).command.kind, CommandKind::kHold);
}

TEST(DecisionUnit, CommandFailuresSendHome) {
  DecisionConfig c;
  c.max_command_failures = 2;
  DecisionMemory m = InState(ControlState::kMoveToLiquid);
  NoteCommandFailure(c, m);
  NoteCommandFailure(c, m);
  EXPECT_EQ(m.state, ControlState::kMoveToLiquid);
  NoteCommandSuccess(m);
  NoteCommandFailure(c, m);
  NoteCommandFailure(c, m);
  EXPECT_EQ(m.state, ControlState::kMoveToLiquid);
  const std::string why = NoteCommandFailure(c, m);
  EXPECT_EQ(m.state, ControlState::kHoming);
  EXPECT_NE(why.find("homing"), std::string::npos) << why;
}

TEST(DecisionUnit, DeterministicForSameInput) {
  DecisionConfig c;
  DecisionMemory a = InState(ControlState::kSuctionLiquid), b = a;
  const Observation o = InLiquid(true, false);
  const DecisionOutput x = Decide(c, o, a), y = Decide(c, o, b);
  EXPECT_EQ(x.state, y.state);
  EXPECT_EQ(x.command.direction_B, y.command.direction_B);
  EXPECT_EQ(x.command.step_m, y.command.step_m);
  EXPECT_EQ(x.reason, y.reason);
}

TEST(DecisionUnit, MayFinishHoldsBeforeEveryFinishingDecision) {
  // MayFinish lets the trial loop step the world on while a frame is decided; a
  // decision that finished where it said no would end the trial late. Every observation
  // below, from every memory where MayFinish is false, must leave the state unfinished.
  const DecisionConfig c;
  std::vector<Observation> observations;
  for (bool at_home : {false, true})
    for (bool liquid : {false, true})
      for (bool depth : {false, true})
        for (bool green : {false, true})
          for (bool yellow : {false, true})
            for (int around : {0, 5, 200}) {
              Observation o = InLiquid(green, yellow, around);
              o.at_home = at_home;
              o.liquid_found = liquid;
              o.target_has_depth = depth;
              o.local_surface_found = depth;
              observations.push_back(o);
            }
  for (FrameStatus f : {FrameStatus::kMissing, FrameStatus::kStale, FrameStatus::kInvalid,
                        FrameStatus::kImplausible}) {
    Observation o = AtHome();
    o.frame_status = f;
    observations.push_back(o);
  }
  Observation moving = AtHome();
  moving.motion_done = false;
  observations.push_back(moving);
  observations.push_back(AtHome());  // the one that finishes from the last confirming count

  std::vector<DecisionMemory> memories;
  for (ControlState s : {ControlState::kMoveToLiquid, ControlState::kSuctionLiquid})
    for (int streak : {0, c.confirm_frames - 1, 1000}) {  // fresh, and past every limit
      DecisionMemory m = InState(s);
      m.confirm_count = m.missing_streak = m.bad_streak = m.lost_marker_streak =
          m.wait_streak = m.stalled_hold_streak = m.move_steps = streak;
      memories.push_back(m);
    }
  for (int count = 0; count + 1 < c.confirm_frames; ++count) {
    DecisionMemory m = InState(ControlState::kHoming);
    m.confirm_count = count;
    memories.push_back(m);
  }
  DecisionMemory depthless = InState(ControlState::kHoming);  // two frames short of the limit
  depthless.depthless_streak = c.max_depthless_home_frames - 2;
  memories.push_back(depthless);
  DecisionMemory unreached = InState(ControlState::kHoming);  // two timeouts short, one due
  unreached.homing_timeouts = c.max_homing_timeouts - 2;
  unreached.wait_streak = c.max_wait_frames;
  memories.push_back(unreached);
  int checked = 0;
  for (const DecisionMemory& m0 : memories) {
    ASSERT_FALSE(MayFinish(c, m0)) << ToString(m0.state) << " " << m0.confirm_count;
    for (const Observation& o : observations) {
      DecisionMemory m = m0;
      EXPECT_NE(Decide(c, o, m).state, ControlState::kFinishSuction)
          << ToString(m0.state) << " " << m0.confirm_count;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // The last confirming frame at home does finish, and MayFinish says so.
  DecisionMemory home = InState(ControlState::kHoming);
  home.confirm_count = c.confirm_frames - 1;
  EXPECT_TRUE(MayFinish(c, home));
  EXPECT_EQ(Decide(c, AtHome(), home).state, ControlState::kFinishSuction);
  EXPECT_TRUE(MayFinish(c, home));  // and stays finished
}

}  // namespace
}  // namespace ctcr::controller
