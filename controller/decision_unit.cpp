#include "controller/decision_unit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace ctcr::controller {

namespace {

// Progress toward the approach point, in move steps: sub-millimetre jitter of a
// tip that IK cannot bring closer is no progress.
constexpr double kMoveProgressSteps = 0.125;
constexpr double kNewTarget = std::numeric_limits<double>::infinity();  // DecisionMemory::move_best_m
// A hold that shrank the liquid around the tip by this fraction of what it began
// with drained a pool: its stall is the pool's end, not a sealed mouth (stall_lifts).
// Sealed holds in Terrain Flat with the film shrank by a few px, which a test for
// any shrinkage took for draining (86.6% left where lifts reach 98.7%).
constexpr double kDrainedHoldFraction = 0.2;

std::string Mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f mm", m * 1e3);
  return buf;
}

/// The tip's depth below the liquid surface, for the reason: the timeline shows
/// it beside the tube-phantom clearance, which tells a pool from a buried tip.
std::string DepthNote(double below_m) { return " (tip " + Mm(below_m) + " below the surface)"; }

DecisionOutput Hold(const DecisionMemory& m, std::string reason) {
  return {m.state, Command{}, std::move(reason)};
}

DecisionOutput Step(DecisionMemory& m, const Eigen::Vector3d& dir_B, double step_m,
                    std::string reason) {
  ++m.actions;
  m.home_commanded = false;
  return {m.state, Command{CommandKind::kStep, dir_B.normalized(), step_m}, std::move(reason)};
}

DecisionOutput GoHome(DecisionMemory& m, std::string reason) {
  // Repeating the same go-home target is not a new action.
  if (!m.home_commanded) ++m.actions;
  m.home_commanded = true;
  return {m.state, Command{CommandKind::kGoHome, Eigen::Vector3d::Zero(), 0.0}, std::move(reason)};
}

/// A new Move to Liquid episode: its step budgets start again.
void StartMove(DecisionMemory& m) {
  m.target_hidden = false;
  m.hidden_descent_steps = 0;
  m.move_steps = 0;
  m.move_best_m = kNewTarget;
  m.move_stuck_steps = 0;
}

/// A new Suction Liquid visit: its progress is measured afresh from its first fresh frame.
void StartVisitWatch(DecisionMemory& m) {
  m.visit_best_tip_px = -1;
  m.visit_best_liquid_px = -1;
  m.visit_first_liquid_px = -1;
  m.visit_unproductive_frames = 0;
  m.visit_cycles = 0;
  m.visit_last_step_sign = 0;
}

void ResetForHoming(DecisionMemory& m) {
  m.state = ControlState::kHoming;
  ++m.homing_count;
  m.confirm_count = 0;
  m.depthless_streak = 0;
  m.homing_timeouts = 0;
  m.suction_timeouts = 0;
  StartMove(m);
  m.lost_marker_streak = 0;
  m.have_target = false;
  m.stalled_hold_streak = 0;
  StartVisitWatch(m);
}

/// Enters Homing; the first command lifts the tip out of the liquid when asked.
DecisionOutput EnterHoming(const DecisionConfig& c, const Observation& o, DecisionMemory& m,
                           bool lift, const std::string& why) {
  ResetForHoming(m);
  if (lift && c.homing_lift_mm > 0.0)
    return Step(m, -o.down_B, c.homing_lift_mm * 1e-3, why + "; lifting " +
                                                            Mm(c.homing_lift_mm * 1e-3) +
                                                            " before going home");
  return GoHome(m, why + "; going home");
}

/// Records that the visit to the current target failed; returns a note for
/// the reason when the place is now given up.
std::string NoteFailedVisit(const DecisionConfig& c, DecisionMemory& m) {
  if (!m.have_target) return "";
  const double radius_m = c.give_up_radius_mm * 1e-3;
  int visits = 1;
  for (const Eigen::Vector3d& p : m.failed_visits_B)
    if ((p - m.p_B_target).norm() <= radius_m) ++visits;
  m.failed_visits_B.push_back(m.p_B_target);
  if (visits < c.max_failed_visits) return "";
  m.given_up_B.push_back(m.p_B_target);
  return "; place given up after " + std::to_string(visits) + " failed visits";
}

DecisionOutput MoveTowardTarget(const DecisionConfig& c, const Observation& o, DecisionMemory& m,
                                std::string prefix) {
  const Eigen::Vector3d p_B_approach = m.p_B_target - o.down_B * (c.hover_height_mm * 1e-3);
  const Eigen::Vector3d delta = p_B_approach - o.p_B_tip;
  const double dist = delta.norm();
  if (dist <= c.arrive_tolerance_mm * 1e-3) {
    m.state = ControlState::kSuctionLiquid;
    m.move_steps = 0;
    m.lost_marker_streak = 0;
    m.visit_reached_liquid = false;
    m.stall_lifts_done = 0;
    m.visit_drained = false;
    m.stalled_hold_streak = 0;  // a visit without homing first (rehome_between_regions off)
    StartVisitWatch(m);
    m.visit_last_step_sign = 1;  // the step below is the visit's first, down
    return Step(m, o.down_B, c.suction_down_step_mm * 1e-3,
                prefix + "above the liquid target (" + Mm(dist) + " off): descending");
  }
  if (++m.move_steps > c.max_move_steps)
    return EnterHoming(c, o, m, false,
                       "target not reached in " + std::to_string(c.max_move_steps) +
                           " steps (" + Mm(dist) + " left): unreachable" +
                           NoteFailedVisit(c, m));
  if (m.move_best_m == kNewTarget) {
    m.move_best_m = dist;
  } else if (dist < m.move_best_m - kMoveProgressSteps * c.move_step_mm * 1e-3) {
    m.move_best_m = dist;
    m.move_stuck_steps = 0;
  } else if (++m.move_stuck_steps > c.max_stuck_move_steps) {
    return EnterHoming(c, o, m, false,
                       "no closer than " + Mm(m.move_best_m) + " to the approach point in " +
                           std::to_string(c.max_stuck_move_steps) + " steps: unreachable" +
                           NoteFailedVisit(c, m));
  }
  return Step(m, delta, std::min(c.move_step_mm * 1e-3, dist),
              prefix + "moving to the liquid, " + Mm(dist) + " to the approach point");
}

// The confirm_count-th fresh frame at home without liquid in a row ends the suction.
bool ConfirmsFinish(const DecisionConfig& c, int confirm_count) {
  return confirm_count >= c.confirm_frames;
}

/// At home, before a visit: whether the visits since the liquid seen from home
/// last shrank have reached max_visits_without_progress.
bool VisitsMadeNoProgress(const DecisionConfig& c, const Observation& o, DecisionMemory& m) {
  if (m.home_first_liquid_px < 0) {  // the first view: no visit yet to judge
    m.home_first_liquid_px = m.home_best_liquid_px = o.liquid_px;
    return false;
  }
  if (o.liquid_px < m.home_best_liquid_px - c.min_progress_fraction * m.home_first_liquid_px) {
    m.home_best_liquid_px = o.liquid_px;
    m.visits_without_progress = 0;
    return false;
  }
  ++m.visits_without_progress;
  return c.max_visits_without_progress > 0 &&
         m.visits_without_progress >= c.max_visits_without_progress;
}

DecisionOutput Homing(const DecisionConfig& c, const Observation& o, DecisionMemory& m) {
  if (!o.at_home) return GoHome(m, "returning home");
  if (o.liquid_found && o.target_has_depth) {
    if (VisitsMadeNoProgress(c, o, m)) {
      m.state = ControlState::kFinishSuction;
      return Hold(m, std::to_string(m.visits_without_progress) +
                         " visits in a row left the liquid seen from home at " +
                         std::to_string(o.liquid_px) + " px (fewest " +
                         std::to_string(m.home_best_liquid_px) +
                         "): what is left cannot be sucked; suction finished");
    }
    m.state = ControlState::kMoveToLiquid;
    m.confirm_count = 0;
    m.depthless_streak = 0;
    StartMove(m);
    m.have_target = true;
    m.p_B_target = o.p_B_target;
    return MoveTowardTarget(c, o, m, "liquid seen from home; ");
  }
  if (o.liquid_found) {
    m.confirm_count = 0;
    if (++m.depthless_streak >= c.max_depthless_home_frames) {
      m.state = ControlState::kFinishSuction;
      return Hold(m, "liquid seen from home but its depth a hole in " +
                         std::to_string(m.depthless_streak) +
                         " fresh frames in a row: it cannot be located; suction finished");
    }
    return Hold(m, "liquid seen from home but its depth is a hole: waiting for depth (" +
                       std::to_string(m.depthless_streak) + "/" +
                       std::to_string(c.max_depthless_home_frames) + ")");
  }
  m.depthless_streak = 0;
  ++m.confirm_count;
  if (ConfirmsFinish(c, m.confirm_count)) {
    m.state = ControlState::kFinishSuction;
    const std::string left =
        o.excluded_regions > 0 ? " (only given-up places hold liquid: " +
                                     std::to_string(o.excluded_regions) + " regions)"
                               : "";
    return Hold(m, "no liquid in " + std::to_string(m.confirm_count) +
                       " fresh frames at home" + left + ": suction finished");
  }
  return Hold(m, "no liquid at home, confirming (" + std::to_string(m.confirm_count) + "/" +
                     std::to_string(c.confirm_frames) + ")");
}

DecisionOutput MoveToLiquid(const DecisionConfig& c, const Observation& o, DecisionMemory& m) {
  // The tube covering its own target as it nears is not the target gone: two
  // remnants otherwise took turns as the target, each hidden in its turn.
  m.target_hidden = o.target_hidden && m.have_target;
  if (m.target_hidden) return MoveTowardTarget(c, o, m, "target hidden by the tube, keeping it; ");
  // A failed visit too: a remnant seen from home that vanishes on the way with no
  // part of the robot near it would otherwise be chased home and back to the time cap.
  if (!o.liquid_found)
    return EnterHoming(c, o, m, false, "liquid no longer visible" + NoteFailedVisit(c, m));
  std::string prefix;
  if (o.target_has_depth) {
    if (m.have_target) {
      const double moved = (o.p_B_target - m.p_B_target).norm();
      // A re-plan keeps the step count: two remnants that take turns as the
      // target (each hidden by the tube as it nears) would reset it forever.
      if (moved > c.replan_distance_mm * 1e-3) {
        ++m.replans;
        m.move_best_m = kNewTarget;  // a new distance to measure; the step counts go on
        prefix = "re-planned (liquid moved " + Mm(moved) + "); ";
      }
    }
    m.have_target = true;
    m.p_B_target = o.p_B_target;
  } else if (m.have_target) {
    prefix = "target depth is a hole, keeping the previous target; ";
  } else {
    return Hold(m, "liquid target has no depth: waiting");
  }
  return MoveTowardTarget(c, o, m, prefix);
}

/// A hold while sucking; gives the region up when the liquid around the tip
/// has stopped shrinking for max_stalled_hold_frames.
DecisionOutput SuctionHold(const DecisionConfig& c, const Observation& o, DecisionMemory& m,
                           const std::string& why) {
  if (m.stalled_hold_streak == 0 || o.liquid_px_around_tip < m.hold_best_px) {
    if (m.stalled_hold_streak == 0) m.hold_start_px = o.liquid_px_around_tip;  // a new hold
    m.hold_best_px = o.liquid_px_around_tip;
    m.stalled_hold_streak = 1;
  } else if (++m.stalled_hold_streak > c.max_stalled_hold_frames) {
    const std::string stalled = "suction stalled: the liquid around the tip did not shrink for " +
                                std::to_string(c.max_stalled_hold_frames) + " frames";
    // A first hold that drained its pool and then stopped (a hemisphere's last
    // drops) has nothing to lift for; a sealed mouth's holds flicker by a few px.
    // After a lift: go on while the lifts help (this hold drained) or the visit
    // has drained nothing yet (still sealed).
    const bool drained = m.hold_best_px < (1.0 - kDrainedHoldFraction) * m.hold_start_px;
    const bool lift = m.stall_lifts_done == 0 ? !drained : drained || !m.visit_drained;
    m.visit_drained = m.visit_drained || drained;
    if (lift && m.stall_lifts_done < c.stall_lifts) {
      ++m.stall_lifts_done;
      m.stalled_hold_streak = 0;
      const double lift_m = c.stall_lift_mm * 1e-3;
      m.max_tip_down_m = o.down_B.dot(o.p_B_tip) - lift_m;
      return Step(m, -o.down_B, lift_m,
                  stalled + ": lifting " + Mm(lift_m) + " and going no deeper (lift " +
                      std::to_string(m.stall_lifts_done) + " of " + std::to_string(c.stall_lifts) +
                      ")");
    }
    return EnterHoming(c, o, m, true, stalled + NoteFailedVisit(c, m));
  }
  return Hold(m, why);
}

DecisionOutput Suction(const DecisionConfig& c, const Observation& o, DecisionMemory& m) {
  if (o.liquid_px_around_tip < c.min_liquid_px_around_tip) {
    // Arrived at a target the tube hid: the window around the tip is then the tube's too,
    // and an empty one says nothing yet. Down to the surface the target was seen at first,
    // in whole steps (steps clipped to the rest never got there: the joints stop short of
    // a tiny one) and no more of them than the hover height takes, should the tip not move.
    if (m.target_hidden && !m.visit_reached_liquid) {
      const double above_m = o.down_B.dot(m.p_B_target - o.p_B_tip);
      const int max_steps =
          static_cast<int>(std::ceil(c.hover_height_mm / c.suction_down_step_mm)) + 1;
      if (above_m > 0.0 && m.hidden_descent_steps < max_steps) {
        ++m.hidden_descent_steps;
        return Step(m, o.down_B, c.suction_down_step_mm * 1e-3,
                    "target hidden by the tube: moving down to its surface (" + Mm(above_m) +
                        " above it)");
      }
    }
    std::string why = "only " + std::to_string(o.liquid_px_around_tip) +
                      " liquid px around the tip: local region done";
    // Seen from home but never around the tip: chased home and back to the time
    // cap otherwise (coarse terrains with the wall film, README).
    if (!m.visit_reached_liquid) why += " (the tip never reached liquid)" + NoteFailedVisit(c, m);
    if (!c.rehome_between_regions && o.liquid_found && o.target_has_depth) {
      m.state = ControlState::kMoveToLiquid;
      m.have_target = true;
      m.p_B_target = o.p_B_target;
      StartMove(m);
      return Step(m, -o.down_B, c.homing_lift_mm * 1e-3,
                  why + "; lifting, then to the next region");
    }
    return EnterHoming(c, o, m, true, why);
  }
  m.visit_reached_liquid = true;
  // The tip's depth below the local surface, else below the target's.
  const Eigen::Vector3d& p_B_surface = o.local_surface_found ? o.p_B_local_surface : m.p_B_target;
  const double below_m =
      o.local_surface_found || m.have_target ? o.down_B.dot(o.p_B_tip - p_B_surface) : 0.0;
  // Said where it happens: a depth hole at the tip (a sensor fault) moves the depth limit.
  const std::string no_depth =
      o.local_surface_found ? "" : "; depth missing at the tip: depth from the target's surface";
  if (o.green_visible) {
    m.lost_marker_streak = 0;
    if (below_m >= c.max_depth_below_surface_mm * 1e-3)
      return SuctionHold(c, o, m, "green ring visible but the tip is " + Mm(below_m) +
                                      " below the surface (limit): holding and sucking" + no_depth);
    const double step_m = c.suction_down_step_mm * 1e-3;
    if (m.stall_lifts_done > 0 && o.down_B.dot(o.p_B_tip) + step_m > m.max_tip_down_m)
      return SuctionHold(c, o, m, "green ring visible, at the depth a stalled hold left: holding" +
                                      DepthNote(below_m) + no_depth);
    m.stalled_hold_streak = 0;
    return Step(m, o.down_B, step_m,
                "green ring visible with liquid around the tip: moving down" + DepthNote(below_m) +
                    no_depth);
  }
  if (o.yellow_visible) {
    m.lost_marker_streak = 0;
    return SuctionHold(c, o, m, "only the yellow ring visible: at depth, holding and sucking" +
                                    (o.local_surface_found ? DepthNote(below_m) : no_depth));
  }
  if (++m.lost_marker_streak > c.max_lost_marker_frames)
    return EnterHoming(c, o, m, true,
                       "no ring visible for " + std::to_string(m.lost_marker_streak) + " frames");
  return Step(m, -o.down_B, c.suction_up_step_mm * 1e-3,
              "yellow ring not visible: too deep, moving up");
}

/// On each fresh frame of a Suction Liquid visit, before anything else decides:
/// the reason when the visit has stopped removing liquid, whatever it commands
/// (max_unproductive_suction_frames, max_suction_cycles), else nullopt.
std::optional<std::string> VisitStopped(const DecisionConfig& c, const Observation& o,
                                        DecisionMemory& m) {
  if (m.visit_best_tip_px < 0) {  // the visit's first fresh frame: nothing to compare yet
    m.visit_best_tip_px = o.liquid_px_around_tip;
    m.visit_best_liquid_px = m.visit_first_liquid_px = o.liquid_px;
    m.visit_unproductive_frames = 0;
    m.visit_cycles = 0;
    return std::nullopt;
  }
  bool progress = false;
  if (o.liquid_px_around_tip <= m.visit_best_tip_px - c.min_suction_progress_px) {
    m.visit_best_tip_px = o.liquid_px_around_tip;
    progress = true;
  }
  const double min_drop_px = c.min_suction_progress_fraction * m.visit_first_liquid_px;
  if (o.liquid_px < m.visit_best_liquid_px - min_drop_px) {
    m.visit_best_liquid_px = o.liquid_px;
    progress = true;
  }
  if (progress) {
    m.visit_unproductive_frames = 0;
    m.visit_cycles = 0;
    return std::nullopt;
  }
  ++m.visit_unproductive_frames;
  const std::string lows = " (fewest " + std::to_string(m.visit_best_tip_px) +
                           " liquid px around the tip, " + std::to_string(m.visit_best_liquid_px) +
                           " in view)";
  if (c.max_unproductive_suction_frames > 0 &&
      m.visit_unproductive_frames >= c.max_unproductive_suction_frames)
    return "visit removed nothing: the liquid around the tip and in view reached no new low in " +
           std::to_string(m.visit_unproductive_frames) + " fresh frames" + lows;
  if (c.max_suction_cycles > 0 && m.visit_cycles >= c.max_suction_cycles)
    return "visit removed nothing: " + std::to_string(m.visit_cycles) +
           " down/up command cycles without the liquid shrinking" + lows;
  return std::nullopt;
}

/// Counts a step up after a step down of the visit (VisitStopped reads it on the next frame).
void NoteSuctionStep(const Observation& o, const DecisionOutput& out, DecisionMemory& m) {
  if (out.state != ControlState::kSuctionLiquid || out.command.kind != CommandKind::kStep) return;
  const int sign = out.command.direction_B.dot(o.down_B) > 0.0 ? 1 : -1;
  if (sign < 0 && m.visit_last_step_sign > 0) ++m.visit_cycles;
  m.visit_last_step_sign = sign;
}

}  // namespace

DecisionOutput Decide(const DecisionConfig& c, const Observation& o, DecisionMemory& m) {
  if (m.state == ControlState::kFinishSuction) return Hold(m, "suction finished");

  if (o.frame_status != FrameStatus::kFresh) {
    const bool missing =
        o.frame_status == FrameStatus::kMissing || o.frame_status == FrameStatus::kStale;
    if (missing) {
      ++m.missing_streak;
    } else {
      ++m.bad_streak;
      m.confirm_count = 0;  // a bad frame breaks the run of confirming frames
    }
    const std::string what = std::string(ToString(o.frame_status)) + " frame" +
                             (o.frame_problem.empty() ? "" : " (" + o.frame_problem + ")");
    if (m.state == ControlState::kHoming) {
      // Going home needs no vision.
      if (!o.at_home) return GoHome(m, what + "; homing continues");
      return Hold(m, what + ": holding");
    }
    if (missing && m.missing_streak > c.max_missing_frames)
      return EnterHoming(c, o, m, m.state == ControlState::kSuctionLiquid,
                         std::to_string(m.missing_streak) + " frames missing or stale");
    if (!missing && m.bad_streak > c.max_bad_frames)
      return EnterHoming(c, o, m, m.state == ControlState::kSuctionLiquid,
                         std::to_string(m.bad_streak) + " bad frames in a row");
    return Hold(m, what + ": holding");
  }

  m.missing_streak = 0;
  m.bad_streak = 0;
  if (o.motion_done) m.suction_timeouts = 0;
  if (m.state == ControlState::kSuctionLiquid) {
    if (const std::optional<std::string> stopped = VisitStopped(c, o, m)) {
      ++m.unproductive_visits;
      m.wait_streak = 0;
      const std::string why = *stopped + NoteFailedVisit(c, m);
      return EnterHoming(c, o, m, true, why);
    }
  }
  if (!o.motion_done) {
    if (++m.wait_streak <= c.max_wait_frames)
      return Hold(m, "waiting for the previous motion to finish");
    ++m.motion_timeouts;  // counted warning: the plant did not reach the target
    if (m.state == ControlState::kSuctionLiquid && ++m.suction_timeouts >= c.max_suction_timeouts) {
      const std::string why = std::to_string(m.suction_timeouts) +
                              " motions in a row timed out in Suction Liquid (the tip cannot go "
                              "where it is sent)" + NoteFailedVisit(c, m);
      m.wait_streak = 0;
      return EnterHoming(c, o, m, true, why);
    }
    if (m.state == ControlState::kHoming && !o.at_home &&
        ++m.homing_timeouts >= c.max_homing_timeouts) {
      m.state = ControlState::kFinishSuction;
      return Hold(m, "home not reached: " + std::to_string(m.homing_timeouts) +
                         " motions timed out while homing; suction finished");
    }
  }
  m.wait_streak = 0;

  switch (m.state) {
    case ControlState::kHoming: return Homing(c, o, m);
    case ControlState::kMoveToLiquid: return MoveToLiquid(c, o, m);
    case ControlState::kSuctionLiquid: {
      DecisionOutput out = Suction(c, o, m);
      NoteSuctionStep(o, out, m);
      return out;
    }
    case ControlState::kFinishSuction: break;
  }
  return Hold(m, "suction finished");
}

bool MayFinish(const DecisionConfig& c, const DecisionMemory& m) {
  const bool depth_may_stay_a_hole = m.depthless_streak + 1 >= c.max_depthless_home_frames;
  const bool next_visit_may_be_the_last =
      c.max_visits_without_progress > 0 && m.home_first_liquid_px >= 0 &&
      m.visits_without_progress + 1 >= c.max_visits_without_progress;
  const bool home_may_stay_out_of_reach = m.homing_timeouts + 1 >= c.max_homing_timeouts;
  return m.state == ControlState::kFinishSuction ||
         (m.state == ControlState::kHoming &&
          (ConfirmsFinish(c, m.confirm_count + 1) || next_visit_may_be_the_last ||
           depth_may_stay_a_hole || home_may_stay_out_of_reach));
}

std::string NoteCommandFailure(const DecisionConfig& c, DecisionMemory& m) {
  ++m.command_failure_streak;
  if (m.command_failure_streak > c.max_command_failures && m.state != ControlState::kHoming &&
      m.state != ControlState::kFinishSuction) {
    // No lift: the lift is an IK command too, and IK just kept failing.
    ResetForHoming(m);
    m.command_failure_streak = 0;
    return std::to_string(c.max_command_failures + 1) +
           " commands failed in IK in a row: homing (next command goes home)";
  }
  return "IK could not reach the commanded step: holding";
}

void NoteCommandSuccess(DecisionMemory& m) { m.command_failure_streak = 0; }

const char* ToString(ControlState s) {
  switch (s) {
    case ControlState::kHoming: return "homing";
    case ControlState::kMoveToLiquid: return "move_to_liquid";
    case ControlState::kSuctionLiquid: return "suction_liquid";
    case ControlState::kFinishSuction: return "finish_suction";
  }
  return "unknown";
}

std::optional<ControlState> ControlStateFromString(std::string_view name) {
  for (ControlState s : {ControlState::kHoming, ControlState::kMoveToLiquid,
                         ControlState::kSuctionLiquid, ControlState::kFinishSuction})
    if (name == ToString(s)) return s;
  return std::nullopt;
}

const char* ToString(FrameStatus s) {
  switch (s) {
    case FrameStatus::kFresh: return "fresh";
    case FrameStatus::kMissing: return "missing";
    case FrameStatus::kStale: return "stale";
    case FrameStatus::kInvalid: return "invalid";
    case FrameStatus::kImplausible: return "implausible";
  }
  return "unknown";
}

const char* ToString(CommandKind k) {
  switch (k) {
    case CommandKind::kHold: return "hold";
    case CommandKind::kStep: return "step";
    case CommandKind::kGoHome: return "go_home";
  }
  return "unknown";
}

}  // namespace ctcr::controller
